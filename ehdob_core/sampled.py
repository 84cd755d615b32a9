"""Digital controllers: the sampled controller, the sampled loop and its stability.

A digital controller measures at t_k = k·Ts, computes its output and holds it
until the next sample (zero-order hold).  :func:`sampled_controller` builds it
from the continuous blocks of :mod:`ehdob_core.model` with
:func:`control.sample_system`:

* the outer controller (estimator and PID/GSMC) by ``discretisation``, the
  GSMC's switching-function integral σ by its own rule if asked
  (``sigma_discretisation``);
* the DOB, by default as a block of its own fed with the sampled position and
  the held command v_k the plant receives (``dob_discretisation="held"``);
  ``"emulation"`` discretises the continuous controller with v = u − d̂ closed
  inside it, whose Q-filter then sees an intra-sample v(t) that is never
  applied.  For the substitution rules (Tustin, Euler, backward differences)
  the two coincide — a substitution s → f(z) commutes with the
  interconnection —; for the zero-order hold they do not.

Freezing the switch value and the Coulomb sign (inputs of the linear loop),
the sampled loop is an LTI discrete system; it is stable for small
perturbations iff its spectral radius (σ left out) is < 1
(:func:`sampled_spectral_radius`), and :func:`critical_sample_time` finds the
longest stable Ts.
"""
from __future__ import annotations

import numpy as np
import scipy.optimize
import control as ct

from .blas import single_threaded
from . import schemes
from .cache import cached, read_only_ss
from .discretise import exact_discretisation
from .gsmc import CONTROLLER_INPUTS
from .model import (CONTROLLER_OUTPUTS, LOOP_INPUTS, LOOP_OUTPUTS, SIGMA_STATE, close_loop, controller_block,
                    controller_options, controller_params, dob_block, outer_block, stability_matrix)
from .options import (DIGITAL_DEFAULTS, DISCRETISATIONS, DOB_DISCRETISATIONS, ControllerOptions, DigitalOptions,
                      real_number)
from .params import PAPER, PaperParams
from .plant import LOAD_MODELS, plant_ss

PLANT_STATES = ("y", "ydot", "yddot")

__all__ = ["DISCRETISATIONS", "DOB_DISCRETISATIONS", "digital_controller", "sampled_controller", "sampled_poles",
           "sampled_spectral_radius", "loop_spectral_radius", "critical_sample_time", "sampled_loop",
           "in_layer_spectral_radius", "critical_boundary_layer"]


def _sample_block(sys, Ts, method, sigma_method):
    """``sys`` sampled at ``Ts`` by ``method``, its GSMC state σ (if any) by ``sigma_method``.

    σ never feeds back into the other states (its row and column of A are
    zero), so the block is the parallel connection of σ and the rest and each
    part can be sampled on its own.
    """
    labels = list(sys.state_labels)
    sig = [i for i, n in enumerate(labels) if n.endswith(SIGMA_STATE)]
    if not sig or sigma_method == method:
        return ct.sample_system(sys, Ts, method=method)
    A, B, C, D = sys.A, sys.B, sys.C, sys.D
    i = sig[0]
    rest = [j for j in range(len(labels)) if j != i]
    sg = ct.sample_system(ct.ss(A[[i]][:, [i]], B[[i]], C[:, [i]], np.zeros_like(D)), Ts, method=sigma_method)
    oth = ct.sample_system(ct.ss(A[np.ix_(rest, rest)], B[rest], C[:, rest], D), Ts, method=method)
    n = len(labels)
    Ad, Bd, Cd = np.zeros((n, n)), np.zeros_like(B), np.zeros_like(C)
    Ad[np.ix_(rest, rest)], Bd[rest], Cd[:, rest] = oth.A, oth.B, oth.C
    Ad[i, i], Bd[i], Cd[:, i] = sg.A[0, 0], sg.B[0], sg.C[:, 0]
    return ct.ss(Ad, Bd, Cd, oth.D + sg.D, Ts, inputs=sys.input_labels, outputs=sys.output_labels,
                 states=labels, name=sys.name)


@cached(512)
def _sampled_dob(params: PaperParams, Ts: float, method: str) -> ct.StateSpace:
    """The DOB of Eqs. (3)-(7) sampled at Ts (cached: the PID and the GSMC share it)."""
    return read_only_ss(ct.sample_system(dob_block(params), Ts, method=method))


def _held_dob_controller(scheme, params, copts, dopts):
    """Digital controller whose DOB sees the applied command: outer block and DOB sampled apart.

    The outer controller (inputs :data:`CONTROLLER_INPUTS` r, outputs u, s)
    and the DOB d̂ = Q G_n⁻¹ y − Q v (inputs y, v) are sampled separately and
    the loop v_k = u_k − d̂_k is closed in discrete time, so the Q-filter is
    driven by the held v_k the plant receives.  With the zero-order hold d̂_k
    does not depend on v_k (Q is strictly proper and the ZOH keeps D = 0).  A
    discretisation that gives the v-channel a direct term D_v (Tustin:
    D_v = −Q(2/Ts)) makes an algebraic loop, which is solved exactly:
    v_k = (u_k − a_k)/(1 + D_v), a_k the rest of d̂_k — one division the
    controller can do at the sample.  (``control.interconnect`` refuses
    algebraic loops, hence the block algebra here.)
    """
    Ts = dopts.Ts
    full = controller_block(scheme, params, copts)
    outer = _sample_block(outer_block(scheme, params, copts), Ts, dopts.discretisation, dopts.sigma)
    dob = _sampled_dob(controller_params(params), Ts, dopts.discretisation)     # inputs y, v; output d_hat
    Ao, Bo, Cu, Du, Cs, Ds = outer.A, outer.B, outer.C[0], outer.D[0], outer.C[3], outer.D[3]
    Ad, Bdy, Bdv, Cd, Ddy, Ddv = dob.A, dob.B[:, 0], dob.B[:, 1], dob.C[0], dob.D[0, 0], dob.D[0, 1]
    if 1.0 + Ddv == 0.0:
        raise ValueError(f"the {dopts.discretisation} DOB at Ts = {Ts:g} s makes v_k = u_k − d̂_k singular")
    ey = np.zeros(len(CONTROLLER_INPUTS))
    ey[CONTROLLER_INPUTS.index("y")] = 1.0
    alpha = 1.0 / (1.0 + Ddv)
    Cv = alpha * np.concatenate([Cu, -Cd])              # v = Cv x + Dv r, x = [x_outer, x_dob]
    Dv = alpha * (Du - Ddy * ey)
    no, nd = Ao.shape[0], Ad.shape[0]
    A = np.block([[Ao, np.zeros((no, nd))], [np.zeros((nd, no)), Ad]])
    A[no:] += np.outer(Bdv, Cv)
    B = np.vstack([Bo, np.outer(Bdy, ey) + np.outer(Bdv, Dv)])
    Cu_x = np.concatenate([Cu, np.zeros(nd)])
    C = np.vstack([Cu_x, Cv, Cu_x - Cv, np.concatenate([Cs, np.zeros(nd)])])
    D = np.vstack([Du, Dv, Du - Dv, Ds])
    # same states, in the same order, as the continuous controller (its initial state, σ's label)
    assert list(full.state_labels[:no]) == list(outer.state_labels) and A.shape[0] == full.nstates
    return ct.ss(A, B, C, D, Ts, inputs=CONTROLLER_INPUTS, outputs=CONTROLLER_OUTPUTS,
                 states=full.state_labels, name=f"{scheme} sampled")


@cached(512)
def digital_controller(scheme: str, params: PaperParams, copts: ControllerOptions,
                       dopts: DigitalOptions) -> ct.StateSpace:
    """The digital controller of :func:`sampled_controller`, keyed by option objects (cached)."""
    key = controller_params(params)
    if key != params:
        return digital_controller(scheme, key, copts, dopts)
    if schemes.get(scheme).has_dob and dopts.dob_discretisation == "held":
        return read_only_ss(_held_dob_controller(scheme, params, copts, dopts))
    ctrl = controller_block(scheme, params, copts)
    out = _sample_block(ctrl, dopts.Ts, dopts.discretisation, dopts.sigma)
    return read_only_ss(ct.ss(out.A, out.B, out.C, out.D, dopts.Ts, inputs=CONTROLLER_INPUTS,
                              outputs=CONTROLLER_OUTPUTS, states=list(ctrl.state_labels), name=f"{scheme} sampled"))


def _digital_options(Ts, discretisation, sigma_discretisation, dob_discretisation) -> DigitalOptions:
    if isinstance(Ts, bool) or not isinstance(Ts, (int, float, np.integer, np.floating)) or not np.isfinite(Ts) \
            or Ts <= 0:
        raise ValueError(f"Ts (sample time) must be finite and > 0 s, got {Ts!r}")
    return DigitalOptions(float(Ts), discretisation, sigma_discretisation, dob_discretisation)


def sampled_controller(scheme: str, Ts: float, params: PaperParams = PAPER,
                       derivative: str = ControllerOptions.derivative, N: float = ControllerOptions.N,
                       discretisation: str = DIGITAL_DEFAULTS["discretisation"],
                       sigma_discretisation: str | None = DIGITAL_DEFAULTS["sigma_discretisation"],
                       dob_discretisation: str = DIGITAL_DEFAULTS["dob_discretisation"],
                       **measurement) -> ct.StateSpace:
    """The digital controller of ``scheme`` at the sample time ``Ts``.

    Parameters
    ----------
    discretisation : str
        How the controller's dynamics are sampled, one of
        :data:`DISCRETISATIONS` (:func:`control.sample_system`).
    sigma_discretisation : str, optional
        The GSMC's switching-function integral σ = c(A_n − b_n k)∫x_e
        (Eq. (9)) by its own rule (default: ``discretisation``); for σ the
        ZOH is forward Euler, σ⁺ = σ + Ts·g·x_e, and "tustin" the trapezoid.
    dob_discretisation : {"held", "emulation"}
        With a DOB: ``"held"`` (default) samples the outer controller and the
        DOB as separate blocks and closes v_k = u_k − d̂_k in discrete time,
        so that d̂_k = Q(G_n⁻¹ y − v) is computed from the sampled position
        and the command v_k actually applied (held over the sample), as a
        digital DOB is implemented; ``"emulation"`` samples the continuous
        controller with v = u − d̂ closed inside it, whose Q-filter then sees
        an intra-sample v(t) that the plant never receives.  Ignored without
        a DOB.
    derivative, N, **measurement
        The controller options of :func:`ehdob_core.controller_system`.
    """
    schemes.check_scheme(scheme)
    return digital_controller(scheme, params, controller_options(derivative, N, **measurement),
                              _digital_options(Ts, discretisation, sigma_discretisation, dob_discretisation))


@cached(512)
def _sampled_plant_ss(params: PaperParams, load: str, Ts: float) -> ct.StateSpace:
    """The plant and loads under a zero-order hold at Ts, each input column discretised on its own.

    (One block exponential, of A and the command's column only: the Coulomb
    input enters along the same column, so its gain is that column's times
    −M_f0/K_t, and the loads "linear" and "paper" give bit-identical
    stability tests.)
    """
    pl = plant_ss(params, load)
    bv, bf = pl.B[:, 0], pl.B[:, 1]
    Phi, Gv, _, _ = exact_discretisation(pl.A, bv.reshape(-1, 1), np.zeros((pl.nstates, 0)), Ts)
    ratio = float(bf @ bv / (bv @ bv))       # the Coulomb term enters where v does: b_f = −(M_f0/K_t)·b
    assert np.array_equal(bf, ratio * bv) or np.allclose(bf, ratio * bv, rtol=1e-15, atol=0)
    return read_only_ss(ct.ss(Phi, np.hstack([Gv, ratio * Gv]), pl.C, pl.D, Ts, inputs=pl.input_labels,
                              outputs=pl.output_labels, states=pl.state_labels, name="plant sampled"))


def loop_spectral_radius(scheme: str, params: PaperParams, load: str, copts: ControllerOptions,
                         dopts: DigitalOptions) -> tuple[float, np.ndarray]:
    """(spectral radius, eigenvalues) of the sampled loop without σ, keyed by option objects."""
    ctrl = digital_controller(scheme, params, copts, dopts)
    A, _, _, _ = close_loop(_sampled_plant_ss(params, load, dopts.Ts), ctrl)
    labels = [f"plant_{n}" for n in PLANT_STATES] + [f"{scheme}_{n}" for n in ctrl.state_labels]
    z = np.linalg.eigvals(stability_matrix(A, labels))
    return float(np.max(np.abs(z))), z


@single_threaded
def sampled_poles(scheme: str, Ts: float, params: PaperParams = PAPER, load: str = "paper",
                  derivative: str = ControllerOptions.derivative, N: float = ControllerOptions.N,
                  discretisation: str = DIGITAL_DEFAULTS["discretisation"],
                  sigma_discretisation: str | None = DIGITAL_DEFAULTS["sigma_discretisation"],
                  dob_discretisation: str = DIGITAL_DEFAULTS["dob_discretisation"], **measurement) -> np.ndarray:
    """Eigenvalues (z-plane) of the loop sampled at Ts with the switching terms frozen.

    The plant is sampled with a zero-order hold, the controller by
    :func:`sampled_controller` (same options), and the two are closed like
    :func:`ehdob_core.closed_loop_system`; the GSMC's σ, which drives nothing
    (z = 1 exactly), is left out.
    """
    schemes.check_scheme(scheme)
    if load not in LOAD_MODELS:
        raise ValueError(f"load must be one of {sorted(LOAD_MODELS)}, got {load!r}")
    dopts = _digital_options(Ts, discretisation, sigma_discretisation, dob_discretisation)
    return loop_spectral_radius(scheme, params, load, controller_options(derivative, N, **measurement), dopts)[1]


def sampled_spectral_radius(scheme: str, Ts: float, params: PaperParams = PAPER, load: str = "paper",
                            derivative: str = ControllerOptions.derivative, N: float = ControllerOptions.N,
                            **options) -> float:
    """max |z| of :func:`sampled_poles`: the sampled loop is stable for small perturbations iff < 1.

    ``**options``: ``discretisation``, ``sigma_discretisation``,
    ``dob_discretisation`` (:func:`sampled_controller`) and the measurement
    options of :func:`ehdob_core.controller_system`.
    """
    return float(np.max(np.abs(sampled_poles(scheme, Ts, params, load, derivative, N, **options))))


def _first_root_on_log_grid(fn, lo, hi, rtol, n_scan, what):
    """The smallest x in [lo, hi] where ``fn`` (< 0 at lo) turns ≥ 0: a log scan, then brentq on log x.

    Returns ``hi`` if ``fn`` stays < 0 on the whole scan; ValueError if fn(lo) ≥ 0.
    """
    grid = np.geomspace(lo, hi, n_scan)
    vals = [fn(x) for x in grid]
    if not vals[0] < 0:
        raise ValueError(f"{what} even at {lo:g}")
    bad = [i for i, v in enumerate(vals) if not v < 0]
    if not bad:
        return float(hi)
    a, b = np.log(grid[bad[0] - 1]), np.log(grid[bad[0]])
    return float(np.exp(scipy.optimize.brentq(lambda lx: fn(np.exp(lx)), a, b, xtol=rtol, rtol=4 * np.finfo(float).eps)))


@single_threaded
def critical_sample_time(scheme: str, params: PaperParams = PAPER, load: str = "paper", lo: float = 1e-7,
                         hi: float = 0.1, rtol: float = 1e-4, n_scan: int = 61, **kw) -> float:
    """Longest Ts below which the sampled loop is stable: the first root of ρ(Ts) = 1.

    Stability need not be lost only once as Ts grows (with some estimators it
    comes back), so a log-spaced scan of ``n_scan`` points over [lo, hi] finds
    the first unstable Ts; :func:`scipy.optimize.brentq` on log Ts then finds
    ρ = 1 below it to the relative resolution ``rtol``.  Returns ``hi`` if the
    whole scan is stable.  ``**kw`` go to :func:`sampled_spectral_radius`
    (derivative, N, measurement and discretisation options).
    """
    schemes.check_scheme(scheme)
    return _first_root_on_log_grid(lambda T: sampled_spectral_radius(scheme, T, params, load, **kw) - 1.0,
                                   lo, hi, rtol, n_scan, f"the {scheme} loop is unstable")


def sampled_loop(scheme: str, Ts: float, params: PaperParams = PAPER, load: str = "paper",
                 **options) -> ct.StateSpace:
    """The sampled closed loop as a python-control object: plant + loads (ZOH at ``Ts``) and the controller.

    Inputs ``yd, yd1, yd2, yd3, s0, w, fric`` (the switch value and the
    Coulomb sign are inputs, i.e. frozen: this is the linear part of the
    loop); outputs ``y, ydot, yddot, u, v, d, d_hat, s``.  The first three
    states are the plant's [y, ẏ, ÿ].  ``**options``: those of
    :func:`sampled_controller`.
    """
    if load not in LOAD_MODELS:
        raise ValueError(f"load must be one of {sorted(LOAD_MODELS)}, got {load!r}")
    ctrl = sampled_controller(scheme, Ts, params, **options)
    plant = ct.sample_system(plant_ss(params, load), Ts, method="zoh")
    inputs = LOOP_INPUTS[:-1]
    return ct.interconnect([plant, ctrl], inplist=inputs, outlist=LOOP_OUTPUTS, inputs=inputs,
                           outputs=LOOP_OUTPUTS, name=f"{ctrl.name} loop")


@single_threaded
def in_layer_spectral_radius(scheme: str, Ts: float, phi: float, params: PaperParams = PAPER,
                             load: str = "paper", **options) -> float:
    """Spectral radius of the sampled loop *inside* the boundary layer, where w = s/φ is linear.

    Unlike :func:`sampled_spectral_radius` this keeps σ: s (hence σ) now feeds
    back.  If it is ≥ 1, a trajectory cannot stay in the layer |s| < φ: the
    saturation then acts as the relay it was meant to smooth.
    """
    phi = real_number("phi (boundary-layer width)", phi, "phi > 0", lambda x: x > 0)
    if not schemes.get(scheme).has_switching_function:
        raise ValueError(f"scheme {scheme!r} has no switching function; use a GSMC scheme")
    loop = sampled_loop(scheme, Ts, params, load, **options)
    iw, i_s = list(loop.input_labels).index("w"), list(loop.output_labels).index("s")
    if loop.D[i_s, iw] != 0:
        raise ValueError("the sampled s depends on w directly (algebraic loop)")
    A = loop.A + np.outer(loop.B[:, iw], loop.C[i_s]) / phi
    return float(np.max(np.abs(np.linalg.eigvals(A))))


@single_threaded
def critical_boundary_layer(scheme: str, Ts: float, params: PaperParams = PAPER, *, lo: float = 1e-6,
                            hi: float = 1e6, rtol: float = 1e-4, **options) -> float:
    """Smallest φ whose in-layer sampled loop is stable: ρ_in(φ) = 1 by brentq on log φ.

    Assumes the in-layer loop is unstable at ``lo`` and stable at ``hi``
    (ValueError otherwise).  A first-order estimate is φ ≈ c·b_n·q·Ts/2: per
    sample w = s/φ changes s by about −c·b_n·q·Ts·s/φ, a forward-Euler step
    that overshoots zero by more than s itself when that factor exceeds 2.
    """
    def excess(phi):
        return in_layer_spectral_radius(scheme, Ts, phi, params, **options) - 1.0
    if excess(lo) < 0:
        raise ValueError(f"the in-layer loop is already stable at phi = {lo:g}")
    if excess(hi) >= 0:
        raise ValueError(f"the in-layer loop is still unstable at phi = {hi:g}")
    return float(np.exp(scipy.optimize.brentq(lambda lp: excess(np.exp(lp)), np.log(lo), np.log(hi), xtol=rtol,
                                              rtol=4 * np.finfo(float).eps)))
