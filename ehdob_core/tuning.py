"""Tuning logic without widgets: settings, k presets, metrics and one ``try_simulate``.

Used by the dashboard (:mod:`ehdob_core.widgets`), the kernel-free frames
(:mod:`ehdob_core.frames`) and the chapters.  :func:`try_simulate` runs one
scheme and never raises for a setting the theory or the simulator rejects:
it returns why (the :func:`ehdob_core.checks.check` messages, a divergence,
a bad value), the run's metrics and the notes a reader should see (a failed
*sufficient* test the run survived, Theorem 1's condition (2) violated
during the run, a command beyond the actuator's range).
"""
from __future__ import annotations

import math
import warnings
from collections import OrderedDict

import numpy as np

from . import schemes
from .checks import SimulationRefused, check
from .gsmc import closed_loop_matrix, lqr_gain, place_gain
from .options import SimOptions
from .params import PAPER, PaperParams
from .results import SimulationDiverged
from .simulate import simulate as _simulate

__all__ = ["DASHBOARD_H", "UNSTABLE_K", "K_PRESETS", "DEFAULT_SETTINGS", "PARAM_SETTINGS", "invalid_setting",
           "run_metrics", "poles_from_settings", "resolve_k", "format_pole", "relevant_params", "settings_params",
           "safety_problems", "try_simulate", "sliding_poles"]

#: Integration step of the dashboard and the frames, s (fixed here so that
#: they stay fast whatever the simulator's default step becomes).
DASHBOARD_H = 1e-4

#: The paper's k with k₁ negated: A_n − b_n k then has an eigenvalue with positive real part.
UNSTABLE_K = (-PAPER.k[0], PAPER.k[1], PAPER.k[2])

#: k presets: key → (label, kind, data).  ``kind`` is "fixed" (data = k),
#: "lqr" (data = (Q, R) for :func:`ehdob_core.gsmc.lqr_gain`), "place" (data =
#: poles for :func:`ehdob_core.gsmc.place_gain`), or one of "poles" / "lqr-custom" /
#: "manual", which read the pole, LQR-weight or k₁…k₃ settings.
#:
#: :meta hide-value:
K_PRESETS: dict[str, tuple[str, str, object]] = OrderedDict([
    ("paper", ("paper's k (Sec. 4)", "fixed", PAPER.k)),
    ("lqr", ("LQR, Q = diag(0.1, 0, 0), R = 1 (gives the paper's k₁ only)", "lqr", ((0.1, 0.0, 0.0), 1.0))),
    ("poles-10", ("poles −10, −20, −30 rad/s", "place", (-10.0, -20.0, -30.0))),
    ("poles-30", ("poles −30, −40, −50 rad/s", "place", (-30.0, -40.0, -50.0))),
    ("poles-50", ("poles −50, −60, −70 rad/s", "place", (-50.0, -60.0, -70.0))),
    ("poles", ("poles from the sliders (ω_p, ζ, p₃)", "poles", None)),
    ("lqr-custom", ("LQR weights from the sliders", "lqr-custom", None)),
    ("manual", ("manual k₁, k₂, k₃", "manual", None)),
    ("unstable", ("unsafe example: k₁ < 0 (not Hurwitz)", "fixed", UNSTABLE_K)),
])

#: Every setting of the dashboard, with its default.
DEFAULT_SETTINGS: dict[str, object] = dict(
    schemes=("pid", "pid+dob", "dob+gsmc"),   # the three schemes of the paper's Fig. 3
    tau=PAPER.tau,                    # Q-filter time constant, s (Eq. (7))
    q=PAPER.q,                        # switching gain, V (Eq. (10))
    k_preset="paper",                 # key of K_PRESETS
    pole_omega=30.0,                  # "poles": natural frequency of the complex pair, rad/s
    pole_zeta=0.8,                    # "poles": its damping ratio (0 < ζ < 1)
    pole_p3=60.0,                     # "poles": the real pole is at −p₃, rad/s
    lqr_q1=0.1, lqr_q2=1e-8, lqr_q3=1e-8, lqr_r=1.0,   # "lqr-custom": Q = diag(q1, q2, q3), R
    k1=PAPER.k[0], k2=PAPER.k[1], k3=PAPER.k[2],       # "manual"
    switch="sgn",                     # "sgn" | "sat" | "eq" (Eq. (10)'s sgn(s), a boundary layer, ideal sliding)
    phi=10.0,                         # boundary-layer width for "sat", unit of s
    amplitude=PAPER.amplitude,        # reference amplitude, deg
    frequency=PAPER.frequency,        # reference frequency, Hz
    Ts=None,                          # None = continuous controller, else sample time, s
    h=DASHBOARD_H,                    # integration step, s
    t_final=2.0,                      # simulated time, s
    K_a=PAPER.K_a, omega_h=PAPER.omega_h, xi_h=PAPER.xi_h,   # the *actual* plant (model error)
    force=False,                      # simulate even if a sufficient stability test fails
)

#: The settings that are :class:`~ehdob_core.params.PaperParams` fields.
PARAM_SETTINGS = ("tau", "q", "amplitude", "frequency", "K_a", "omega_h", "xi_h")
_REAL_SETTINGS = ("tau", "q", "pole_omega", "pole_zeta", "pole_p3", "lqr_q1", "lqr_q2", "lqr_q3", "lqr_r",
                  "k1", "k2", "k3", "phi", "amplitude", "frequency", "h", "t_final", "K_a", "omega_h", "xi_h")
#: Every parameter some controller depends on (the union of the registry's fields).
_CONTROLLER_FIELDS = tuple(dict.fromkeys(f for s in schemes.REGISTRY.values() for f in s.fields))


def invalid_setting(name: str, val) -> str:
    """Why a setting's value has the wrong type ('' if acceptable); range checks happen downstream."""
    real = not isinstance(val, bool) and isinstance(val, (int, float, np.integer, np.floating)) and np.isfinite(val)
    if name in _REAL_SETTINGS and not real:
        return "must be a finite real number"
    if name == "Ts" and val is not None and not real:
        return "must be None (continuous) or a finite sample time in s"
    if name == "schemes" and not (isinstance(val, str) or (isinstance(val, (tuple, list, set))
                                                          and all(isinstance(v, str) for v in val))):
        return "must be a scheme name or a sequence of them"
    if name == "force" and not isinstance(val, (bool, np.bool_)):
        return "must be True or False"
    return ""


def run_metrics(res) -> dict:
    """The dashboard's metrics of one :class:`~ehdob_core.SimResult` (whole run unless stated).

    ``rms_e``, ``max_e`` (deg); ``rms_e_late`` (deg, second half of the run);
    ``tv_v`` (V, Σ|Δv|), ``max_v`` (V); ``switching_rate`` (sign changes of the
    switch value per second, 0 without a GSMC); ``max_d_tilde`` (V, max |d − d̂|
    with a DOB, max |d| without; None for PID — Theorem 1 asks q > |d̃|).
    """
    T = float(res.t[-1])
    m = dict(rms_e=res.rms(), max_e=res.max_abs(), rms_e_late=res.rms(T / 2, T),
             tv_v=res.total_variation(signal="v"), max_v=res.max_abs(signal="v"),
             switching_rate=res.switching_rate(), max_d_tilde=None)
    if res.s is not None:
        dt = res.d - res.d_hat if res.d_hat is not None else res.d
        m["max_d_tilde"] = float(np.max(np.abs(dt)))
    return m


def poles_from_settings(omega: float, zeta: float, p3: float) -> tuple[complex, complex, complex]:
    """−ω(ζ ± j√(1−ζ²)) and −p₃: a complex pair and a real pole (always distinct, so placeable)."""
    if not (np.isfinite(omega) and omega > 0 and np.isfinite(p3) and p3 > 0):
        raise ValueError(f"pole magnitudes must be finite and > 0 rad/s, got ω_p = {omega!r}, p₃ = {p3!r}")
    if not (0 < zeta < 1):
        raise ValueError(f"the pole pair's damping ratio must satisfy 0 < ζ < 1, got {zeta!r}")
    wd = omega * math.sqrt(1 - zeta**2)
    return (complex(-zeta * omega, wd), complex(-zeta * omega, -wd), complex(-p3, 0.0))


def format_pole(p: complex) -> str:
    """A pole as text: ``-1.381+1.12j`` style, real poles without an imaginary part."""
    if abs(p.imag) < 1e-9:
        return f"{p.real:.4g}"
    return f"{p.real:.4g}{'+' if p.imag > 0 else '−'}{abs(p.imag):.4g}j"


def resolve_k(settings: dict, params: PaperParams = PAPER) -> tuple[tuple[float, float, float], str]:
    """The gain k of Eq. (10) that the settings ask for, and a one-line description.

    Raises ValueError for an unknown preset or settings the design functions reject.
    """
    key = settings.get("k_preset", "paper")
    if key not in K_PRESETS:
        raise ValueError(f"unknown k preset {key!r}; valid: {', '.join(K_PRESETS)}")
    label, kind, data = K_PRESETS[key]
    if kind == "fixed":
        k = params.k if key == "paper" else data
    elif kind == "lqr":
        k = lqr_gain(params, *data)
    elif kind == "place":
        k = place_gain(params, data)
    elif kind == "poles":
        poles = poles_from_settings(settings["pole_omega"], settings["pole_zeta"], settings["pole_p3"])
        k = place_gain(params, poles)
        label = "poles " + ", ".join(format_pole(p) for p in poles) + " rad/s"
    elif kind == "lqr-custom":
        Q = (settings["lqr_q1"], settings["lqr_q2"], settings["lqr_q3"])
        k = lqr_gain(params, Q, settings["lqr_r"])
        label = f"LQR, Q = diag({Q[0]:.3g}, {Q[1]:.3g}, {Q[2]:.3g}), R = {settings['lqr_r']:.3g}"
    else:  # manual
        k = (settings["k1"], settings["k2"], settings["k3"])
        label = "manual k"
    return tuple(float(x) for x in np.asarray(k, float).ravel()), label


def settings_params(settings: dict, base: PaperParams = PAPER) -> PaperParams:
    """``base`` with the settings' k (:func:`resolve_k`) and :data:`PARAM_SETTINGS` applied."""
    k, _ = resolve_k(settings, base)
    return base.replace(k=k, **{name: float(settings[name]) for name in PARAM_SETTINGS if name in settings})


def sliding_poles(params: PaperParams) -> np.ndarray:
    """Eigenvalues of A_n − b_n k (Eq. (18)), the sliding dynamics the settings give."""
    return np.linalg.eigvals(closed_loop_matrix(params))


def relevant_params(scheme: str, params: PaperParams, base: PaperParams) -> PaperParams:
    """``params`` with the controller fields ``scheme`` does not use reset to ``base`` (a cache key).

    The fields a scheme uses are the registry's (:attr:`ehdob_core.schemes.Scheme.fields`):
    τ only enters the DOB, k and q only the GSMC, k_p, k_i, k_d only the
    PID.  (For exact-state controllers: a state observer uses the nominal
    model in every scheme.)
    """
    used = schemes.get(scheme).fields
    return params.replace(**{f: getattr(base, f) for f in _CONTROLLER_FIELDS if f not in used})


def safety_problems(scheme: str, params: PaperParams) -> list[str]:
    """Why the theory says ``scheme`` is unsafe with ``params`` (empty list if it is not).

    DOB schemes: the small-gain test ‖QΔ‖∞ < 1 of the inner loop; GSMC schemes:
    Theorem 1's structural conditions (A_n − b_n k Hurwitz, c·b_n > 0) —
    the corresponding findings of :func:`ehdob_core.checks.check`.
    """
    report = check(scheme, params, SimOptions(robustness="warn"))
    return [p.message for p in report.problems if p.topic in ("small_gain", "theorem1")]


def _notes(res, params) -> list[str]:
    """What a reader should know about a run that went through (its warnings, condition (2))."""
    notes = []
    for p in res.problems:
        if p.topic == "actuator":
            continue                          # reported as a warning (try_simulate's "warnings")
        if p.topic == "small_gain":
            notes.append(f"a sufficient stability test fails ({p.message}), yet this run stays bounded: "
                         f"the test is only sufficient")
        else:
            notes.append(p.message)
    if res.s is not None:
        md = float(np.max(np.abs(res.d - (res.d_hat if res.d_hat is not None else 0.0))))
        if not params.q > md:
            notes.append(f"Theorem 1's condition (2) q > |d̃| is violated during the run: "
                         f"q = {params.q:.3g} V, max |d̃| = {md:.3g} V")
    return notes


def try_simulate(scheme: str, kw: dict, *, force: bool = False, simulate=None) -> dict:
    """Simulate ``scheme`` with the keywords ``kw`` of :func:`ehdob_core.simulate`; never raises for bad settings.

    Without ``force`` the DOB's *sufficient* small-gain test refuses the run
    (``robustness="refuse"``); with it a failure is only noted.  ``simulate``
    replaces :func:`ehdob_core.simulate` (the dashboard passes its own).

    Returns
    -------
    dict
        ``ok``, ``problems`` (why it is not shown), ``notes``, ``warnings``
        (shown but physically doubtful: a command beyond the actuator's range
        ±v_max), ``metrics`` (:func:`run_metrics`), ``result`` (the
        :class:`~ehdob_core.SimResult` or None) and ``small_gain`` (‖QΔ‖∞ for
        DOB schemes, when computed).
    """
    run = _simulate if simulate is None else simulate
    entry = dict(ok=False, problems=[], notes=[], warnings=[], metrics=None, result=None, small_gain=None)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")     # python-control's "unused output" notes
            res = run(scheme, robustness="warn" if force else "refuse", **kw)
    except SimulationRefused as ex:
        entry.update(problems=[p.message for p in ex.report.errors], small_gain=ex.report.small_gain)
    except SimulationDiverged as ex:
        entry["problems"] = [f"the simulation diverged: {ex}"]
    except (ValueError, TypeError, np.linalg.LinAlgError) as ex:
        entry["problems"] = [f"rejected by the simulator: {ex}"]
    else:
        entry.update(ok=True, result=res, metrics=run_metrics(res), notes=_notes(res, res.params),
                     warnings=[p.message for p in res.problems if p.topic == "actuator"],
                     small_gain=getattr(res.report, "small_gain", None))
    return entry
