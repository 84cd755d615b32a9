"""Digital (sampled) controllers: other discretisations, stability, runs that may blow up.

The package's digital controller (``eh.simulate(..., Ts=...)``) discretises
the whole controller block with :func:`control.sample_system`; by default
with a zero-order hold, but any of :data:`METHODS` — ``"zoh"``, ``"foh"``,
``"tustin"`` (= ``"bilinear"``, the trapezoid rule), ``"euler"`` (forward
Euler), ``"backward_diff"`` — can be chosen, and the GSMC's
switching-function integral σ = c(A_n − b_n k)∫x_e (Eq. (9)) can be
discretised by its own rule (``sigma_method``; see
:func:`ehdob_core.simulate.sampled_controller`).  This module gives those
options the short names chapter 06 uses, adds the sampled loop as a
python-control object, a simulation-only search for the critical sample
time (runs with the stability pre-check off that are allowed to blow up),
a chattering measure and the critical boundary-layer width of a digital loop.
"""
from __future__ import annotations

import math

import numpy as np
import control as ct

from .params import PAPER, PaperParams
from .plant import LOAD_MODELS, plant_ss
from .simulate import _EX_INPUTS, _OUTPUTS   # the loop's signal names, shared with the simulator
from .simulate import (DISCRETISATIONS, SCHEMES, SimResult, critical_sample_time as _critical_sample_time,
                       sampled_controller as _sampled_controller, sampled_spectral_radius, simulate)

__all__ = ["METHODS", "sampled_controller", "sampled_loop", "spectral_radius", "critical_sample_time",
           "simulate_sampled", "diverges", "critical_sample_time_by_simulation", "chattering_amplitude",
           "in_layer_spectral_radius", "critical_boundary_layer"]

#: Discretisations accepted (those of :func:`control.sample_system` that give a causal controller).
METHODS = DISCRETISATIONS



def _check_scheme(scheme):
    if scheme not in SCHEMES:
        raise ValueError(f"scheme must be one of {SCHEMES}, got {scheme!r}")


def sampled_controller(scheme: str, Ts: float, method: str = "zoh", *, sigma_method: str | None = None,
                       params: PaperParams = PAPER, derivative: str = "velocity",
                       N: float = 1000.0, dob_discretisation: str = "held") -> ct.StateSpace:
    """The controller of ``scheme`` sampled at ``Ts`` (:func:`ehdob_core.simulate.sampled_controller`).

    Parameters
    ----------
    method : str
        Discretisation of the controller (one of :data:`METHODS`).
    sigma_method : str, optional
        Discretisation of the switching-function integral σ alone (GSMC
        schemes); default ``method``.  ``"euler"`` is the left Riemann sum
        σ_{k+1} = σ_k + Ts·g·x_e,k (identical to ``"zoh"``), ``"tustin"`` the
        trapezoid σ_{k+1} = σ_k + Ts·g·(x_e,k + x_e,k+1)/2.
    dob_discretisation : {"held", "emulation"}
        The digital DOB sees the held command it applied (default) or is the
        discretised continuous DOB loop (:func:`ehdob_core.simulate.sampled_controller`).
    """
    _check_scheme(scheme)
    return _sampled_controller(scheme, Ts, params, derivative, N, method, sigma_method, dob_discretisation)


def sampled_loop(scheme: str, Ts: float, method: str = "zoh", *, sigma_method: str | None = None,
                 params: PaperParams = PAPER, load: str = "paper", derivative: str = "velocity",
                 N: float = 1000.0, dob_discretisation: str = "held") -> ct.StateSpace:
    """The sampled closed loop: plant + loads (ZOH at ``Ts``) and :func:`sampled_controller`.

    Inputs ``yd, yd1, yd2, yd3, s0, w, fric`` (the switch value and the
    Coulomb sign are inputs, i.e. frozen: this is the linear part of the
    loop); outputs ``y, ydot, yddot, u, v, d, d_hat, s``.  The first three
    states are the plant's [y, ẏ, ÿ].
    """
    if load not in LOAD_MODELS:
        raise ValueError(f"load must be one of {sorted(LOAD_MODELS)}, got {load!r}")
    ctrl = sampled_controller(scheme, Ts, method, sigma_method=sigma_method, params=params,
                              derivative=derivative, N=N, dob_discretisation=dob_discretisation)
    plant = ct.sample_system(plant_ss(params, load), Ts, method="zoh")
    return ct.interconnect([plant, ctrl], inplist=_EX_INPUTS + ["w", "fric"], outlist=_OUTPUTS,
                           inputs=_EX_INPUTS + ["w", "fric"], outputs=_OUTPUTS, name=f"{ctrl.name} loop")


def spectral_radius(scheme: str, Ts: float, method: str = "zoh", *, sigma_method: str | None = None,
                    params: PaperParams = PAPER, load: str = "paper", derivative: str = "velocity",
                    N: float = 1000.0, dob_discretisation: str = "held") -> float:
    """Spectral radius of the sampled loop without σ (:func:`ehdob_core.sampled_spectral_radius`).

    σ only enters s, which only enters through the switch value — an input
    of the linear loop — so the loop is stable for small perturbations iff
    this is < 1.
    """
    _check_scheme(scheme)
    return sampled_spectral_radius(scheme, Ts, params, load, derivative, N, discretisation=method,
                                   sigma_discretisation=sigma_method, dob_discretisation=dob_discretisation)


def critical_sample_time(scheme: str, method: str = "zoh", *, sigma_method: str | None = None,
                         params: PaperParams = PAPER, load: str = "paper", lo: float = 1e-7, hi: float = 0.1,
                         rtol: float = 1e-4, **kw) -> float:
    """Longest stable Ts for a discretisation (:func:`ehdob_core.critical_sample_time`)."""
    _check_scheme(scheme)
    return _critical_sample_time(scheme, params, load, lo=lo, hi=hi, rtol=rtol, discretisation=method,
                                 sigma_discretisation=sigma_method, **kw)


def simulate_sampled(scheme: str, Ts: float, t_final: float = 2.0, *, method: str = "zoh",
                     sigma_method: str | None = None, check_stability: bool = True,
                     allow_divergence: bool = False, **kw) -> SimResult:
    """:func:`ehdob_core.simulate` with a digital controller at ``Ts`` discretised by ``method``.

    ``check_stability=False`` skips the spectral-radius pre-check and
    ``allow_divergence=True`` returns a run that blows up, cut at that
    instant (NaN afterwards), with ``options["diverged_at"]`` its time.
    """
    if switch := kw.get("switch"):
        if switch not in ("sgn", "sat"):
            raise ValueError(f"switch must be 'sgn' or 'sat' for a digital controller, got {switch!r}")
    return simulate(scheme, t_final, Ts=Ts, discretisation=method, sigma_discretisation=sigma_method,
                    check_stability=check_stability, allow_divergence=allow_divergence, **kw)


def diverges(scheme: str, Ts: float, t_final: float = 2.0, **kw) -> bool:
    """True if :func:`simulate_sampled` (no pre-check) blows up within ``t_final``."""
    r = simulate_sampled(scheme, Ts, t_final, check_stability=False, allow_divergence=True, **kw)
    return r.options["diverged_at"] is not None


def critical_sample_time_by_simulation(scheme: str, lo: float, hi: float, *, rtol: float = 1e-3,
                                       t_final: float = 2.0, **kw) -> float:
    """Longest Ts whose simulated run does not blow up within ``t_final`` (bisection between lo and hi).

    Needs ``lo`` not to diverge and ``hi`` to diverge (ValueError otherwise);
    returns the largest Ts found that does not diverge, to the relative
    resolution ``rtol``.  This uses nothing of the eigenvalue analysis.
    """
    if diverges(scheme, lo, t_final, **kw):
        raise ValueError(f"{scheme} already diverges at lo = {lo:g} s")
    if not diverges(scheme, hi, t_final, **kw):
        raise ValueError(f"{scheme} does not diverge at hi = {hi:g} s within {t_final:g} s: raise hi or t_final")
    while hi - lo > rtol * lo:
        mid = math.sqrt(lo * hi)
        if diverges(scheme, mid, t_final, **kw):
            hi = mid
        else:
            lo = mid
    return lo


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
        keep = slice(None, None, int(round(res.Ts / res.h)))     # one value per sample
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


# ---------------------------------------------------------------------------
# a boundary layer in a digital loop
# ---------------------------------------------------------------------------
def in_layer_spectral_radius(scheme: str, Ts: float, phi: float, method: str = "zoh", **kw) -> float:
    """Spectral radius of the sampled loop *inside* the boundary layer, where w = s/φ is linear.

    Unlike :func:`spectral_radius` this keeps σ: s (hence σ) now feeds back.
    If it is ≥ 1, a trajectory cannot stay in the layer |s| < φ: the
    saturation then acts as the relay it was meant to smooth.
    """
    if isinstance(phi, bool) or not np.isscalar(phi) or not np.isfinite(phi) or phi <= 0:
        raise ValueError(f"phi (boundary-layer width) must be finite and > 0, got {phi!r}")
    if "gsmc" not in scheme:
        raise ValueError(f"scheme {scheme!r} has no switching function; use a GSMC scheme")
    loop = sampled_loop(scheme, Ts, method, **kw)
    iw, i_s = list(loop.input_labels).index("w"), list(loop.output_labels).index("s")
    if loop.D[i_s, iw] != 0:
        raise ValueError("the sampled s depends on w directly (algebraic loop)")
    A = loop.A + np.outer(loop.B[:, iw], loop.C[i_s]) / phi
    return float(np.max(np.abs(np.linalg.eigvals(A))))


def critical_boundary_layer(scheme: str, Ts: float, method: str = "zoh", *, lo: float = 1e-6,
                            hi: float = 1e6, rtol: float = 1e-4, **kw) -> float:
    """Smallest φ whose in-layer sampled loop is stable (geometric bisection on φ).

    Assumes the in-layer loop is unstable at ``lo`` and stable at ``hi``
    (ValueError otherwise).  A first-order estimate is φ ≈ c·b_n·q·Ts/2: per
    sample w = s/φ changes s by about −c·b_n·q·Ts·s/φ, a forward-Euler step
    that overshoots zero by more than s itself when that factor exceeds 2.
    """
    if in_layer_spectral_radius(scheme, Ts, lo, method, **kw) < 1:
        raise ValueError(f"the in-layer loop is already stable at phi = {lo:g}")
    if in_layer_spectral_radius(scheme, Ts, hi, method, **kw) >= 1:
        raise ValueError(f"the in-layer loop is still unstable at phi = {hi:g}")
    while hi - lo > rtol * lo:
        mid = math.sqrt(lo * hi)
        if in_layer_spectral_radius(scheme, Ts, mid, method, **kw) < 1:
            hi = mid
        else:
            lo = mid
    return hi
