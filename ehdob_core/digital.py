"""Digital controllers in the going-digital chapter's words: runs that may blow up, and a chattering measure.

The digital controller itself, its sampled loop and their stability live in
:mod:`ehdob_core.sampled` (keywords ``discretisation``,
``sigma_discretisation``, ``dob_discretisation``).  This module adds what
only simulation can tell — :func:`simulate_sampled` with the pre-check off
and divergence allowed, :func:`diverges`, a simulation-only search for the
critical sample time, the largest oscillation friction still holds
(:func:`largest_held_offset`), :func:`chattering_amplitude` — and keeps the short
names the going-digital chapter uses, as thin aliases that call :mod:`ehdob_core.sampled`
with ``method`` for ``discretisation`` and ``sigma_method`` for
``sigma_discretisation``:
:func:`sampled_controller`, :func:`sampled_loop`, :func:`spectral_radius`,
:func:`critical_sample_time`, :func:`in_layer_spectral_radius`,
:func:`critical_boundary_layer`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import scipy.optimize
import control as ct

from . import sampled, schemes
from .analysis import accuracy_and_chattering, boundary_layer_sweep, simulate_refusal
from .dob import dob_ss
from .gsmc import check_theorem1, closed_loop_matrix
from .model import SIGMA_STATE, closed_loop_system, stability_matrix
from .options import DIGITAL_DEFAULTS, DISCRETISATIONS, check_keywords
from .params import PAPER, PaperParams
from .plant import actual_plant_tf
from .results import SimResult
from .simulate import simulate

__all__ = [
    "METHODS", "sampled_controller", "sampled_loop", "spectral_radius", "critical_sample_time",
    "simulate_sampled", "diverges", "critical_sample_time_by_simulation", "largest_held_offset",
    "chattering_amplitude", "in_layer_spectral_radius", "critical_boundary_layer", "chattering_measures",
    "sampled_chattering", "growth_per_sample", "compare_sigma_rules", "dob_estimate_gap",
    "SampleTimeEstimates", "gsmc_sample_time_estimates", "DelayMargin", "delay_margin", "dob_held_vs_emulation",
    "DOB_CASES", "DobConstructionRuns", "dob_construction_runs", "refusal_message", "chattering_table",
    "MethodTable", "critical_sample_times_by_method", "sigma_rules_against", "digital_boundary_layer",
]

#: Discretisations accepted (those of :func:`control.sample_system` that give a causal controller).
METHODS = DISCRETISATIONS

_DOB = DIGITAL_DEFAULTS["dob_discretisation"]
_LOOP_KEYWORDS = ("params", "load", "derivative", "N", "dob_discretisation", "measurement", "omega_f",
                  "observer_poles")


def _keywords(where, method, sigma_method, kw) -> dict:
    """The keywords of :mod:`ehdob_core.sampled` for this module's ``method`` / ``sigma_method``."""
    check_keywords(where, kw, _LOOP_KEYWORDS)
    return dict(kw, discretisation=method, sigma_discretisation=sigma_method)


def sampled_controller(scheme: str, Ts: float, method: str = "zoh", *, sigma_method: str | None = None,
                       params: PaperParams = PAPER, derivative: str = "velocity", N: float = 1000.0,
                       dob_discretisation: str = _DOB) -> ct.StateSpace:
    """:func:`ehdob_core.sampled.sampled_controller` with ``method`` and ``sigma_method``.

    ``sigma_method`` discretises the switching-function integral σ alone:
    ``"euler"`` is the left Riemann sum σ_{k+1} = σ_k + Ts·g·x_e,k (identical
    to ``"zoh"``), ``"tustin"`` the trapezoid σ_{k+1} = σ_k + Ts·g·(x_e,k + x_e,k+1)/2.
    """
    return sampled.sampled_controller(scheme, Ts, params, derivative, N, method, sigma_method, dob_discretisation)


def sampled_loop(scheme: str, Ts: float, method: str = "zoh", *, sigma_method: str | None = None,
                 **kw) -> ct.StateSpace:
    """:func:`ehdob_core.sampled.sampled_loop` with ``method`` and ``sigma_method``."""
    return sampled.sampled_loop(scheme, Ts, **_keywords("sampled_loop()", method, sigma_method, kw))


def spectral_radius(scheme: str, Ts: float, method: str = "zoh", *, sigma_method: str | None = None,
                    **kw) -> float:
    """:func:`ehdob_core.sampled.sampled_spectral_radius` with ``method`` and ``sigma_method``.

    σ only enters s, which only enters through the switch value — an input
    of the linear loop — so the loop is stable for small perturbations iff
    this is < 1.
    """
    return sampled.sampled_spectral_radius(scheme, Ts, **_keywords("spectral_radius()", method, sigma_method, kw))


def critical_sample_time(scheme: str, method: str = "zoh", *, sigma_method: str | None = None,
                         lo: float = 1e-7, hi: float = 0.1, rtol: float = 1e-4, **kw) -> float:
    """:func:`ehdob_core.sampled.critical_sample_time` with ``method`` and ``sigma_method``."""
    return sampled.critical_sample_time(scheme, lo=lo, hi=hi, rtol=rtol,
                                        **_keywords("critical_sample_time()", method, sigma_method, kw))


def in_layer_spectral_radius(scheme: str, Ts: float, phi: float, method: str = "zoh", *,
                             sigma_method: str | None = None, **kw) -> float:
    """:func:`ehdob_core.sampled.in_layer_spectral_radius` with ``method`` and ``sigma_method``."""
    return sampled.in_layer_spectral_radius(scheme, Ts, phi,
                                            **_keywords("in_layer_spectral_radius()", method, sigma_method, kw))


def critical_boundary_layer(scheme: str, Ts: float, method: str = "zoh", *, sigma_method: str | None = None,
                            lo: float = 1e-6, hi: float = 1e6, rtol: float = 1e-4, **kw) -> float:
    """:func:`ehdob_core.sampled.critical_boundary_layer` with ``method`` and ``sigma_method``.

    A first-order estimate is φ ≈ c·b_n·q·Ts/2: per sample w = s/φ changes s
    by about −c·b_n·q·Ts·s/φ, a forward-Euler step that overshoots zero by
    more than s itself when that factor exceeds 2.
    """
    return sampled.critical_boundary_layer(scheme, Ts, lo=lo, hi=hi, rtol=rtol,
                                           **_keywords("critical_boundary_layer()", method, sigma_method, kw))


def simulate_sampled(scheme: str, Ts: float, t_final: float = 2.0, *, method: str = "zoh",
                     sigma_method: str | None = None, check_stability: bool = True,
                     allow_divergence: bool = False, **kw) -> SimResult:
    """:func:`ehdob_core.simulate` with a digital controller at ``Ts`` discretised by ``method``.

    ``check_stability=False`` skips the spectral-radius pre-check and
    ``allow_divergence=True`` returns a run that blows up, cut at that
    instant (NaN afterwards), with ``options["diverged_at"]`` its time.
    ``**kw``: the other keywords of :func:`ehdob_core.simulate`.
    """
    return simulate(scheme, t_final, Ts=Ts, discretisation=method, sigma_discretisation=sigma_method,
                    check_stability=check_stability, allow_divergence=allow_divergence, **kw)


def diverges(scheme: str, Ts: float, t_final: float = 2.0, **kw) -> bool:
    """True if :func:`simulate_sampled` (no pre-check) blows up within ``t_final``."""
    r = simulate_sampled(scheme, Ts, t_final, check_stability=False, allow_divergence=True, **kw)
    return r.options["diverged_at"] is not None


def critical_sample_time_by_simulation(scheme: str, lo: float, hi: float, *, rtol: float = 1e-3,
                                       t_final: float = 2.0, **kw) -> float:
    """The Ts between ``lo`` and ``hi`` above which the simulated run blows up within ``t_final``.

    Needs ``lo`` not to diverge and ``hi`` to diverge (ValueError otherwise);
    :func:`scipy.optimize.bisect` on log Ts (the outcome is yes/no, so a
    bisection is the root finder that fits) locates the boundary to the
    relative resolution ``rtol``.  This uses nothing of the eigenvalue analysis.
    """
    a, b = float(np.log(lo)), float(np.log(hi))
    ends = {a: diverges(scheme, lo, t_final, **kw), b: diverges(scheme, hi, t_final, **kw)}
    if ends[a]:
        raise ValueError(f"{scheme} already diverges at lo = {lo:g} s")
    if not ends[b]:
        raise ValueError(f"{scheme} does not diverge at hi = {hi:g} s within {t_final:g} s: raise hi or t_final")

    def sign(log_ts):       # +1: diverges (the two ends are known already)
        out = ends[log_ts] if log_ts in ends else diverges(scheme, float(np.exp(log_ts)), t_final, **kw)
        return 1.0 if out else -1.0
    return float(np.exp(scipy.optimize.bisect(sign, a, b, xtol=rtol)))


def largest_held_offset(scheme: str, Ts: float, lo: float, hi: float, *, t_final: float = 2.0,
                        params: PaperParams = PAPER, rtol: float = 0.02, **kw) -> float:
    """The largest initial position error (deg) from which a loop sampled above its critical Ts does not blow up.

    Above the critical sample time the linear loop is unstable, but Coulomb
    friction (Eq. (2)) dissipates energy in proportion to the amplitude while
    the instability gains it in proportion to its square: friction can hold
    only small oscillations.  This finds that size by simulation, starting
    from ``x0 = (offset, 0, 0)``: the run "holds" if it does not diverge within
    ``t_final``.  Needs ``lo`` to hold and ``hi`` not to (ValueError
    otherwise); :func:`scipy.optimize.bisect` on log offset (a yes/no outcome,
    as in :func:`critical_sample_time_by_simulation`) to relative ``rtol``.
    The offset returned holds (it lies at most about ``2 rtol`` below the boundary).
    """
    if not (0 < lo < hi):
        raise ValueError(f"lo and hi must satisfy 0 < lo < hi (deg), got lo = {lo!r}, hi = {hi!r}")

    def holds(x0: float) -> bool:
        p = params.replace(x0=(float(x0), 0.0, 0.0))
        return not diverges(scheme, Ts, t_final, params=p, **kw)

    if not holds(lo):
        raise ValueError(f"{scheme} at Ts = {Ts:g} s already diverges from an initial error lo = {lo:g} deg")
    if holds(hi):
        raise ValueError(f"{scheme} at Ts = {Ts:g} s still holds an initial error hi = {hi:g} deg: raise hi")
    a, b = float(np.log(lo)), float(np.log(hi))
    ends = {a: -1.0, b: 1.0}

    def sign(log_x):        # +1: diverges
        return ends[log_x] if log_x in ends else (-1.0 if holds(float(np.exp(log_x))) else 1.0)
    # bisect's root is within rtol (in log) of the boundary: step to the side that holds
    x = float(np.exp(scipy.optimize.bisect(sign, a, b, xtol=rtol) - rtol))
    while not holds(x):
        x *= float(np.exp(-rtol))
    return x


def chattering_amplitude(res: SimResult, t0: float | None = None, t1: float | None = None,
                         window: float = 2e-3, signal: str = "v") -> float:
    """RMS of ``signal`` minus its centred moving average over ``window`` s, on [t0, t1].

    The moving average (trapezoid weights, so that a sign flip every sample
    averages to exactly zero and a linear trend is kept) keeps what the plant
    can follow (the reference is 1 Hz); what is left is the switching ripple
    ("chattering"), in the signal's unit.  A digital run is evaluated once
    per sample.
    """
    x = getattr(res, signal)
    dt = float(np.median(np.diff(res.t)))
    if res.Ts is not None:
        dt = res.Ts
        keep = slice(None, None, max(1, int(round(res.Ts / res.output_step))))     # one value per sample
        x, tt = x[keep], res.t[keep]
    else:
        tt = res.t
    n = max(2, int(round(window / dt)))
    n += n % 2                                # even number of intervals, n + 1 taps
    kernel = np.ones(n + 1)
    kernel[[0, -1]] = 0.5                     # trapezoid weights: a ±a flip every sample averages to 0
    avg = np.convolve(x, kernel / n, mode="same")
    t0 = tt[0] if t0 is None else t0
    t1 = tt[-1] if t1 is None else t1
    m = (tt >= t0 + window) & (tt <= t1 - window) if t1 - t0 > 3 * window else (tt >= t0) & (tt <= t1)
    return float(np.sqrt(np.mean((x[m] - avg[m]) ** 2)))


# --------------------------------------------------------------------------- the chapter's measurements
def chattering_measures(res: SimResult, t0: float = 1.0, t1: float | None = None) -> tuple[float, float, float, float]:
    """Switching rate (1/s), total variation of v (V), ripple of v (V) and RMS error (deg) of a run on [t0, t1].

    ``t1`` defaults to the run's end; the ripple is :func:`chattering_amplitude`.
    """
    t1 = float(res.t[-1]) if t1 is None else t1
    if not t1 > t0:
        raise ValueError(f"the window needs t1 > t0, got t0 = {t0!r}, t1 = {t1!r}")
    return (res.switching_rate(t0, t1), res.total_variation(t0, t1), chattering_amplitude(res, t0, t1),
            res.rms(t0, t1))


def sampled_chattering(scheme: str, Ts_grid, t0: float = 1.0, **kw) -> dict:
    """:func:`chattering_measures` of the digital ``scheme`` at every sample time of ``Ts_grid``.

    Each run is :func:`ehdob_core.simulate` with ``Ts`` (its pre-check on: every
    ``Ts`` must lie below the critical sample time) and ``**kw`` (its other
    keywords), measured over [t0, end of the run].  Returns a dict of arrays
    ``rate`` (sign changes of the switch per second), ``tv`` (total variation
    of v), ``amp`` (ripple of v) and ``rms`` (tracking error), one entry per ``Ts``.
    """
    Ts_grid = np.atleast_1d(np.asarray(Ts_grid, dtype=float))
    if Ts_grid.size == 0 or not np.all(Ts_grid > 0):
        raise ValueError(f"Ts_grid must hold sample times > 0 s, got {Ts_grid!r}")
    rows = [chattering_measures(simulate(scheme, Ts=float(T), **kw), t0) for T in Ts_grid]
    return dict(zip(("rate", "tv", "amp", "rms"), map(np.array, zip(*rows))))


def growth_per_sample(scheme: str, Ts: float, n_samples: int, state: int = 2, method: str = "zoh",
                      **kw) -> float:
    """The growth per sample of the free response of the sampled loop, measured (not an eigenvalue).

    The loop of :func:`sampled_loop` starts from the unit vector of ``state``
    (default 2: 1 deg/s² of acceleration) and runs ``n_samples`` samples; the
    slope of log ‖x_k‖ over the second half (a least-squares line; σ, the
    switching function's integrator, left out) gives the growth per sample.
    Above the critical sample time it approaches the spectral radius
    (:func:`spectral_radius`) once the dominant mode has taken over.
    ``**kw``: the other keywords of :func:`sampled_loop`.
    """
    if not (isinstance(n_samples, (int, np.integer)) and n_samples >= 4):
        raise ValueError(f"n_samples must be an integer >= 4, got {n_samples!r}")
    loop = sampled_loop(scheme, Ts, method, **kw)
    if not 0 <= state < loop.nstates:
        raise ValueError(f"state must index a state of the loop (0 to {loop.nstates - 1}), got {state!r}")
    X0 = np.zeros(loop.nstates)
    X0[state] = 1.0
    resp = ct.initial_response(loop, T=np.arange(n_samples) * Ts, X0=X0)
    keep = [i for i, lab in enumerate(loop.state_labels) if not lab.endswith(SIGMA_STATE)]
    norm = np.linalg.norm(resp.states[keep], axis=0)
    half = n_samples // 2
    return float(np.exp(np.polyfit(np.arange(half, n_samples), np.log(norm[half:]), 1)[0]))


def compare_sigma_rules(scheme: str, Ts_grid, rules=("euler", "tustin"), t0: float = 1.0,
                        **kw) -> tuple[np.ndarray, dict, dict]:
    """Two discretisations of σ (``sigma_method``) in the digital ``scheme``, at every sample time.

    Each run is :func:`simulate_sampled` with ``sigma_method`` one of the two
    ``rules`` and ``**kw``.  Returns ``(dy, rms, tv)``: the largest difference
    of the two position trajectories (deg) per ``Ts``, and dicts rule -> array
    of the RMS error over the whole run and of the total variation of v over
    [t0, end].
    """
    if len(rules) != 2 or rules[0] == rules[1]:
        raise ValueError(f"rules must name two different sigma discretisations, got {rules!r}")
    Ts_grid = np.atleast_1d(np.asarray(Ts_grid, dtype=float))
    dy, rms, tv = [], {m: [] for m in rules}, {m: [] for m in rules}
    for Ts in Ts_grid:
        r = {m: simulate_sampled(scheme, float(Ts), sigma_method=m, **kw) for m in rules}
        dy.append(np.max(np.abs(r[rules[0]].y - r[rules[1]].y)))
        for m, x in r.items():
            t1 = x.t[-1]
            rms[m].append(x.rms(0, t1))
            tv[m].append(x.total_variation(t0, t1))
    return np.array(dy), {m: np.array(v) for m, v in rms.items()}, {m: np.array(v) for m, v in tv.items()}


def dob_estimate_gap(res: SimResult, t0: float = 1.0) -> float:
    """Largest gap, after ``t0``, between a digital run's d̂ and an independent sampled DOB fed its y_k and v_k.

    The independent DOB is :func:`ehdob_core.dob.dob_ss` sampled with the
    zero-order hold at the run's ``Ts`` and driven by the run's position and
    applied command at the samples: the held-command DOB of the package is
    exactly that one (gap at rounding level), an emulated one is not.
    """
    if res.Ts is None:
        raise ValueError("res must be a digital run (res.Ts is None: a continuous-time run)")
    dob_d = ct.sample_system(dob_ss(res.params), res.Ts)
    k = np.arange(0, len(res.t) - 1, int(round(res.Ts / res.output_step)))     # the samples
    d_ind = ct.forced_response(dob_d, res.t[k], np.vstack([res.y[k], res.v[k]])).outputs
    late = res.t[k] >= t0
    if not np.any(late):
        raise ValueError(f"no sample at or after t0 = {t0!r} s (the run ends at {res.t[-1]:g} s)")
    return float(np.max(np.abs(res.d_hat[k] - np.squeeze(d_ind))[late]))


# --------------------------------------------------------------------------- the going-digital chapter's experiments
def _signed_pct(x: float, digits: int = 2) -> str:
    """A signed percentage for a table, without a negative zero and with a true minus sign."""
    s = f"{x:+.{digits}%}"
    return s[1:] if float(s[:-1]) == 0 else s.replace("-", "−")


@dataclass(frozen=True)
class SampleTimeEstimates:
    """Estimates of the GSMC's critical sample time against the sampled loop's (seconds; poles in rad/s).

    Attributes
    ----------
    lam_fast_nominal, lam_fast_actual : float
        The fastest (real) pole of A_n − b_n k (the nominal sliding dynamics,
        Eq. (18)) and of the continuous closed loop with the actual plant (σ left out).
    euler_nominal, euler_actual : float
        Forward Euler on that pole: 2/|λ|.
    zoh_scalar : float
        The scalar ZOH model of the fast mode: (2/a) artanh(a/(βk₃)), a = 2ξ_hω_h, β = K_aω_h².
    rule : float
        2/(K_aω_h²k₃), the scalar model for a ≪ βk₃.
    loop : float
        :func:`ehdob_core.sampled.critical_sample_time` of the sampled GSMC loop.
    """

    lam_fast_nominal: float
    lam_fast_actual: float
    euler_nominal: float
    euler_actual: float
    zoh_scalar: float
    rule: float
    loop: float

    def table(self) -> tuple[list[str], list[tuple[str, str, str]]]:
        """``(headers, rows)`` of the chapter's table: each estimate in µs and its relative error."""
        est = [("Euler, nominal pole", self.euler_nominal), ("Euler, actual pole", self.euler_actual),
               ("ZOH scalar model", self.zoh_scalar), ("2/(K_a ω_h² k_3)", self.rule), ("sampled loop", self.loop)]
        return (["estimate", "T_c [µs]", "against the sampled loop"],
                [(n, f"{v * 1e6:.3f}", _signed_pct(v / self.loop - 1)) for n, v in est])


def gsmc_sample_time_estimates(params: PaperParams = PAPER) -> SampleTimeEstimates:
    """The four estimates of the GSMC's critical sample time of the going-digital chapter, and the exact one.

    Section "Why so short: the GSMC's fast pole" and its table of estimates:
    forward Euler z = 1 + λTs on the fast pole of the nominal sliding
    dynamics A_n − b_n k (Eq. (18), gain k of Sec. 4) and on that of the loop
    with the actual plant of Eq. (1); the scalar ZOH model of the fast mode,
    ÿ_{k+1} = μÿ_k with μ = e^{−aTs} − (1 − e^{−aTs})βk₃/a, whose μ = −1 gives
    T_c = (2/a) artanh(a/(βk₃)); its limit 2/(βk₃); and the sampled loop's T_c.

    Parameters
    ----------
    params : PaperParams
        The plant (actual and nominal) and the gain k; needs βk₃ > a (else the
        scalar model has no critical sample time: ValueError).

    Returns
    -------
    SampleTimeEstimates
        The poles, the four estimates and the sampled loop's T_c; its
        ``table()`` gives the chapter's table.
    """
    a, beta, k3 = 2 * params.xi_h * params.omega_h, params.K_a * params.omega_h**2, params.k[2]
    if not beta * k3 > a:
        raise ValueError(f"the scalar ZOH model needs K_a omega_h^2 k_3 > 2 xi_h omega_h, got k_3 = {k3!r}")
    lam_n = np.linalg.eigvals(closed_loop_matrix(params))
    cl = closed_loop_system("gsmc", params)
    lam_a = np.linalg.eigvals(stability_matrix(cl.A, list(cl.state_labels)))
    fast_n, fast_a = (float(lam[np.argmax(np.abs(lam))].real) for lam in (lam_n, lam_a))
    return SampleTimeEstimates(fast_n, fast_a, 2 / abs(fast_n), 2 / abs(fast_a),
                               float(2 / a * np.arctanh(a / (beta * k3))), 2 / (beta * k3),
                               sampled.critical_sample_time("gsmc", params))


class DelayMargin(NamedTuple):
    """Phase margin ``pm`` (deg) at the gain crossover ``wgc`` (rad/s) and the delay margin ``dm`` = PM/ω_c (s)."""

    pm: float
    wgc: float
    dm: float


def delay_margin(scheme: str, params: PaperParams = PAPER) -> DelayMargin:
    """Delay margin of the loop broken at the plant input, for the going-digital chapter's delay rule T_c ≈ 2 DM.

    Section "Why the PID tolerates a much longer sample time": L(s) =
    (k_p + k_i/s + k_d s)G_p(s) for the PID schemes (Sec. 4's gains), and
    L(s) = (k₁ + k₂s + k₃s²)G_p(s) for the GSMC schemes (the state feedback of
    Eq. (10) on [e, ė, ë]), with the actual plant G_p of Eq. (1); the DOB is left
    out.  :func:`control.stability_margins` gives the phase margin PM and the
    crossover ω_c; DM = PM/ω_c.

    Parameters
    ----------
    scheme : str
        A scheme of the registry: its outer controller picks L(s).
    params : PaperParams
        The actual plant and the gains.

    Returns
    -------
    DelayMargin
        ``(pm, wgc, dm)``; ValueError if the loop has no positive phase margin.
    """
    s_ = ct.tf("s")
    if schemes.get(scheme).has_switching_function:
        k = params.k
        L = (k[0] + k[1] * s_ + k[2] * s_**2) * actual_plant_tf(params)
    else:
        L = (params.k_p + params.k_i / s_ + params.k_d * s_) * actual_plant_tf(params)
    _, pm, _, _, wgc, _ = ct.stability_margins(L)
    if not (np.isfinite(pm) and np.isfinite(wgc) and pm > 0):
        raise ValueError(f"{scheme}: the loop must have a positive phase margin, got PM = {float(pm):g} deg")
    return DelayMargin(float(pm), float(wgc), float(np.deg2rad(pm) / wgc))


def dob_held_vs_emulation(Ts_grid, scheme: str = "pid+dob", window=(1.0, 2.0), **kw) -> dict:
    """RMS errors of the digital DOB fed the applied command against its emulation, at every sample time.

    Section "The digital DOB: the applied command, or an emulation" (Eqs. (3)-(7)
    sampled): each run is :func:`ehdob_core.simulate` of ``scheme`` with ``Ts`` and
    ``dob_discretisation`` ``"held"`` or ``"emulation"``.

    Parameters
    ----------
    Ts_grid : array_like
        Sample times (s), each > 0 and below the critical sample time (the
        simulator's pre-check refuses the others).
    scheme : str
        A scheme with a DOB.
    window : (float, float)
        The window (s) of the RMS error.
    **kw
        The other keywords of :func:`ehdob_core.simulate` (``t_final``, ``params``, ...).

    Returns
    -------
    dict
        ``continuous``: the RMS error (deg) of the continuous-time run;
        ``held``, ``emulation``: arrays of RMS errors, one per sample time.
    """
    Ts_grid = np.atleast_1d(np.asarray(Ts_grid, dtype=float))
    if Ts_grid.size == 0 or not np.all(Ts_grid > 0):
        raise ValueError(f"Ts_grid must hold sample times > 0 s, got {Ts_grid!r}")
    out = dict(continuous=simulate(scheme, **kw).rms(*window))
    for m in ("held", "emulation"):
        out[m] = np.array([simulate(scheme, Ts=float(T), dob_discretisation=m, **kw).rms(*window) for T in Ts_grid])
    return out


#: The cases of the going-digital chapter's table of DOB constructions: label -> keywords of simulate.
DOB_CASES = {"continuous time": {}, "10 kHz, held command": dict(Ts=1e-4),
             "10 kHz, emulation": dict(Ts=1e-4, dob_discretisation="emulation"),
             "1 kHz, held command": dict(Ts=1e-3), "1 kHz, emulation": dict(Ts=1e-3, dob_discretisation="emulation")}


@dataclass(frozen=True)
class DobConstructionRuns:
    """Runs of :data:`DOB_CASES`: ``pid_dob`` (2 s) and ``dob_gsmc`` (10 s, the stable cases only), label -> run."""

    pid_dob: dict
    dob_gsmc: dict

    def table(self) -> tuple[list[str], list[tuple[str, ...]]]:
        """``(headers, rows)``: PID+DOB's RMS 0-2 s, RMS 1-2 s, max 1-2 s and DOB+GSMC's RMS 8-10 s (deg)."""
        cols = [("PID+DOB RMS 0-2 s", self.pid_dob, lambda r: r.rms(0, 2)),
                ("PID+DOB RMS 1-2 s", self.pid_dob, lambda r: r.rms(1, 2)),
                ("PID+DOB max 1-2 s", self.pid_dob, lambda r: r.max_abs(1, 2)),
                ("DOB+GSMC RMS 8-10 s", self.dob_gsmc, lambda r: r.rms(8, 10))]
        return (["error [deg]", *(lab for lab, _, _ in cols)],
                [(c.replace(" command", ""), *(f"{f(runs[c]):.4f}" if c in runs else "unstable" for _, runs, f in cols))
                 for c in self.pid_dob])


def dob_construction_runs(params: PaperParams = PAPER) -> DobConstructionRuns:
    """PID+DOB and DOB+GSMC in continuous time and digital at 10 kHz and 1 kHz, held command or emulation.

    The going-digital chapter's table of DOB constructions (over the windows of
    Sec. 4, as the reproduction chapter): every case of :data:`DOB_CASES`;
    DOB+GSMC only where ``Ts`` lies below its critical sample time
    (:func:`ehdob_core.sampled.critical_sample_time`), the others "unstable".

    Parameters
    ----------
    params : PaperParams
        The plant, loads and gains of every run.

    Returns
    -------
    DobConstructionRuns
        The runs (PID+DOB over 2 s, DOB+GSMC over 10 s); ``table()`` gives the chapter's table.
    """
    Tc = sampled.critical_sample_time("dob+gsmc", params)
    return DobConstructionRuns(
        {c: simulate("pid+dob", params=params, **kw) for c, kw in DOB_CASES.items()},
        {c: simulate("dob+gsmc", 10.0, params=params, **kw) for c, kw in DOB_CASES.items() if kw.get("Ts", 0) < Tc})


def refusal_message(scheme: str, Ts: float, **kw) -> str | None:
    """The message with which :func:`ehdob_core.simulate` refuses ``scheme`` at ``Ts``, or None if it runs.

    The going-digital chapter's check above the critical sample time: the
    simulator's pre-check (:class:`ehdob_core.checks.SimulationRefused`).

    Parameters
    ----------
    scheme : str
        The scheme to run.
    Ts : float
        The sample time (s).
    **kw
        The other keywords of :func:`ehdob_core.simulate`; an unknown one is a TypeError.

    Returns
    -------
    str or None
        The refusal's message (:func:`ehdob_core.analysis.simulate_refusal`), or None if the run was
        accepted (then simulated for 0.05 s unless ``t_final`` is given).
    """
    return simulate_refusal(scheme, Ts=Ts, **kw) or None


def chattering_table(Ts_grid, ch: dict) -> tuple[list[str], list[tuple[str, ...]]]:
    """``(headers, rows)`` of the going-digital chapter's table of the sampled relay.

    Section on the sampled relay (the quasi-sliding mode of Eq. (10) with a
    held sgn(s)).

    Parameters
    ----------
    Ts_grid : array_like
        The sample times (s) of ``ch``.
    ch : dict
        :func:`sampled_chattering` over ``Ts_grid``: ``rate``, ``tv``, ``amp``,
        ``rms``, one value per sample time (ValueError otherwise).

    Returns
    -------
    (list of str, list of tuple of str)
        Headers and rows: per sample time the switching rate, rate·Ts (the
        fraction of samples that switch), the total variation of v, its ripple
        and the RMS error.
    """
    Ts_grid = np.atleast_1d(np.asarray(Ts_grid, dtype=float))
    if any(len(ch[k]) != Ts_grid.size for k in ("rate", "tv", "amp", "rms")):
        raise ValueError(f"ch must hold rate, tv, amp and rms with one value per Ts ({Ts_grid.size})")
    return (["T_s [µs]", "rate [1/s]", "rate·T_s", "TV of v [V]", "ripple [V]", "RMS e [deg]"],
            [(f"{T_ * 1e6:.1f}", f"{a:.0f}", f"{a * T_:.2f}", f"{b:.0f}", f"{c_:.3f}", f"{d_:.4f}")
             for T_, a, b, c_, d_ in zip(Ts_grid, ch["rate"], ch["tv"], ch["amp"], ch["rms"])])


@dataclass(frozen=True)
class MethodTable:
    """Critical sample times (s) by scheme and discretisation of the whole controller: (scheme, method) -> T_c."""

    values: dict
    schemes: tuple
    methods: tuple

    def __getitem__(self, key) -> float:
        """T_c (s) of ``key`` = (scheme, method)."""
        return self.values[key]

    def table(self) -> tuple[list[str], list[tuple[str, ...]]]:
        """``(headers, rows)``: one row per scheme (its label), T_c in ms per method."""
        return (["T_c [ms]", *self.methods],
                [(schemes.label(s), *(f"{self.values[(s, m)] * 1e3:.4f}" for m in self.methods))
                 for s in self.schemes])


def critical_sample_times_by_method(scheme_names, methods=METHODS, **kw) -> MethodTable:
    """:func:`critical_sample_time` of every scheme for every discretisation of the whole controller.

    The going-digital chapter's table of discretisations ("No rule for σ moves
    the critical sample time; a different discretisation of the whole
    controller can").

    Parameters
    ----------
    scheme_names : iterable of str
        The schemes (rows of the table).
    methods : iterable of str
        Discretisations among :data:`METHODS` (columns).
    **kw
        The other keywords of :func:`critical_sample_time`.

    Returns
    -------
    MethodTable
        T_c by (scheme, method), indexable as ``tab[(scheme, method)]``; ``table()`` gives the chapter's table.
    """
    names, methods = tuple(scheme_names), tuple(methods)
    bad = [m for m in methods if m not in METHODS]
    if not names or not methods or bad:
        raise ValueError(f"need schemes and methods among {METHODS}, got {names!r} and {methods!r}")
    return MethodTable({(s, m): critical_sample_time(s, m, **kw) for s in names for m in methods}, names, methods)


def sigma_rules_against(scheme: str, Ts_grid, reference: str = "euler", others=("tustin", "backward_diff"),
                        t0: float = 1.0, **kw) -> dict:
    """Discretisations of σ (``sigma_method``) against a ``reference`` rule, at every sample time.

    The going-digital chapter's exercise on backward differences for the
    integral of the switching function (Eq. (9)): each run is
    :func:`simulate_sampled` with ``sigma_method`` the ``reference`` or one of
    ``others``.  :func:`compare_sigma_rules` compares two.

    Parameters
    ----------
    scheme : str
        A scheme with a switching function.
    Ts_grid : array_like
        Sample times (s), each > 0.
    reference : str
        The rule the others are compared with.
    others : tuple of str
        The other rules, each once and none the reference (ValueError otherwise).
    t0 : float
        Start (s) of the window of the total variation, which ends with the run.
    **kw
        The other keywords of :func:`simulate_sampled`.

    Returns
    -------
    dict
        ``dy``: rule of ``others`` -> array over ``Ts_grid`` of the largest
        difference of its position trajectory from the reference's (deg);
        ``tv``: every rule -> array of the total variation of v (V).
    """
    others = tuple(others)
    if not others or reference in others or len(set(others)) != len(others):
        raise ValueError(f"others must name sigma discretisations other than reference {reference!r}, "
                         f"each once, got {others!r}")
    Ts_grid = np.atleast_1d(np.asarray(Ts_grid, dtype=float))
    if Ts_grid.size == 0 or not np.all(Ts_grid > 0):
        raise ValueError(f"Ts_grid must hold sample times > 0 s, got {Ts_grid!r}")
    dy, tv = {m: [] for m in others}, {m: [] for m in (reference, *others)}
    for Ts in Ts_grid:
        r = {m: simulate_sampled(scheme, float(Ts), sigma_method=m, **kw) for m in tv}
        for m in others:
            dy[m].append(np.max(np.abs(r[reference].y - r[m].y)))
        for m, x in r.items():
            tv[m].append(x.total_variation(t0, x.t[-1]))
    return dict(dy={m: np.array(v) for m, v in dy.items()}, tv={m: np.array(v) for m, v in tv.items()})


def digital_boundary_layer(Ts: float, scheme: str = "dob+gsmc", params: PaperParams = PAPER,
                           grid=None, around=(0.5, 0.8, 1.25, 2.0), window=(1.0, 2.0), **kw) -> dict:
    """The boundary layer of a digital GSMC: its critical width, its estimate and a sweep around it.

    Chapter "Chattering against accuracy", section on the digital loop: the
    critical layer φ_c of :func:`critical_boundary_layer` (the in-layer sampled
    loop, w = s/φ, leaves the unit circle below it), its first-order estimate
    c·b_n·q·Ts/2 (Theorem 1's c·b_n), the in-layer spectral radius at 0.99 and
    1.01 φ_c, and :func:`ehdob_core.analysis.boundary_layer_sweep` of the digital
    loop over a grid of widths and multiples of φ_c, with the relay's run.

    Parameters
    ----------
    Ts : float
        The sample time (s), > 0 and below the critical sample time.
    scheme : str
        A scheme with a switching function.
    params : PaperParams
        The scenario.
    grid : array_like, optional
        Layer widths (deg); default 13 from 0.01 to 10⁴ deg.
    around : array_like
        Factors > 0 of φ_c added to the grid.
    window : (float, float)
        The window (s) of :func:`ehdob_core.analysis.accuracy_and_chattering`.
    **kw
        The other keywords of :func:`ehdob_core.simulate`.

    Returns
    -------
    dict
        ``Ts``, ``phi_c``, ``est``, ``rho`` (the in-layer spectral radii at 0.99
        and 1.01 φ_c), ``grid`` (the sorted widths), ``vals`` ((RMS error, TV of
        v) per width), ``sgn`` (the relay's pair) and ``tv_at`` (width -> TV).
    """
    if not (np.isfinite(Ts) and Ts > 0):
        raise ValueError(f"Ts must be a sample time > 0 s, got {Ts!r}")
    around = np.asarray(around, dtype=float)
    if around.size == 0 or not np.all(around > 0):
        raise ValueError(f"around must hold factors > 0 of the critical width, got {around!r}")
    phi_c = critical_boundary_layer(scheme, Ts, params=params)
    estimate = check_theorem1(params).cb * params.q * Ts / 2
    rho = tuple(in_layer_spectral_radius(scheme, Ts, f * phi_c, params=params) for f in (0.99, 1.01))
    grid = np.logspace(-2, 4, 13) if grid is None else np.asarray(grid, dtype=float)
    grid = np.sort(np.r_[grid, phi_c * around])
    vals = boundary_layer_sweep(grid, scheme, window, Ts=Ts, params=params, **kw)
    sgn = accuracy_and_chattering(simulate(scheme, Ts=Ts, params=params, **kw), *window)
    return dict(Ts=Ts, phi_c=phi_c, est=estimate, rho=rho, grid=grid, vals=vals, sgn=sgn,
                tv_at=dict(zip(grid, vals[:, 1])))
