"""Loop analysis for the chapters: estimators, loop transfer functions, noise, stability limits.

The reusable numerics of the better-gains and measuring-the-state chapters, with tests:

* estimator options — :func:`observer_options` (poles α·default),
  :func:`differentiator_options`;
* the loop with the switching frozen — :func:`critical_eigenvalue` (the
  eigenvalue of largest real part, σ left out), :func:`broken_loop` (the
  loop transfer function at the plant input), :func:`loop_margins`;
* measurement noise — :func:`noise_gain` (stationary std of a signal per
  unit noise std, from a discrete Lyapunov equation), :func:`noise_std`;
* stability limits by :func:`scipy.optimize.brentq` on a log scale —
  :func:`differentiator_limit` (the ω_f where a state-variable filter
  destabilises or stabilises the loop), :func:`binomial_filter_limit` (the
  same for the toy loop ω_c/s), :func:`slowest_observer_scale`,
  :func:`fastest_equal_poles` (the better-gains chapter's gain within an actuator limit);
* :func:`eigenvalue_mismatch` (how far eigenvalues are from where a theorem
  puts them).
"""
from __future__ import annotations

import warnings
from dataclasses import dataclass

import numpy as np
import scipy.linalg
import scipy.optimize
import control as ct

from .blas import single_threaded
from .discretise import exact_discretisation
from .errors import check_window
from .gsmc import equal_pole_gain
from .measurement import DEFAULT_OBSERVER_POLES
from .model import SIGMA_STATE, closed_loop_poles, closed_loop_system, controller_system, stability_matrix
from .options import DEFAULT_H
from .params import PAPER, PaperParams
from .plant import plant_ss
from .reproduce import initial_error, theorem1_margin
from .simulate import simulate

__all__ = [
    "observer_options", "differentiator_options", "critical_eigenvalue", "broken_loop", "loop_margins",
    "noise_gain", "noise_std", "eigenvalue_mismatch", "differentiator_limit", "binomial_filter_limit",
    "slowest_observer_scale", "fastest_equal_poles", "filtered_derivative_limit", "gain_design_metrics",
    "equal_poles_rms_gap", "equal_poles_beating", "TRACKING_MEASURES", "tracking_measures",
    "ranking_by_measure", "gain_comparison_table", "friction_break_even", "lqr_weight_for_peak_v",
    "accuracy_and_chattering", "boundary_layer_sweep", "differentiator_max_real_part", "noise_sweep",
    "simulate_refusal", "observer_separation", "estimator_comparison", "exact_state_recovery",
    "differentiator_deviation", "friction_sensitivity", "differentiator_limits", "margins_near_limit",
    "ringing_near_limit", "noise_part_std", "noise_gain_table", "differentiator_bandwidth_sweep", "encoder_runs",
    "encoder_vs_white_noise", "noise_seed_check", "q_filter_noise_gains", "q_filter_overshoot", "friction_reversal",
    "differentiator_limit_with_fast_pole", "observer_noise_at_rms",
    "SWITCH_REFERENCES", "boundary_layer_references", "boundary_layer_table", "switching_gain_sweep",
    "command_kicks", "budget_equal_poles", "gain_families", "equal_pole_peaks", "lqr_budget_design",
    "IdealSliding", "ideal_sliding", "lqr_weight_study",
]

_RTOL = 4 * np.finfo(float).eps


def observer_options(alpha: float = 1.0, poles=DEFAULT_OBSERVER_POLES) -> dict:
    """The estimator keywords of :func:`ehdob_core.simulate` for an observer with poles ``alpha``·``poles``."""
    return dict(measurement="observer", observer_poles=tuple(float(p) for p in alpha * np.asarray(poles)))


def differentiator_options(omega_f: float) -> dict:
    """The estimator keywords of :func:`ehdob_core.simulate` for a state-variable filter of bandwidth ω_f, rad/s."""
    return dict(measurement="differentiator", omega_f=float(omega_f))


def critical_eigenvalue(scheme: str, params: PaperParams = PAPER, load: str = "paper", **measurement) -> complex:
    """The closed-loop eigenvalue (switching frozen, σ left out) with the largest real part."""
    lam = closed_loop_poles(scheme, params, load, **measurement)
    return complex(lam[np.argmax(lam.real)])


def broken_loop(scheme: str, params: PaperParams = PAPER, load: str = "paper", **measurement) -> ct.StateSpace:
    """The loop transfer function L(s) broken at the plant input: v_in → plant → sensors → controller → −v.

    With the DOB where the scheme has one; the loop is stable iff the
    Nyquist plot of L does not encircle −1 (L has no unstable poles here).
    """
    pl = plant_ss(params, load)
    pl = ct.ss(pl.A, pl.B, pl.C, pl.D, inputs=["v_in", "fric"], outputs=pl.output_labels, name="plant")
    ctrl = controller_system(scheme, params, **measurement)
    return -ct.interconnect([pl, ctrl], inplist=["v_in"], outlist=["v"], check_unused=False)


def loop_margins(L) -> tuple[float, float, float, float]:
    """(gain margin, phase margin [deg], phase-crossover and gain-crossover frequency [rad/s]) of L.

    :func:`control.margin`, with the RuntimeWarnings it raises while comparing NaNs silenced.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        return ct.margin(L)


@single_threaded
def noise_gain(scheme: str, signal: str, params: PaperParams = PAPER, load: str = "paper", h: float = DEFAULT_H,
               **measurement) -> float:
    """Stationary std of ``signal`` per unit std of the position-measurement noise (switching frozen).

    The simulator's noise model: one Gaussian draw per step h, held over the
    step.  With z⁺ = Φz + g n_k the loop over one step (σ left out) the
    stationary covariance solves X = ΦXΦᵀ + ggᵀ
    (:func:`scipy.linalg.solve_discrete_lyapunov`), and a signal c z + d n
    has the std √(c X cᵀ + d²) per unit noise std.
    """
    sys = closed_loop_system(scheme, params, load, **measurement)
    keep = [i for i, n in enumerate(sys.state_labels) if not n.endswith(SIGMA_STATE)]
    j = list(sys.input_labels).index("n")
    A = stability_matrix(sys.A, sys.state_labels)
    Phi, G, _, _ = exact_discretisation(A, sys.B[keep, j].reshape(-1, 1), np.zeros((len(keep), 0)), h)
    X = scipy.linalg.solve_discrete_lyapunov(Phi, G @ G.T, method="bilinear")
    i = list(sys.output_labels).index(signal)
    c, d = sys.C[i, keep], sys.D[i, j]
    return float(np.sqrt(c @ X @ c + d * d))


def noise_std(noisy, clean, signal: str = "v", t0: float = 0.5) -> float:
    """Std of the part of ``signal`` that noise adds: the noisy run minus the same run without noise, from t0 on."""
    m = noisy.t >= t0
    return float(np.std((getattr(noisy, signal) - getattr(clean, signal))[m]))


def eigenvalue_mismatch(found, expected) -> float:
    """Relative distance of the worst-matched ``expected`` eigenvalue from the nearest ``found`` one."""
    found, expected = np.asarray(found), np.asarray(expected)
    if found.size != expected.size:
        raise ValueError(f"found {found.size} eigenvalues, expected {expected.size}")
    return float(max(np.min(np.abs(found - e)) / abs(e) for e in expected))


def _log_root(fn, lo, hi, rtol, what):
    """x in [lo, hi] with fn(x) = 0, by brentq on log x (ValueError naming ``what`` without a sign change)."""
    a, b = fn(lo), fn(hi)
    if not (np.sign(a) * np.sign(b) < 0):
        raise ValueError(f"{what} does not change sign between {lo:g} and {hi:g} ({a:.3g}, {b:.3g})")
    return float(np.exp(scipy.optimize.brentq(lambda lx: fn(np.exp(lx)), np.log(lo), np.log(hi), xtol=rtol,
                                              rtol=_RTOL)))


@single_threaded
def differentiator_limit(scheme: str, lo: float = 100.0, hi: float = 1e5, rtol: float = 1e-6,
                         params: PaperParams = PAPER, load: str = "paper") -> float:
    """The bandwidth ω_f of a state-variable filter, in [lo, hi], where the loop changes stability.

    The root of max Re λ(ω_f) = 0 (:func:`critical_eigenvalue`) by brentq on
    log ω_f, to the relative resolution ``rtol``; the bracket must hold one
    change of stability (a sign change of max Re λ; ValueError otherwise).
    With the default bracket it is the slowest differentiator a scheme
    tolerates; the measuring-the-state chapter also brackets the edges of a window of very slow
    stable filters.
    """
    return _log_root(lambda wf: critical_eigenvalue(scheme, params, load, **differentiator_options(wf)).real,
                     lo, hi, rtol, f"max Re λ of the {scheme} loop with a differentiator")


def binomial_filter_limit(n: int, omega_c: float = 1.0, lo: float = 1e-3, hi: float = 1e3,
                          rtol: float = 1e-10) -> float:
    """Smallest ω_f for which the loop ω_c/s with the filter ω_fⁿ/(s + ω_f)ⁿ is stable.

    The roots of s(s + ω_f)ⁿ + ω_c ω_fⁿ, found by brentq on log ω_f of their
    largest real part; the closed form is ω_f*/ω_c = cosⁿ(π/2n)/tan(π/2n)
    (n ≥ 2; for n = 1 the loop is stable for every ω_f).
    """
    if not isinstance(n, (int, np.integer)) or n < 2:
        raise ValueError(f"n must be an integer ≥ 2 (for n = 1 every ω_f is stable), got {n!r}")

    def max_real_root(wf):
        poly = np.polymul([1.0, 0.0], np.poly(-wf * np.ones(n)))
        poly[-1] += omega_c * wf**n
        return float(np.max(np.roots(poly).real))
    return _log_root(max_real_root, lo * omega_c, hi * omega_c, rtol, "the largest real part of the roots")


def slowest_observer_scale(scheme: str, target_rms: float, window=(1.0, 2.0), lo: float = 1.0, hi: float = 10.0,
                           rtol: float = 1e-3, t_final: float = 2.0, **sim) -> float:
    """The pole scale α of :func:`observer_options` at which the RMS error over ``window`` equals ``target_rms``.

    brentq on log α of rms(α) − target; the RMS error must be above the
    target at ``lo`` and below it at ``hi`` (a faster observer tracks
    better).  ``**sim``: other keywords of :func:`ehdob_core.simulate`.
    """
    def excess(alpha):
        return simulate(scheme, t_final, **observer_options(alpha), **sim).rms(*window) - target_rms
    return _log_root(excess, lo, hi, rtol, f"the RMS error of {scheme} minus {target_rms:g} deg")


def fastest_equal_poles(v_limit: float, lo: float, hi: float, scheme: str = "dob+gsmc", window=(0.0, 2.0),
                        rtol: float = 1e-3, params: PaperParams = PAPER, **sim) -> float:
    """The ω₀ of :func:`ehdob_core.gsmc.equal_pole_gain` at which the peak |v| over ``window`` reaches ``v_limit``.

    brentq on log ω₀ of peak|v|(ω₀) − v_limit over the simulated run (which
    must be below the limit at ``lo`` and above it at ``hi``): the fastest
    three equal sliding poles an actuator of range ``v_limit`` allows.
    """
    def excess(w0):
        k = tuple(float(x) for x in equal_pole_gain(params, w0))
        return simulate(scheme, window[1], params=params, k=k, **sim).max_abs(*window, signal="v") - v_limit
    return _log_root(excess, lo, hi, rtol, f"the peak |v| of {scheme} minus {v_limit:g} V")


@single_threaded
def filtered_derivative_limit(scheme: str = "pid", lo: float = 100.0, hi: float = 1e4, rtol: float = 1e-6,
                              params: PaperParams = PAPER, load: str = "paper") -> float:
    """The bandwidth N of the PID's filtered derivative k_d·N s/(s + N), in [lo, hi], where the loop changes stability.

    The PID of Sec. 4 written with a realisable derivative (``derivative="filtered"``
    of :func:`ehdob_core.simulate`): the root of max Re λ(N) = 0 of the closed
    loop (switching frozen, :func:`ehdob_core.closed_loop_poles`) by brentq on
    log N, to the relative resolution ``rtol``.  With the default bracket it is
    the slowest derivative filter the loop tolerates; ``simulate`` refuses a
    slower one (an unstable loop).  The bracket must hold one change of
    stability (ValueError otherwise).  ``scheme``: a scheme whose outer
    controller is the PID.
    """
    from . import schemes
    if schemes.get(scheme).outer != "pid":
        raise ValueError(f"scheme must have the PID as its outer controller (the filtered derivative is the PID's), "
                         f"got {scheme!r}")

    def max_real(n):
        return float(np.max(closed_loop_poles(scheme, params, load, derivative="filtered", N=float(n)).real))
    return _log_root(max_real, lo, hi, rtol, f"max Re λ of the {scheme} loop with a filtered derivative")


def gain_design_metrics(k, params: PaperParams = PAPER, window=(0.0, 2.0), scheme: str = "dob+gsmc") -> dict:
    """What a sliding gain k (Eq. (10)) buys and costs on the paper's scenario.

    The points of the better-gains chapter's trade-off figure.

    Returns a dict: ``slowest`` (the smallest |Re λ| of A_n − b_n k, Eq. (18):
    the speed of the sliding motion, rad/s), ``peak_v`` (max |v| over ``window``
    of the simulated run, V), ``rms`` (RMS tracking error over ``window``, deg),
    ``Tc`` (the critical sample time of the digital loop,
    :func:`ehdob_core.critical_sample_time`, s) and ``k3`` (the acceleration
    gain, which sets Tc ≈ 2/(K_a ω_h² k₃)).
    """
    from .gsmc import closed_loop_matrix
    from .sampled import critical_sample_time
    k = tuple(float(x) for x in np.asarray(k, float).ravel())
    if len(k) != 3:
        raise ValueError(f"k must have three entries [k1, k2, k3], got {len(k)}")
    p = params.replace(k=k)
    r = simulate(scheme, window[1], params=p)
    lam = np.linalg.eigvals(closed_loop_matrix(p))
    return dict(slowest=float(np.min(np.abs(lam.real))), peak_v=r.max_abs(*window, signal="v"), rms=r.rms(*window),
                Tc=critical_sample_time(scheme, p), k3=k[2])


def equal_poles_rms_gap(omega0: float, other: str = "pid+dob", scheme: str = "dob+gsmc", t_final: float = 2.0,
                        params: PaperParams = PAPER, **sim) -> float:
    """RMS e of ``scheme`` with three sliding poles at −ω₀ minus the RMS e of ``other``, over [0, t_final].

    ``scheme`` runs with k = :func:`ehdob_core.gsmc.equal_pole_gain` (ω₀), so
    A_n − b_n k has the characteristic polynomial (s + ω₀)³ (Eq. (18));
    ``other`` runs with ``params`` as given.  Negative where ``scheme`` tracks
    better.  ``sim``: further keywords of :func:`ehdob_core.simulate` (e.g. ``h``).
    """
    if not omega0 > 0:
        raise ValueError(f"omega0 must be > 0 (poles at -omega0 in the left half-plane), got {omega0!r}")
    k = tuple(float(x) for x in equal_pole_gain(params, omega0))
    mine = simulate(scheme, t_final, params=params.replace(k=k), **sim).rms()
    return mine - simulate(other, t_final, params=params, **sim).rms()


def equal_poles_beating(lo: float, hi: float, other: str = "pid+dob", scheme: str = "dob+gsmc", xtol: float = 0.05,
                        t_final: float = 2.0, params: PaperParams = PAPER, **sim) -> float:
    """The ω₀ in [lo, hi] from which three sliding poles at −ω₀ make ``scheme`` track as well as ``other``.

    The root of :func:`equal_poles_rms_gap` by :func:`scipy.optimize.brentq`
    to the absolute resolution ``xtol`` [rad/s]; the gap must change sign
    between ``lo`` and ``hi`` (ValueError otherwise).
    """
    if not 0 < lo < hi:
        raise ValueError(f"need 0 < lo < hi, got lo={lo!r}, hi={hi!r}")

    def gap(w0):
        return equal_poles_rms_gap(w0, other, scheme, t_final, params, **sim)
    a, b = gap(lo), gap(hi)
    if not np.sign(a) * np.sign(b) < 0:
        raise ValueError(f"the RMS gap of {scheme} to {other} does not change sign between {lo:g} and {hi:g} "
                         f"({a:.3g}, {b:.3g})")
    return float(scipy.optimize.brentq(gap, lo, hi, xtol=xtol))


#: The tracking measures of the better-gains chapter (names as its table prints them).
TRACKING_MEASURES = ("RMS error", "max error", "max error, t ≥ 0.1 s")


def tracking_measures(result, window=(0.0, 2.0), after: float = 0.1) -> dict[str, float]:
    """The :data:`TRACKING_MEASURES` of a run [deg]: RMS e and max |e| over ``window``, max |e| from ``after`` on."""
    t0, t1 = (float(x) for x in window)
    if not t0 <= after < t1:
        raise ValueError(f"after must lie in the window [{t0:g}, {t1:g}), got {after!r}")
    return dict(zip(TRACKING_MEASURES, (result.rms(t0, t1), result.max_abs(t0, t1), result.max_abs(after, t1))))


def ranking_by_measure(runs, **kw) -> dict[str, bool]:
    """Per tracking measure: does the paper's ranking PID > PID+DOB > DOB+GSMC hold for these runs?

    :func:`ehdob_core.reproduce.ranking_holds` of :func:`tracking_measures` (keywords ``kw``).
    """
    from .errors import check_keywords
    from .reproduce import ranking_holds
    check_keywords("ranking_by_measure", kw, ("window", "after"))
    m = {s: tracking_measures(r, **kw) for s, r in runs.items()}
    return {name: ranking_holds({s: m[s][name] for s in m}) for name in TRACKING_MEASURES}


def gain_comparison_table(designs, schemes):
    """The better-gains chapter's table: tracking measures and max |v| per gain design and scheme.

    ``designs``: design label → scheme → SimResult.  Schemes that do not use
    k (:func:`ehdob_core.gsmc.uses_k`) are listed once, from the first design.
    """
    from .chapter import table
    from .gsmc import uses_k
    from .schemes import label
    if not designs:
        raise ValueError("designs must name at least one gain design (label -> scheme -> SimResult)")

    def row(lab, s, r):
        return [lab, label(s), *(f"{x:.3f}" for x in tracking_measures(r).values()),
                f"{r.max_abs(0, 2, signal='v'):.2f}"]
    first = next(iter(designs.values()))
    rows = [row("any (k unused)", s, first[s]) for s in schemes if not uses_k(s)]
    rows += [row(lab, s, runs[s]) for lab, runs in designs.items() for s in schemes if uses_k(s)]
    return table(["gain", "scheme", *(f"{m} [deg]" for m in TRACKING_MEASURES), "max |v| [V]"], rows, align="llrrrr")


def friction_break_even(lo: float = 0.0, hi: float | None = None, params: PaperParams = PAPER,
                        window=(0.0, 2.0)) -> float:
    """The friction torque M_f0 in [lo, hi] at which PID and PID+DOB track equally well (RMS e over ``window``).

    brentq on M_f0 (default ``hi``: the paper's M_f0); below it the PID alone wins.
    """
    hi = params.M_f0 if hi is None else hi
    if not 0 <= lo < hi:
        raise ValueError(f"need 0 <= lo < hi, got lo={lo!r}, hi={hi!r}")

    def rms_at(s, m):
        return simulate(s, window[1], params=params.replace(M_f0=m)).rms(*window)
    return float(scipy.optimize.brentq(lambda m: rms_at("pid", m) - rms_at("pid+dob", m), lo, hi))


def lqr_weight_for_peak_v(v_limit: float, lo: float = 10.0, hi: float = 1e5, Q_rest=(0.0, 0.0),
                          xtol: float = 1e-6, params: PaperParams = PAPER, window=(0.0, 2.0)) -> float:
    """The LQR weight q₁ at which DOB+GSMC's peak |v| over ``window`` is ``v_limit``.

    Q = diag(q₁, q₂, q₃) with (q₂, q₃) = ``Q_rest``, R = 1.  (Not
    :func:`ehdob_core.reproduce.lqr_within_limit`, which picks the largest
    admissible weight of a scan.)

    brentq on log q₁ in [lo, hi] to ``xtol`` (in log q₁) of the simulated
    peak |v| − v_limit, with k = :func:`ehdob_core.gsmc.lqr_gain`.
    """
    from .gsmc import as_gain, lqr_gain
    if not 0 < lo < hi:
        raise ValueError(f"need 0 < lo < hi, got lo={lo!r}, hi={hi!r}")

    def excess(lq):
        k = as_gain(lqr_gain(params, Q=(np.exp(lq), *Q_rest)))
        return simulate("dob+gsmc", window[1], params=params, k=k).max_abs(*window, signal="v") - v_limit
    return float(np.exp(scipy.optimize.brentq(excess, np.log(lo), np.log(hi), xtol=xtol)))


# --------------------------------------------------------------------------- chattering against accuracy (chapter 09)
def accuracy_and_chattering(res, t0: float = 1.0, t1: float = 2.0) -> tuple[float, float]:
    """(RMS tracking error [deg], total variation of v [V]) of a run over [t0, t1].

    ``t1`` is clipped to the end of the run (a shorter run is measured to its end).
    """
    t1 = min(t1, float(res.t[-1]))
    if not t1 > t0:
        raise ValueError(f"the window needs t0 < t1 (t1 clipped to the run's end), got t0 = {t0!r}, t1 = {t1!r}")
    return res.rms(t0, t1), res.total_variation(t0, t1)


def boundary_layer_sweep(phis, scheme: str = "dob+gsmc", window=(1.0, 2.0), **kw) -> np.ndarray:
    """:func:`accuracy_and_chattering` of ``scheme`` with the switch ``sat(s/φ)`` for every φ of ``phis``.

    Each run is :func:`ehdob_core.simulate` with ``switch="sat"``, ``phi=φ``
    and ``**kw`` (its other keywords: ``params``, ``Ts``, ``t_final``, ...).
    Returns an array of shape (len(phis), 2): RMS error (deg) and total
    variation of v (V) over ``window``.
    """
    phis = np.atleast_1d(np.asarray(phis, dtype=float))
    if phis.size == 0 or not np.all(phis > 0):
        raise ValueError(f"phis must hold layer widths > 0 (deg), got {phis!r}")
    return np.array([accuracy_and_chattering(simulate(scheme, switch="sat", phi=float(f), **kw), *window)
                     for f in phis])


# --------------------------------------------------------------------------- measuring the state (chapter 10)
def differentiator_max_real_part(scheme: str, omega_f, params: PaperParams = PAPER, load: str = "paper"):
    """max Re λ (1/s) of the loop with a state-variable filter of bandwidth ``omega_f`` (switching frozen).

    The real part of :func:`critical_eigenvalue` with
    :func:`differentiator_options`; the loop is stable where it is negative.
    A scalar ``omega_f`` gives a float, an array an array of the same shape.
    """
    wf = np.asarray(omega_f, dtype=float)
    if not np.all(wf > 0):
        raise ValueError(f"omega_f must be > 0 (rad/s), got {omega_f!r}")
    out = np.array([critical_eigenvalue(scheme, params, load, **differentiator_options(float(w))).real
                    for w in wf.ravel()]).reshape(wf.shape)
    return float(out) if out.ndim == 0 else out


def noise_sweep(scheme: str, sigmas, window=(1.0, 2.0), t0: float = 0.5, seed: int = 1, t_final: float = 2.0,
                **kw) -> dict:
    """Runs of ``scheme`` with position noise of every std of ``sigmas`` (deg), and the same run without.

    Each run is :func:`ehdob_core.simulate` with ``noise_std=σ``, ``seed`` and
    ``**kw`` (the estimator's and the other keywords).  Returns a dict:
    ``clean`` (the run without noise), and arrays over ``sigmas`` of ``rms``
    (RMS error over ``window``, deg), ``tv`` (total variation of v over
    ``window``, V) and ``vn`` (:func:`noise_std` of v from ``t0`` on, V).
    """
    sigmas = np.atleast_1d(np.asarray(sigmas, dtype=float))
    if sigmas.size == 0 or not np.all(sigmas > 0):
        raise ValueError(f"sigmas must hold noise standard deviations > 0 (deg), got {sigmas!r}")
    clean = simulate(scheme, t_final, **kw)
    noisy = [simulate(scheme, t_final, noise_std=float(sg), seed=seed, **kw) for sg in sigmas]
    return dict(clean=clean, rms=np.array([r.rms(*window) for r in noisy]),
                tv=np.array([r.total_variation(*window) for r in noisy]),
                vn=np.array([noise_std(r, clean, "v", t0) for r in noisy]))


# --------------------------------------------------------------------------- the experiments of chapter 10
def simulate_refusal(scheme: str, t_final: float = 0.05, **kw) -> str:
    """Why :func:`ehdob_core.simulate` refuses ``scheme`` with the keywords ``kw``; ``""`` if it runs.

    The message of the :class:`~ehdob_core.SimulationRefused` it raises (an
    unstable loop, a sample time too long, ...); the measuring-the-state
    chapter (notebooks/10-measuring-the-state, "Confirmation by simulation"
    and "A digital controller with an encoder") asserts what it says.
    """
    from .checks import SimulationRefused
    try:
        simulate(scheme, t_final, **kw)
    except SimulationRefused as err:
        return str(err)
    return ""


def observer_separation(schemes=None, alpha: float = 1.0, params: PaperParams = PAPER) -> dict:
    """How far the loop with an observer is from the separation principle (chapter 10, its first table).

    The separation principle puts the closed-loop eigenvalues (switching
    frozen) at those of the exact-state loop plus the observer's poles
    α·:data:`~ehdob_core.measurement.DEFAULT_OBSERVER_POLES`.  Per scheme,
    :func:`eigenvalue_mismatch` of the loop with the observer against that
    union, once with the plant equal to the nominal model and no load
    (``nominal``: rounding only) and once with ``params`` and the paper's load
    (``paper``); ``max_re`` is the largest real part of the latter (1/s).
    The controller is the GSMC of Eqs. (9)-(10) or the PID, the observer that
    of the nominal model (A_n, b_n) of Eq. (8) (:func:`ehdob_core.measurement.observer_ss`);
    the chapter's section "Three ways to get the state".

    Returns
    -------
    dict
        ``nominal``, ``paper``, ``max_re`` (scheme → float) and ``table``
        (headers, rows) for :func:`ehdob_core.chapter.table`.
    """
    from .chapter import fmt_sci
    from .schemes import label
    from .simulate import SCHEMES
    schemes = SCHEMES if schemes is None else tuple(schemes)
    if not alpha > 0:
        raise ValueError(f"alpha (the observer's pole scale) must be > 0, got {alpha!r}")
    opts, poles = observer_options(alpha), alpha * np.asarray(DEFAULT_OBSERVER_POLES)
    nom = params.nominal_as_actual()
    out = dict(nominal={}, paper={}, max_re={})
    for s in schemes:
        theorem = np.concatenate([closed_loop_poles(s, nom, "none"), poles])
        out["nominal"][s] = eigenvalue_mismatch(closed_loop_poles(s, nom, "none", **opts), theorem)
        found = closed_loop_poles(s, params, **opts)
        out["paper"][s] = eigenvalue_mismatch(found, np.concatenate([closed_loop_poles(s, params), poles]))
        out["max_re"][s] = float(found.real.max())
    rows = [[label(s), fmt_sci(out["nominal"][s]), f"{out['paper'][s]:.2f}", f"{out['max_re'][s]:.4f}"]
            for s in schemes]
    out["table"] = (["scheme", "plant = nominal model, no load: worst relative mismatch",
                     "paper's plant: worst relative mismatch", "paper's plant: max Re λ [1/s]"], rows)
    return out


def estimator_comparison(schemes, estimators: dict, window=(1.0, 2.0), t_final: float = 2.0) -> dict:
    """The scenario of Sec. 4 with every estimator for every scheme (chapter 10, "Exact states against estimated").

    ``estimators``: name → keywords of :func:`ehdob_core.simulate` (``{}``:
    exact states; :func:`observer_options`, :func:`differentiator_options`).
    A run the simulator refuses (an unstable loop) is kept as its message.

    Returns
    -------
    dict
        ``runs`` ((scheme, name) → SimResult), ``refused`` ((scheme, name) →
        the refusal's message) and ``table`` (headers, rows, align): RMS and
        max |e| (deg) and the total variation of v (V) over ``window``.
    """
    from .checks import SimulationRefused
    from .schemes import label
    if not estimators:
        raise ValueError("estimators must name at least one estimator (name -> keywords of simulate)")
    runs, refused, rows = {}, {}, []
    for s in schemes:
        for name, opts in estimators.items():
            try:
                runs[s, name] = r = simulate(s, t_final, **opts)
            except SimulationRefused as err:
                refused[s, name] = str(err)
                rows.append([label(s), name, "refused: unstable", "", ""])
                continue
            rows.append([label(s), name, f"{r.rms(*window):.3f}", f"{r.max_abs(*window):.3f}",
                         f"{r.total_variation(*window):.1f}"])
    headers = ["scheme", "state from", "RMS error [deg]", "max abs error [deg]", "TV(v) [V]"]
    return dict(runs=runs, refused=refused, table=(headers, rows, "llrrr"))


def exact_state_recovery(schemes, estimators: dict, exact: dict, window=(1.0, 2.0), t_final: float = 2.0) -> dict:
    """Fast estimators against exact states (chapter 10, "Exact states against estimated states", second table).

    Every scheme runs with every estimator of ``estimators`` (name → keywords
    of :func:`ehdob_core.simulate`); ``exact``: scheme → the exact-state run.

    Returns
    -------
    dict
        ``deviation`` ((scheme, name) → RMS error over ``window`` relative to
        the exact one, minus 1) and ``table`` (headers, rows, align).
    """
    from .schemes import label
    missing = [s for s in schemes if s not in exact]
    if missing:
        raise ValueError(f"exact must hold the exact-state run of every scheme, missing {missing}")
    dev, rows = {}, []
    for s in schemes:
        ref = exact[s].rms(*window)
        for name, opts in estimators.items():
            rms = simulate(s, t_final, **opts).rms(*window)
            dev[s, name] = d = rms / ref - 1
            rows.append([label(s), name, f"{rms:.4f}", f"{ref:.4f}", f"{100 * d:+.3f} %"])
    headers = ["scheme", "fast estimator", "RMS error [deg]", "exact states [deg]", "difference"]
    return dict(deviation=dev, table=(headers, rows, "llrrr"))


def differentiator_deviation(scheme: str, omega_fs, exact, t_final: float = 2.0) -> np.ndarray:
    """max |y − y_exact| (deg) of ``scheme`` with a state-variable filter of every bandwidth of ``omega_fs``.

    ``exact``: the exact-state run of ``scheme`` over ``t_final``.  The
    filter's lag (F(s) = ω_f³/(s + ω_f)³, :mod:`ehdob_core.measurement`) makes
    the deviation fall like 1/ω_f (chapter 10, "Exact states against estimated states").
    """
    wfs = np.atleast_1d(np.asarray(omega_fs, dtype=float))
    if wfs.size == 0 or not np.all(wfs > 0):
        raise ValueError(f"omega_fs must hold bandwidths > 0 (rad/s), got {omega_fs!r}")
    return np.array([np.max(np.abs(simulate(scheme, t_final, **differentiator_options(wf)).y - exact.y))
                     for wf in wfs])


def friction_sensitivity(scheme: str, estimators: dict, frequency: float | None = None,
                         params: PaperParams = PAPER) -> dict:
    """Loop crossover, phase margin and the friction's gain to y with every estimator (chapter 10, third table).

    For every estimator of ``estimators`` (name → keywords of
    :func:`ehdob_core.simulate`): :func:`loop_margins` of :func:`broken_loop`
    and |G_fric→y(jω)| of :func:`ehdob_core.closed_loop_system` at
    ω = 2π·``frequency`` (default: the reference's, ``params.frequency``),
    deg per unit sgn(ẏ) (the Coulomb term of the load torque, Eq. (2)).

    Returns
    -------
    dict
        ``crossover`` (rad/s), ``margin`` (deg), ``friction_gain`` (name →
        float) and ``table`` (headers, rows).
    """
    from .schemes import label
    f = params.frequency if frequency is None else frequency
    if not f > 0:
        raise ValueError(f"frequency must be > 0 (Hz), got {frequency!r}")
    w = 2 * np.pi * f
    out, rows = dict(crossover={}, margin={}, friction_gain={}), []
    for name, opts in estimators.items():
        _, pm, _, wc = loop_margins(broken_loop(scheme, params, **opts))
        sys = closed_loop_system(scheme, params, **opts)
        g = sys[sys.output_labels.index("y"), sys.input_labels.index("fric")]
        out["crossover"][name], out["margin"][name] = wc, pm
        out["friction_gain"][name] = float(np.abs(np.squeeze(g(1j * w))))
        rows.append([name, f"{wc:.0f}", f"{pm:.0f}", f"{out['friction_gain'][name]:.3f}"])
    out["table"] = ([f"{label(scheme)}, state from", "loop crossover [rad/s]", "phase margin [deg]",
                     f"|sgn(ẏ) → y| at {f:g} Hz [deg]"], rows)
    return out


def differentiator_limits(schemes=None, lo: float = 100.0, hi: float = 1e5, step: float = 1e-4,
                          params: PaperParams = PAPER) -> dict:
    """The slowest state-variable filter of every scheme and its crossing eigenvalue (chapter 10, "The limit on ω_f").

    ω_f* = :func:`differentiator_limit` in [lo, hi]; the crossing eigenvalue
    is :func:`critical_eigenvalue` just below the limit, at (1 − ``step``)·ω_f*
    (``below``), and its successor just above, at (1 + ``step``)·ω_f*
    (``above``).

    Returns
    -------
    dict
        ``omega_f`` (scheme → ω_f*, rad/s), ``below``, ``above`` (scheme →
        complex, 1/s) and ``table`` (headers, rows): ω_f* and the crossing
        frequency |Im λ| in rad/s and Hz.
    """
    from .schemes import label
    from .simulate import SCHEMES
    if not 0 < step < 1:
        raise ValueError(f"step must lie in (0, 1) (a relative offset from the limit), got {step!r}")
    schemes = SCHEMES if schemes is None else tuple(schemes)
    out, rows = dict(omega_f={}, below={}, above={}), []
    for s in schemes:
        out["omega_f"][s] = wf = differentiator_limit(s, lo, hi, params=params)
        out["below"][s] = critical_eigenvalue(s, params, **differentiator_options(wf * (1 - step)))
        out["above"][s] = critical_eigenvalue(s, params, **differentiator_options(wf * (1 + step)))
        f_c = abs(out["below"][s].imag)
        rows.append([label(s), f"{wf:.1f}", f"{f_c:.1f}", f"{f_c / (2 * np.pi):.1f}"])
    out["table"] = (["scheme", "limit ωf* [rad/s]", "crossing frequency [rad/s]", "crossing frequency [Hz]"], rows)
    return out


def margins_near_limit(omega_f_star: dict, factors=(0.99, 1.01), params: PaperParams = PAPER) -> dict:
    """Gain and phase margins just below and just above each differentiator limit (chapter 10, "Nyquist check").

    ``omega_f_star``: scheme → ω_f* (:func:`differentiator_limits`); the
    loop :func:`broken_loop` with a filter at ``factors`` [0]·ω_f* and [1]·ω_f*.

    Returns
    -------
    dict
        ``phase`` and ``gain`` (scheme → (below, above); deg and absolute),
        ``crossover`` (scheme → the gain crossover above the limit, rad/s) and
        ``table`` (headers, rows).
    """
    from .schemes import label
    lo, hi = (float(f) for f in factors)
    if not 0 < lo < 1 < hi:
        raise ValueError(f"factors must be (below, above) with 0 < below < 1 < above, got {factors!r}")
    out, rows = dict(phase={}, gain={}, crossover={}), []
    for s, wf in omega_f_star.items():
        (gm_lo, pm_lo, _, _), (gm_hi, pm_hi, _, wc_hi) = (
            loop_margins(broken_loop(s, params, **differentiator_options(f * wf))) for f in (lo, hi))
        out["phase"][s], out["gain"][s], out["crossover"][s] = (pm_lo, pm_hi), (gm_lo, gm_hi), wc_hi
        rows.append([label(s), f"{pm_lo:+.2f}", f"{pm_hi:+.2f}", f"{gm_lo:.3f}", f"{gm_hi:.3f}"])
    out["table"] = (["scheme", f"PM at {lo:g} ωf* [deg]", f"PM at {hi:g} ωf* [deg]", f"GM at {lo:g} ωf*",
                     f"GM at {hi:g} ωf*"], rows)
    return out


def ringing_near_limit(exact: dict, omega_f_star: dict, crossing: dict, factor: float = 1.02,
                       window=(1.0, 2.0), t0: float = 0.5, f_min: float = 10.0, t_final: float = 2.0) -> dict:
    """The ring of v just above the differentiator limit (chapter 10, "Confirmation by simulation", its table).

    Every scheme of ``omega_f_star`` (scheme → ω_f*) runs with a filter at
    ``factor``·ω_f*; the ring is what the filter adds to v (the run minus
    ``exact``, the exact-state run, from ``t0`` on).  Its spectral peak
    (Hann window, above ``f_min`` Hz) is compared with the eigenvalue of the
    loop there nearest to ``crossing`` (scheme → the crossing eigenvalue).

    Returns
    -------
    dict
        ``runs`` (scheme → SimResult), ``peak_hz``, ``eigen_hz`` (Im λ/2π),
        ``damping`` (ζ = −Re λ/|λ|), ``tv`` (scheme → (TV(v), TV(v) with exact
        states) over ``window``) and ``table`` (headers, rows).
    """
    from .schemes import label
    if not factor > 1:
        raise ValueError(f"factor must be > 1 (a stable filter above the limit), got {factor!r}")
    out, rows = dict(runs={}, peak_hz={}, eigen_hz={}, damping={}, tv={}), []
    for s, wf in omega_f_star.items():
        opts = differentiator_options(factor * wf)
        out["runs"][s] = r = simulate(s, t_final, **opts)
        v = (r.v - exact[s].v)[r.t >= t0]
        spec, freq = np.abs(np.fft.rfft(v * np.hanning(v.size))), np.fft.rfftfreq(v.size, r.h)
        lam = closed_loop_poles(s, **opts)
        crit = lam[np.argmin(np.abs(lam - crossing[s]))]
        out["peak_hz"][s] = float(freq[np.argmax(spec * (freq > f_min))])
        out["eigen_hz"][s], out["damping"][s] = abs(crit.imag) / (2 * np.pi), -crit.real / abs(crit)
        out["tv"][s] = (r.total_variation(*window), exact[s].total_variation(*window))
        rows.append([label(s), f"{out['peak_hz'][s]:.1f}", f"{out['eigen_hz'][s]:.1f}", f"{out['damping'][s]:.3f}",
                     *(f"{x:.1f}" for x in out["tv"][s])])
    out["table"] = (["scheme", "peak of v's spectrum [Hz]", "Im λ/2π [Hz]", "damping ratio ζ", "TV(v) [V]",
                     "TV(v), exact states [V]"], rows)
    return out


def noise_part_std(scheme: str, sigma: float, signal: str = "v", seed: int = 1, t0: float = 0.5,
                   t_final: float = 2.0, **kw) -> float:
    """:func:`noise_std` of ``signal`` between a run with position noise of std ``sigma`` (deg) and the same without.

    Both runs are :func:`ehdob_core.simulate` of ``scheme`` with ``**kw``; the
    noisy one with ``noise_std=sigma`` and ``seed``.  Divided by ``sigma`` it
    is the simulated counterpart of :func:`noise_gain` (chapter 10, "Noise: what
    it does to tracking and to smoothness", "The DOB passes measurement noise to d̂", the exercises).
    """
    if not sigma > 0:
        raise ValueError(f"sigma must be > 0 (a noise std, deg), got {sigma!r}")
    noisy = simulate(scheme, t_final, noise_std=sigma, seed=seed, **kw)
    return noise_std(noisy, simulate(scheme, t_final, **kw), signal, t0)


def noise_gain_table(cases, sigma: float, seed: int = 2, t0: float = 0.5, t_final: float = 2.0) -> dict:
    """Predicted against simulated noise in v, per unit noise std (chapter 10, "Noise: ...", its table).

    ``cases``: (scheme, estimator name, keywords of :func:`ehdob_core.simulate`)
    triples.  The prediction is :func:`noise_gain` of v with the linear load
    (the Lyapunov equation of the frozen loop); the simulation is
    :func:`noise_part_std` / σ with the linear load and with the paper's.

    Returns
    -------
    dict
        ``predicted`` ((scheme, name) → V/deg), ``simulated`` ((scheme, name)
        → (linear load, paper's load), V/deg) and ``table`` (headers, rows, align).
    """
    from .schemes import label
    out, rows = dict(predicted={}, simulated={}), []
    for s, name, opts in cases:
        pred = noise_gain(s, "v", load="linear", **opts)
        sim = tuple(noise_part_std(s, sigma, "v", seed, t0, t_final, load=ld, **opts) / sigma
                    for ld in ("linear", "paper"))
        out["predicted"][s, name], out["simulated"][s, name] = pred, sim
        rows.append([label(s), name, f"{pred:.2f}", f"{sim[0]:.2f}", f"{sim[1]:.2f}"])
    out["table"] = (["scheme", "state from", "predicted std(v)/σn [V/deg]", "simulated, linear load",
                     "simulated, paper's load"], rows, "llrrr")
    return out


def differentiator_bandwidth_sweep(scheme: str, omega_fs, sigma: float, window=(1.0, 2.0), seed: int = 1,
                                   t_final: float = 2.0) -> dict:
    """``scheme`` with a state-variable filter of every ω_f of ``omega_fs`` (chapter 10, "Bandwidth against ...").

    Per ω_f a run without noise and one with position noise of std ``sigma``
    (deg, ``seed``), and the linear prediction :func:`noise_gain` of v.

    Returns
    -------
    dict of arrays over ``omega_fs``
        ``rms`` (RMS error of the clean run over ``window``, deg),
        ``tv_clean``, ``tv_noisy`` (total variation of v over ``window``, V)
        and ``gain`` (std(v)/σ_n predicted, V/deg).
    """
    wfs = np.atleast_1d(np.asarray(omega_fs, dtype=float))
    if wfs.size == 0 or not np.all(wfs > 0):
        raise ValueError(f"omega_fs must hold bandwidths > 0 (rad/s), got {omega_fs!r}")
    out = {k: [] for k in ("rms", "tv_clean", "tv_noisy", "gain")}
    for wf in wfs:
        clean, noisy = (simulate(scheme, t_final, noise_std=sg, seed=seed, **differentiator_options(wf))
                        for sg in (0.0, sigma))
        for k, x in zip(out, (clean.rms(*window), clean.total_variation(*window), noisy.total_variation(*window),
                              noise_gain(scheme, "v", **differentiator_options(wf)))):
            out[k].append(x)
    return {k: np.array(v) for k, v in out.items()}


def encoder_runs(cases: dict, Ts: float, steps, window=(1.0, 2.0), t_final: float = 2.0,
                 params: PaperParams = PAPER) -> dict:
    """Digital runs at ``Ts`` with an encoder of every step of ``steps`` (chapter 10, "A digital controller ...").

    ``cases``: (scheme, estimator name) → keywords of :func:`ehdob_core.simulate`;
    a step δy of 0 is no encoder (``quantization=0``).

    Returns
    -------
    dict
        ``Ts``, ``steps``, ``window``; ``rho`` (key → :func:`ehdob_core.sampled_spectral_radius` at ``Ts``),
        ``rms`` and ``tv`` (key → arrays over ``steps``: RMS error, deg, and
        total variation of v, V, over ``window``), ``rms_table`` and
        ``tv_table`` (headers, rows, align).
    """
    from .sampled import sampled_spectral_radius
    from .schemes import label
    steps = [float(dy) for dy in steps]
    if not steps or min(steps) < 0:
        raise ValueError(f"steps must hold encoder steps >= 0 (deg; 0: no encoder), got {steps!r}")
    out = dict(Ts=Ts, steps=steps, window=tuple(window), rho={}, rms={}, tv={})
    for (s, name), opts in cases.items():
        out["rho"][s, name] = sampled_spectral_radius(s, Ts, params, **opts)
        rr = [simulate(s, t_final, Ts=Ts, quantization=dy, params=params, **opts) for dy in steps]
        out["rms"][s, name] = np.array([r.rms(*window) for r in rr])
        out["tv"][s, name] = np.array([r.total_variation(*window) for r in rr])
    cols = ["scheme", "state from"] + [("no encoder" if dy == 0 else f"δy = {dy:g} deg") for dy in steps]
    align = "ll" + "r" * len(steps)
    for what, fmt in (("rms", ".3f"), ("tv", ".1f")):
        rows = [[label(s), name, *(f"{x:{fmt}}" for x in out[what][s, name])] for s, name in cases]
        out[f"{what}_table"] = (cols, rows, align)
    return out


def encoder_vs_white_noise(encoder: dict, cases: dict, window=(1.0, 2.0), seed: int = 1,
                           t_final: float = 2.0) -> dict:
    """The encoder of :func:`encoder_runs` against white noise of the same variance δy²/12 (chapter 10, its table).

    For every case of ``cases`` (a part of the encoder's, key → keywords of
    :func:`ehdob_core.simulate`) and every step δy > 0 of the encoder, the
    total variation of v over ``window`` with the encoder and with white
    position noise of std δy/√12 (``seed``), at the encoder's sample time.

    Returns
    -------
    dict
        ``steps`` (the δy > 0), ``encoder`` and ``white`` (key → arrays over
        them, V) and ``table`` (headers, rows, align): one row each.
    """
    from .schemes import label
    idx = [i for i, dy in enumerate(encoder["steps"]) if dy > 0]
    steps = [encoder["steps"][i] for i in idx]
    if not steps:
        raise ValueError("the encoder runs must include a step δy > 0")
    if tuple(window) != encoder["window"]:           # the encoder's TV is taken over its runs' window
        raise ValueError(f"window must be the encoder runs' window {encoder['window']}, got {window!r}")
    out, rows = dict(steps=steps, encoder={}, white={}), []
    for (s, name), opts in cases.items():
        out["encoder"][s, name] = tv_q = encoder["tv"][s, name][idx]
        out["white"][s, name] = tv_n = np.array([
            simulate(s, t_final, Ts=encoder["Ts"], noise_std=dy / np.sqrt(12), seed=seed, **opts).total_variation(
                *window) for dy in steps])
        rows += [[label(s), name, kind, *(f"{x:.1f}" for x in tv)] for kind, tv in (("encoder", tv_q),
                                                                                   ("white noise", tv_n))]
    headers = ["scheme", "state from", "measurement error"] + [f"δy = {dy:g} deg" for dy in steps]
    out["table"] = (headers, rows, "lll" + "r" * len(steps))
    return out


def noise_seed_check(scheme: str, sigma: float, seeds=(11, 12), signal: str = "d_hat", t0: float = 0.5,
                     t_final: float = 1.0, **kw) -> dict:
    """Is the simulator's noise reproducible from its seed, and of the same size for another? (chapter 10)

    Runs ``scheme`` (``**kw``: keywords of :func:`ehdob_core.simulate`) twice with
    noise of std ``sigma`` and ``seeds[0]``, once with ``seeds[1]`` and once
    without noise.

    Returns
    -------
    dict
        ``repeatable`` (y, v and d̂ of the two runs with one seed are equal),
        ``differs`` (v of the other seed is not) and ``ratio`` (the
        :func:`noise_std` of ``signal`` of the first seed over that of the other).
    """
    if len(seeds) != 2 or seeds[0] == seeds[1]:
        raise ValueError(f"seeds must be two different seeds, got {seeds!r}")
    a, b, c = (simulate(scheme, t_final, noise_std=sigma, seed=sd, **kw) for sd in (seeds[0], seeds[0], seeds[1]))
    clean = simulate(scheme, t_final, **kw)
    return dict(repeatable=all(np.array_equal(getattr(a, n), getattr(b, n)) for n in ("y", "v", "d_hat")),
                differs=not np.array_equal(a.v, c.v),
                ratio=noise_std(a, clean, signal, t0) / noise_std(c, clean, signal, t0))


def q_filter_noise_gains(taus, params: PaperParams = PAPER) -> dict:
    """What the Q-filter's time constant τ of Eq. (7) does to the DOB's noise (chapter 10, the exercise on τ).

    Per τ of ``taus``: the high-frequency gain 4/(K_an ω_hn² τ³) of Q·G_n⁻¹
    (:func:`ehdob_core.dob.high_frequency_gain`), the linear noise gain of d̂
    of PID+DOB with the linear load (:func:`noise_gain`) and the small-gain
    margin ‖QΔ‖∞ (:func:`ehdob_core.dob.small_gain_margin`).

    Returns
    -------
    dict of arrays over ``taus``
        ``hf`` and ``noise_gain`` (V/deg) and ``small_gain``.
    """
    from .dob import high_frequency_gain, q_filter, q_gn_inverse, small_gain_margin
    from .plant import nominal_plant_tf
    taus = np.atleast_1d(np.asarray(taus, dtype=float))
    if taus.size == 0 or not np.all(taus > 0):
        raise ValueError(f"taus must hold time constants > 0 (s), got {taus!r}")
    rows = []
    for tau in taus:
        p = params.replace(tau=float(tau))
        rows.append((high_frequency_gain(q_gn_inverse(q_filter(float(tau)), nominal_plant_tf(p))),
                     noise_gain("pid+dob", "d_hat", p, load="linear"), small_gain_margin(p)))
    return dict(zip(("hf", "noise_gain", "small_gain"), (np.array(c) for c in zip(*rows))))


def q_filter_overshoot(tau: float, n_points: int = 4001) -> float:
    """Relative overshoot of the step response of the paper's Q-filter, Eq. (7) (chapter 10, the d̂ section).

    max of the step response of :func:`ehdob_core.dob.q_filter` (τ) over
    [0, 20τ] on ``n_points`` points, minus 1: the zero of 4τs + 1 makes it
    overshoot, so d̂ overshoots a step of d.
    """
    from .dob import q_filter
    if not tau > 0:
        raise ValueError(f"tau must be > 0 (the Q-filter's time constant, s), got {tau!r}")
    step = ct.step_response(q_filter(tau), T=np.linspace(0, 20 * tau, n_points))
    return float(np.max(step.outputs)) - 1


def friction_reversal(result, t0: float, t1: float) -> dict:
    """d and d̂ (Eqs. (3)-(6)) of a DOB run over [t0, t1], around a friction reversal (chapter 10, the d̂ figure).

    Returns a dict: ``d_max`` (max |d|, V), ``dhat_max`` (max d̂, V) and
    ``n_flip`` (the sign changes of ẏ, i.e. of the Coulomb friction).
    """
    if not t0 < t1:
        raise ValueError(f"the window needs t0 < t1, got t0 = {t0!r}, t1 = {t1!r}")
    m = (result.t >= t0) & (result.t <= t1)
    if not m.any():
        raise ValueError(f"the run has no sample in [{t0:g}, {t1:g}]")
    return dict(d_max=float(np.max(np.abs(result.d[m]))), dhat_max=float(np.max(result.d_hat[m])),
                n_flip=int(np.sum(np.diff(np.sign(result.ydot[m])) != 0)))


def differentiator_limit_with_fast_pole(fast_pole: float, scheme: str = "gsmc", lo: float = 100.0,
                                        hi: float = 1e5, params: PaperParams = PAPER) -> tuple[np.ndarray, float]:
    """(k, ω_f*): the paper's slow sliding pair kept, its fast pole moved to ``fast_pole`` (chapter 10, exercise).

    k = :func:`ehdob_core.gsmc.place_gain` of the slow complex pair of
    A_n − b_n k (Eq. (18)) and ``fast_pole`` (1/s, < 0); ω_f* =
    :func:`differentiator_limit` of ``scheme`` with that k, in [lo, hi].
    """
    from .gsmc import as_gain, place_gain, slow_pole
    if not fast_pole < 0:
        raise ValueError(f"fast_pole must be < 0 (a stable real pole, 1/s), got {fast_pole!r}")
    slow = slow_pole(params)
    k = place_gain(params, [slow, np.conj(slow), float(fast_pole)])
    return k, differentiator_limit(scheme, lo, hi, params=params.replace(k=as_gain(k)))


def observer_noise_at_rms(scheme: str, target_rms: float, sigma: float, window=(1.0, 2.0), lo: float = 1.0,
                          hi: float = 10.0, rtol: float = 1e-3, seed: int = 1, t0: float = 0.5,
                          t_final: float = 2.0) -> tuple[float, float]:
    """(α, noise in v): the slowest observer that tracks to ``target_rms``, and its noise (chapter 10, an exercise).

    α = :func:`slowest_observer_scale` in [lo, hi]; the noise is
    :func:`noise_part_std` of v (V) with position noise of std ``sigma`` (deg).
    """
    alpha = slowest_observer_scale(scheme, target_rms, window, lo, hi, rtol=rtol, t_final=t_final)
    return alpha, noise_part_std(scheme, sigma, "v", seed, t0, t_final, **observer_options(alpha))


# --------------------------------------------------------------------------- chattering against accuracy: experiments
#: The three references of the boundary-layer sweep (chapter 09): label -> keywords of simulate.
SWITCH_REFERENCES = {"sgn": {}, "eq": dict(switch="eq"), "q = 0": dict(q=0.0)}


def boundary_layer_references(scheme: str = "dob+gsmc", window=(1.0, 2.0), **kw) -> dict:
    """:func:`accuracy_and_chattering` of the three references of the boundary-layer sweep.

    Chapter "Chattering against accuracy", the sweep's table: the relay
    sgn(s) of Eq. (10), ideal sliding (the equivalent control, ``switch="eq"``)
    and no switching term (``q = 0``), as in :data:`SWITCH_REFERENCES`.

    Parameters
    ----------
    scheme : str
        A scheme with a switching function.
    window : (float, float)
        The window (s) of :func:`accuracy_and_chattering`.
    **kw
        The other keywords of :func:`ehdob_core.simulate` (``params``, ``Ts``, ``t_final``, ...).

    Returns
    -------
    dict
        Label -> (RMS error [deg], total variation of v [V]).
    """
    return {lab: accuracy_and_chattering(simulate(scheme, **kw, **ref), *window)
            for lab, ref in SWITCH_REFERENCES.items()}


def boundary_layer_table(refs: dict) -> tuple[list[str], list[list[str]]]:
    """``(headers, rows)`` of the boundary-layer chapter's table of references.

    Parameters
    ----------
    refs : dict
        Scenario -> :func:`boundary_layer_references` (a non-empty dict each; ValueError otherwise).

    Returns
    -------
    (list of str, list of list of str)
        One row per scenario and reference: RMS error and total variation of v.
    """
    if not refs or any(not isinstance(r, dict) or not r for r in refs.values()):
        raise ValueError("refs must map each scenario to a dict label -> (RMS error, total variation)")
    return (["scenario", "switch", "RMS error 1-2 s [deg]", "TV(v) 1-2 s [V]"],
            [[name, lab, f"{a:.4f}", f"{b:.1f}"] for name in refs for lab, (a, b) in refs[name].items()])


def switching_gain_sweep(qs, phis, scheme: str = "dob+gsmc", params: PaperParams = PAPER, window=(1.0, 2.0),
                         rise: float = 1.05, **kw) -> dict:
    """The boundary-layer sweep at several switching gains q, with condition (2) of Theorem 1 at each.

    Chapter "Chattering against accuracy", exercise on the switching gain: for
    every q of ``qs``, :func:`boundary_layer_sweep` over ``phis`` with
    ``params.replace(q=q)`` and :func:`ehdob_core.reproduce.theorem1_margin` of the
    relay's run over ``window``.

    Parameters
    ----------
    qs : iterable of float
        Switching gains (V), each > 0.
    phis : array_like
        Layer widths (deg), each > 0, thinnest first.
    scheme : str
        A scheme with a DOB and a switching function.
    params : PaperParams
        The scenario, whose q is replaced.
    window : (float, float)
        The window (s) of every measure.
    rise : float
        The factor (> 1) over the plateau that marks the onset of the accuracy price.
    **kw
        The other keywords of :func:`ehdob_core.simulate`.

    Returns
    -------
    dict
        q -> dict: ``plateau`` (the RMS error of the thinnest layer, deg),
        ``onset`` (the thinnest φ whose RMS error exceeds ``rise`` times the
        plateau, divided by q; NaN if none does), ``sup`` (sup |d̃|, V) and
        ``holds`` (q > sup |d̃|, condition (2)).
    """
    qs = [float(q) for q in qs]
    if not qs or not all(np.isfinite(q) and q > 0 for q in qs):
        raise ValueError(f"qs must hold switching gains > 0 (V), got {qs!r}")
    if not rise > 1:
        raise ValueError(f"rise must be > 1, got {rise!r}")
    phis = np.atleast_1d(np.asarray(phis, dtype=float))
    out = {}
    for q in qs:
        p = params.replace(q=q)
        rms_q = boundary_layer_sweep(phis, scheme, window, params=p, **kw)[:, 0]
        margin = theorem1_margin(simulate(scheme, params=p, **kw), *window)
        above = rms_q > rise * rms_q[0]
        out[q] = dict(plateau=rms_q[0], onset=phis[np.argmax(above)] / q if above.any() else float("nan"),
                      sup=margin["sup_d_tilde"], holds=margin["holds"])
    return out


# --------------------------------------------------------------------------- the better-gains chapter's experiments (chapter 08)
def command_kicks(runs, params: PaperParams = PAPER, window=(0.0, 2.0)) -> dict:
    """The actuator budget of the better-gains chapter: the PID's peak command and both kicks v(0).

    ``runs``: scheme → :class:`~ehdob_core.results.SimResult` with ``"pid"`` and
    ``"dob+gsmc"`` of the paper's scenario.  Returns ``V`` (the PID's max |v|
    over ``window``, V) and ``t_peak`` (when it comes, s); ``pid_v0`` (the
    closed form k_p e(0) + k_d ė(0) of the PID's kick) and ``pid_v0_sim``
    (the run's v(0)); ``gsmc_v0`` (u(0) of Eq. (10),
    :func:`ehdob_core.gsmc.initial_control`), ``gsmc_v0_sim`` and
    ``gsmc_peak`` (the DOB+GSMC run's v(0) and max |v| over ``window``).
    """
    from .gsmc import initial_control
    missing = [s for s in ("pid", "dob+gsmc") if s not in runs]
    if missing:
        raise ValueError(f"runs must contain 'pid' and 'dob+gsmc'; missing {missing}")
    t0, t1 = check_window(window)
    r_pid, r_g = runs["pid"], runs["dob+gsmc"]
    x_e0 = initial_error(params)
    return dict(V=r_pid.max_abs(t0, t1, signal="v"), t_peak=float(r_pid.t[np.argmax(np.abs(r_pid.v))]),
                pid_v0=params.k_p * x_e0[0] + params.k_d * x_e0[1], pid_v0_sim=float(r_pid.v[0]),
                gsmc_v0=initial_control(params), gsmc_v0_sim=float(r_g.v[0]),
                gsmc_peak=r_g.max_abs(t0, t1, signal="v"))


def budget_equal_poles(v_limit: float, lo: float, hi: float, params: PaperParams = PAPER) -> dict:
    """The fastest three equal sliding poles within a command budget (the better-gains chapter's k*).

    ``w0_bar``: the ω₀ in [lo, hi] whose kick v(0) (:func:`ehdob_core.gsmc.equal_pole_kick`,
    closed form) equals ``v_limit`` (brentq; the kick must rise through it on
    [lo, hi]); ``w0``: the ω₀ whose simulated peak |v| over 0-2 s equals it
    (:func:`fastest_equal_poles` on [w0_bar/2, w0_bar], rtol 1e-6; the peak
    comes just after the kick, so w0 < w0_bar); ``k`` (its gain,
    :func:`ehdob_core.gsmc.equal_pole_gain`) and ``params`` (``params`` with
    that k).
    """
    from .gsmc import as_gain, equal_pole_kick
    if not (np.isfinite(v_limit) and v_limit > 0):
        raise ValueError(f"v_limit must be finite and > 0 V, got {v_limit!r}")
    if not 0 < lo < hi:
        raise ValueError(f"need 0 < lo < hi, got lo={lo!r}, hi={hi!r}")
    w0_bar = float(scipy.optimize.brentq(lambda w0: equal_pole_kick(params, w0) - v_limit, lo, hi))
    w0 = fastest_equal_poles(v_limit, 0.5 * w0_bar, w0_bar, rtol=1e-6, params=params)
    k = equal_pole_gain(params, w0)
    return dict(w0_bar=w0_bar, w0=w0, k=k, params=params.replace(k=as_gain(k)))


def gain_families(omega0s, q_paper, q_free, params: PaperParams = PAPER) -> dict:
    """The three gain families of the better-gains chapter's trade-off figure, as :func:`gain_design_metrics`.

    ``"three equal poles"`` (:func:`ehdob_core.gsmc.equal_pole_gain` at each ω₀ of
    ``omega0s``), ``"LQR diag(q1, .01, .01)"`` (the paper's weights with q₁ from
    ``q_paper``) and ``"LQR diag(q1, 0, 0)"`` (q₁ from ``q_free``,
    :func:`ehdob_core.gsmc.lqr_gain`, R = 1): a list of metric dicts each.
    """
    from .gsmc import PAPER_LQR_Q, lqr_gain
    grids = {}
    for name, values in (("omega0s", omega0s), ("q_paper", q_paper), ("q_free", q_free)):
        v = np.asarray(values, float).ravel()
        if v.size == 0 or not np.all(np.isfinite(v) & (v > 0)):
            raise ValueError(f"{name} must be a non-empty sequence of finite values > 0, got {values!r}")
        grids[name] = v
    metrics = lambda k: gain_design_metrics(k, params)
    return {"three equal poles": [metrics(equal_pole_gain(params, w)) for w in grids["omega0s"]],
            "LQR diag(q1, .01, .01)": [metrics(lqr_gain(params, Q=(q, *PAPER_LQR_Q[1:]))) for q in grids["q_paper"]],
            "LQR diag(q1, 0, 0)": [metrics(lqr_gain(params, Q=(q, 0.0, 0.0))) for q in grids["q_free"]]}


def equal_pole_peaks(omega0s, after: float = 0.05, params: PaperParams = PAPER, t_final: float = 2.0) -> dict:
    """When the peak command of DOB+GSMC comes along the equal-pole family, and the error left after the kick.

    For each ω₀ of ``omega0s`` (k = :func:`ehdob_core.gsmc.equal_pole_gain`):
    ``t_peak`` (the time of max |v|, s) and ``late_e`` (max |e| over
    [``after``, ``t_final``], deg) of the paper's scenario; arrays.
    """
    from .gsmc import as_gain
    w = np.asarray(omega0s, float).ravel()
    if w.size == 0 or not np.all(np.isfinite(w) & (w > 0)):
        raise ValueError(f"omega0s must be a non-empty sequence of finite values > 0 rad/s, got {omega0s!r}")
    if not 0 <= after < t_final:
        raise ValueError(f"need 0 ≤ after < t_final, got after={after!r}, t_final={t_final!r}")
    runs = [simulate("dob+gsmc", t_final, params=params, k=as_gain(equal_pole_gain(params, x))) for x in w]
    return dict(t_peak=np.array([r.t[np.argmax(np.abs(r.v))] for r in runs]),
                late_e=np.array([r.max_abs(after, t_final) for r in runs]))


def lqr_budget_design(v_limit: float, lo: float = 10.0, hi: float = 1e5, params: PaperParams = PAPER) -> dict:
    """The LQR gain of Q = diag(q₁, 0, 0), R = 1 whose DOB+GSMC run meets a command budget (exercise of chapter 08).

    ``q1`` (:func:`lqr_weight_for_peak_v` on [lo, hi]: peak |v| over 0-2 s = ``v_limit``),
    ``k`` (:func:`ehdob_core.gsmc.lqr_gain`), ``metrics`` (:func:`gain_design_metrics`)
    and ``poles`` (the eigenvalues of A_n − b_n k, Eq. (18)).
    """
    from .gsmc import closed_loop_matrix, lqr_gain
    if not (np.isfinite(v_limit) and v_limit > 0):
        raise ValueError(f"v_limit must be finite and > 0 V, got {v_limit!r}")
    q1 = lqr_weight_for_peak_v(v_limit, lo, hi, Q_rest=(0, 0), params=params)
    k = lqr_gain(params, Q=(q1, 0.0, 0.0))
    return dict(q1=q1, k=k, metrics=gain_design_metrics(k, params), poles=np.linalg.eigvals(closed_loop_matrix(params, k)))


# --------------------------------------------------------------------------- the global-sliding-mode chapter (03)
@dataclass(frozen=True)
class IdealSliding:
    """Ideal sliding simulated and predicted, as :func:`ideal_sliding` returns it.

    Attributes
    ----------
    run : ehdob_core.results.SimResult
        DOB+GSMC with the equivalent control (``switch="eq"``), no load, actual plant = nominal model.
    t : numpy.ndarray
        Every ``every``-th time of the run, s.
    e : numpy.ndarray
        The tracking error Eq. (18) predicts at ``t``, x_e(t) = expm((A_n − b_n k) t) x_e(0), first entry (deg).
    x_e0 : numpy.ndarray
        The initial error x_e(0) of the scenario (deg, deg/s, deg/s²).
    every : int
        Steps of the run between two predicted points.
    """

    run: object
    t: np.ndarray
    e: np.ndarray
    x_e0: np.ndarray
    every: int

    def deviation(self, result=None) -> float:
        """max |e_predicted − e| of ``result`` (default :attr:`run`) at the predicted times, deg.

        ``result`` must share the run's time grid (the same step and horizon, or longer).
        """
        r = self.run if result is None else result
        return float(np.max(np.abs(self.e - r.e[::self.every][:self.t.size])))

    def rms(self, t1: float) -> float:
        """RMS of the predicted error over [0, t1] (trapezoidal rule on the predicted points), deg."""
        if not np.isfinite(t1) or not 0 < t1 <= self.t[-1]:
            raise ValueError(f"t1 must lie in (0, {self.t[-1]:g}] s, got {t1!r}")
        m = self.t <= t1
        return float(np.sqrt(np.trapezoid(self.e[m]**2, self.t[m]) / t1))


def ideal_sliding(params: PaperParams = PAPER, t_final: float = 4.0, every: int = 400) -> IdealSliding:
    """The sliding motion of Eq. (18) predicted in closed form and simulated with the equivalent control.

    The global-sliding-mode chapter, "The poles of A_n − b_n k and the predicted tracking error"
    (Fig. 4.1): with no load, the
    actual plant equal to the nominal model and the equivalent control of
    Eq. (17) in place of sgn(s), the simulated error must follow
    x_e(t) = expm((A_n − b_n k) t) x_e(0) (:func:`ehdob_core.gsmc.sliding_error_response`)
    and s stay 0.  The prediction is evaluated every ``every`` steps of the run
    (one matrix exponential per point).

    Parameters
    ----------
    params : PaperParams
        The scenario, the nominal model and the gains c, k (Theorem 1 holding).
    t_final : float
        Horizon, s, > 0.
    every : int
        Steps of the simulation between two predicted points, ≥ 1.
    """
    from .gsmc import sliding_error_response

    if isinstance(every, bool) or not isinstance(every, (int, np.integer)) or every < 1:
        raise ValueError(f"every must be an integer ≥ 1 (simulation steps), got {every!r}")
    run = simulate("dob+gsmc", t_final=t_final, params=params.nominal_as_actual(), load="none", switch="eq")
    t = run.t[::every]
    x_e0 = initial_error(params)
    return IdealSliding(run=run, t=t, e=sliding_error_response(t, x_e0, params)[0], x_e0=x_e0, every=int(every))


def lqr_weight_study(q1s, params: PaperParams = PAPER, t_final: float = 2.0, n: int = 161) -> dict:
    """Sliding gains k from several LQR weights q1: predicted sliding motion, full runs and slow poles.

    The global-sliding-mode chapter, "Playing with q and k" (Fig. 4.2): for each q1 the gain of
    Q = diag(q1, 0.01, 0.01), R = 1 (:func:`ehdob_core.gsmc.lqr_variant`), the
    error Eq. (18) predicts on ``n`` points of [0, t_final], the paper's full
    DOB+GSMC scenario with that gain, and the slowest sliding pole.

    Parameters
    ----------
    q1s : sequence of float
        Weights on the position error, > 0.
    params : PaperParams
        The scenario and the nominal model.
    t_final : float
        Horizon, s, > 0.
    n : int
        Points of the predicted error, ≥ 2.

    Returns
    -------
    dict
        ``t`` (the prediction's grid, s), and ``e``, ``runs``, ``slow``:
        dicts keyed by q1 of the predicted error (deg), the SimResult and the
        slow pole (complex, 1/s).
    """
    from .gsmc import lqr_variant, sliding_error_response, slow_pole

    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
        raise ValueError(f"n must be an integer ≥ 2 (prediction points), got {n!r}")
    if not np.isfinite(t_final) or t_final <= 0:
        raise ValueError(f"t_final must be finite and > 0 s, got {t_final!r}")
    variants = {float(q1): lqr_variant(params, float(q1)) for q1 in q1s}
    if not variants:
        raise ValueError("q1s must hold at least one weight")
    t = np.linspace(0, t_final, n)
    x_e0 = initial_error(params)
    return dict(t=t, e={q1: sliding_error_response(t, x_e0, p_)[0] for q1, p_ in variants.items()},
                runs={q1: simulate("dob+gsmc", t_final=t_final, params=p_) for q1, p_ in variants.items()},
                slow={q1: slow_pole(p_) for q1, p_ in variants.items()})
