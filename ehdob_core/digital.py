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

import numpy as np
import scipy.optimize
import control as ct

from . import sampled
from .dob import dob_ss
from .model import SIGMA_STATE
from .options import DIGITAL_DEFAULTS, DISCRETISATIONS, check_keywords
from .params import PAPER, PaperParams
from .results import SimResult
from .simulate import simulate

__all__ = [
    "METHODS", "sampled_controller", "sampled_loop", "spectral_radius", "critical_sample_time",
    "simulate_sampled", "diverges", "critical_sample_time_by_simulation", "largest_held_offset",
    "chattering_amplitude", "in_layer_spectral_radius", "critical_boundary_layer", "chattering_measures",
    "sampled_chattering", "growth_per_sample", "compare_sigma_rules", "dob_estimate_gap",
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
