"""Closed-loop simulation of PID, PID+DOB, GSMC and DOB+GSMC (Sec. 4).

Method
------
Between switching instants the whole closed loop — plant (Eq. (1)) with the
linear load torques (Eq. (2)), DOB (Eqs. (3)-(7)), GSMC (Eqs. (9)-(10)) or
PID, and an optional state estimator (:mod:`ehdob_core.measurement`) — is
linear time-invariant, driven by the reference, by the switch value ``w``
(sgn(s), sat(s/φ) or the equivalent control), by the Coulomb sign sgn(ẏ) and
by the position-measurement error ``n``.  The controller is assembled with
:func:`control.interconnect`, the loop is closed by a block formula checked
against it (:func:`closed_loop_system`), and the loop is discretised
*exactly* on a fixed step ``h`` with the matrix exponential: the reference
enters with a first-order hold (error O(h²)), ``w`` and ``n`` are held over
each step, and a friction reversal inside a step is located (cubic Hermite
root of ẏ) and the Coulomb term switched there.  Inside a boundary layer the
loop w = s/φ is linear and has its own exact matrices.  A small compiled loop
(numba) does the 8-12-state recursion and the sign decisions, so a 2-s run
takes a few milliseconds.  The default step (:data:`DEFAULT_H`) comes from a
convergence study and a cross-check against ``scipy.integrate.solve_ivp``
(tests); the method and step are recorded in :attr:`SimResult.method` and
:attr:`SimResult.h`.

Digital controllers (``Ts=...``) are discretised at ``Ts`` by
:func:`control.sample_system` (zero-order hold by default, see
:func:`sampled_controller`); their output is held between samples while the
plant is propagated exactly on ``h = Ts/M``.  A digital DOB is a discrete
block fed with the sampled position and the held command v_k the plant
receives (``dob_discretisation="held"``); ``"emulation"`` discretises the
continuous DOB loop instead.

``switch="eq"`` realises ideal sliding: on each step the switch value is the
one that puts s back on zero at the end of the step (clipped to [−1, 1]), i.e.
the equivalent control of Eq. (17), which is what "no obvious chattering"
can only mean for a continuous-time sgn.
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from functools import lru_cache

import numpy as np
import scipy.linalg
import control as ct
import numba
from threadpoolctl import ThreadpoolController

from .params import PAPER, PaperParams
from .plant import LOAD_MODELS, plant_ss
from .dob import dob_ss, dob_steady_motion_state, small_gain_margin
from .gsmc import CONTROLLER_INPUTS, SWITCH_MODES, check_theorem1, gsmc_ss, require_theorem1
from .pid import DERIVATIVE_MODES, pid_ss
from .reference import SineReference, as_reference
from .measurement import MEASUREMENTS, DEFAULT_OMEGA_F, DEFAULT_OBSERVER_POLES, differentiator_ss, observer_ss

__all__ = ["SCHEMES", "SimulationDiverged", "SimResult", "simulate", "closed_loop_system",
           "closed_loop_interconnect", "closed_loop_poles", "controller_system", "sampled_controller",
           "sampled_poles", "sampled_spectral_radius", "single_blas_thread", "DISCRETISATIONS",
           "critical_sample_time", "DEFAULT_H", "DOB_DISCRETISATIONS"]

SCHEMES = ("pid", "pid+dob", "gsmc", "dob+gsmc")

#: Default integration step, s (see the convergence tests: halving it changes
#: y by far less than 1e-3 deg on the paper scenario).
DEFAULT_H = 1e-4

_EX_INPUTS = ["yd", "yd1", "yd2", "yd3", "s0"]
_OUTPUTS = ["y", "ydot", "yddot", "u", "v", "d", "d_hat", "s"]


_BLAS = ThreadpoolController()


def single_blas_thread():
    """Context manager: run with one BLAS thread.

    The simulator's matrices are 3-12 states: a multi-threaded BLAS only adds
    synchronisation (measured here: a 18×18 ``expm`` takes 0.07 ms on one
    thread and ~9 ms with two threads on a busy 2-core machine).
    """
    return _BLAS.limit(limits=1, user_api="blas")


def _single_threaded_blas(fn):
    """Decorator form of :func:`single_blas_thread`."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with single_blas_thread():
            return fn(*args, **kwargs)
    return wrapper


class SimulationDiverged(RuntimeError):
    """The closed loop blew up during a simulation; the message says the likely cause."""


# ---------------------------------------------------------------------------
# model assembly
# ---------------------------------------------------------------------------
def _check_scheme(scheme):
    if scheme not in SCHEMES:
        raise ValueError(f"scheme must be one of {SCHEMES}, got {scheme!r}")


def _relabel(sys, inputs=None, outputs=None):
    return ct.ss(sys.A, sys.B, sys.C, sys.D, inputs=inputs or sys.input_labels,
                 outputs=outputs or sys.output_labels, states=sys.state_labels, name=sys.name)


#: Fields that do not enter any controller (the actual plant, the loads, the scenario).
_PLANT_FIELDS = ("K_a", "omega_h", "xi_h", "J", "M_f0", "K_d", "K_p", "K_t", "amplitude", "frequency", "x0")


def _controller_params(params: PaperParams) -> PaperParams:
    """``params`` with the plant-only fields at their paper values: the controller's cache key."""
    return params.replace(**{f: getattr(PAPER, f) for f in _PLANT_FIELDS})


def _outer_blocks(scheme, params, derivative, N, measurement, omega_f, observer_poles) -> list:
    """The controller without its DOB: the state estimator (if any) and the PID or GSMC block."""
    base = pid_ss(params, derivative, N) if scheme.startswith("pid") else gsmc_ss(params)
    blocks = []
    if measurement != "exact":
        est = (differentiator_ss(omega_f) if measurement == "differentiator" else
               observer_ss(params, observer_poles, "u" if "dob" in scheme else "v"))
        blocks.append(_relabel(est, inputs=["y"] + est.input_labels[1:], outputs=["y_hat", "ydot_hat", "yddot_hat"]))
        base = _relabel(base, inputs=["y_hat", "ydot_hat", "yddot_hat"] + base.input_labels[3:])
    blocks.append(base)
    return blocks


_CONTROLLER_OUTPUTS = ["u", "v", "d_hat", "s"]


def _assemble(blocks, outs, name, dt=0) -> ct.StateSpace:
    """Interconnect ``blocks`` into one block with all of CONTROLLER_INPUTS and the outputs u, v, d_hat, s.

    ``outs`` are the outputs the blocks produce; the others are identically zero.
    """
    used = {n for b in blocks for n in b.input_labels}
    inputs = [n for n in CONTROLLER_INPUTS if n in used]     # estimators ignore ẏ, ÿ
    sys = ct.interconnect(blocks, inplist=inputs, outlist=outs, name=name, check_unused=False)
    cols = [CONTROLLER_INPUTS.index(n) for n in inputs]
    B = np.zeros((sys.nstates, len(CONTROLLER_INPUTS)))
    B[:, cols] = sys.B
    C = np.zeros((4, sys.nstates))
    D = np.zeros((4, len(CONTROLLER_INPUTS)))
    for i, n in enumerate(_CONTROLLER_OUTPUTS):
        if n in outs:
            C[i], D[i, cols] = sys.C[outs.index(n)], sys.D[outs.index(n)]
    return ct.ss(sys.A, B, C, D, dt, inputs=CONTROLLER_INPUTS, outputs=_CONTROLLER_OUTPUTS,
                 states=sys.state_labels, name=name)


@lru_cache(maxsize=256)
def controller_system(scheme: str, params: PaperParams = PAPER, derivative: str = "velocity",
                      N: float = 1000.0, measurement: str = "exact", omega_f: float = DEFAULT_OMEGA_F,
                      observer_poles: tuple = DEFAULT_OBSERVER_POLES) -> ct.StateSpace:
    """The controller of ``scheme`` as one named LTI block.

    Inputs :data:`ehdob_core.gsmc.CONTROLLER_INPUTS` (``y, ydot, yddot`` are
    what is measured); outputs ``u, v, d_hat, s`` (``d_hat`` and ``s`` are
    identically zero where the scheme has no DOB or no switching function).
    With a DOB, ``v = u − d̂`` (Eq. (19)).  With ``measurement`` other than
    ``"exact"`` the PID/GSMC see the estimates of
    :mod:`ehdob_core.measurement` built from the measured position alone.
    """
    _check_scheme(scheme)
    if measurement not in MEASUREMENTS:
        raise ValueError(f"measurement must be one of {MEASUREMENTS}, got {measurement!r}")
    key = _controller_params(params)
    if key != params:        # build (and cache) once per controller, whatever the plant
        return controller_system(scheme, key, derivative, N, measurement, omega_f, observer_poles)
    blocks = _outer_blocks(scheme, params, derivative, N, measurement, omega_f, observer_poles)
    if "dob" in scheme:
        blocks += [dob_ss(params), ct.summing_junction(["u", "-d_hat"], "v", name="v_sum")]
    else:
        blocks += [ct.summing_junction(["u"], "v", name="v_sum")]
    outs = ["u", "v"] + (["d_hat"] if "dob" in scheme else []) + (["s"] if "gsmc" in scheme else [])
    return _assemble(blocks, outs, scheme)


def _loop_parts(scheme, params, load, derivative, N, measurement):
    ctrl = controller_system(scheme, params, derivative, N, **measurement)
    return plant_ss(params, load), ctrl


def closed_loop_interconnect(scheme: str, params: PaperParams = PAPER, load: str = "paper",
                             derivative: str = "velocity", N: float = 1000.0, **measurement) -> ct.StateSpace:
    """The closed loop of :func:`closed_loop_system`, built by :func:`control.interconnect`.

    This is the reference construction (named signals, sensor junctions); the
    simulator uses the equivalent closed form of :func:`closed_loop_system`,
    which the tests check against it.
    """
    plant, ctrl = _loop_parts(scheme, params, load, derivative, N, measurement)
    ctrl = _relabel(ctrl, inputs=["y_m", "ydot_m", "yddot_m"] + CONTROLLER_INPUTS[3:])
    sensor = [ct.summing_junction(["y", "n"], "y_m", name="position_sensor"),
              ct.summing_junction(["ydot"], "ydot_m", name="velocity_sensor"),
              ct.summing_junction(["yddot"], "yddot_m", name="acceleration_sensor")]
    return ct.interconnect([plant, ctrl] + sensor, inplist=_EX_INPUTS + ["w", "fric", "n"], outlist=_OUTPUTS,
                           inputs=_EX_INPUTS + ["w", "fric", "n"], outputs=_OUTPUTS, name=f"{scheme} loop")


def _close_loop(plant, ctrl):
    """A, B, C, D of plant + controller in feedback (continuous or discrete alike).

    Plant inputs (v, fric), outputs (y, ẏ, ÿ, d), no feedthrough to y, ẏ, ÿ;
    controller inputs :data:`CONTROLLER_INPUTS`, outputs (u, v, d̂, s).  Loop
    inputs ext = [yd, yd1, yd2, yd3, s0, w, fric, n]; the measured position
    is y + n.  Outputs :data:`_OUTPUTS`; states: plant's, then controller's.
    """
    Ap, Bp, Cp, Dp = plant.A, plant.B, plant.C, plant.D
    Ac, Bc, Cc, Dc = ctrl.A, ctrl.B, ctrl.C, ctrl.D
    n_p, n_c = Ap.shape[0], Ac.shape[0]
    # controller input = Mx x_p + Me ext
    Mx = np.zeros((9, n_p))
    Mx[:3] = Cp[:3]
    Me = np.zeros((9, 8))
    Me[3:7, 0:4] = np.eye(4)      # reference and derivatives
    Me[7, 5] = 1.0                # w
    Me[8, 4] = 1.0                # s0
    Me[0, 7] = 1.0                # measured position = y + n
    # plant input v = Cc[1] x_c + Dc[1] (Mx x_p + Me ext); fric drives the plant directly
    bv, bf = Bp[:, 0], Bp[:, 1]
    A = np.block([[Ap + np.outer(bv, Dc[1] @ Mx), np.outer(bv, Cc[1])],
                  [Bc @ Mx, Ac]])
    E_fric = np.zeros(8)
    E_fric[6] = 1.0
    B = np.vstack([np.outer(bv, Dc[1] @ Me) + np.outer(bf, E_fric), Bc @ Me])
    C = np.vstack([np.hstack([Cp[:3], np.zeros((3, n_c))]),
                   np.hstack([Dc[:2] @ Mx, Cc[:2]]),
                   np.hstack([Cp[3:4], np.zeros((1, n_c))]),
                   np.hstack([Dc[2:] @ Mx, Cc[2:]])])
    D = np.vstack([np.zeros((3, 8)), Dc[:2] @ Me, Dp[3, 1] * E_fric[None, :], Dc[2:] @ Me])
    return A, B, C, D


@lru_cache(maxsize=256)
def closed_loop_system(scheme: str, params: PaperParams = PAPER, load: str = "paper",
                       derivative: str = "velocity", N: float = 1000.0, **measurement) -> ct.StateSpace:
    """Plant + loads + controller as one LTI system.

    Inputs ``yd, yd1, yd2, yd3, s0, w, fric, n``; outputs ``y, ydot, yddot, u,
    v, d, d_hat, s``; states: the plant's [y, ẏ, ÿ], then the controller's.
    ``n`` is added to the measured position (noise and quantisation error);
    ``**measurement`` are the estimator options of :func:`controller_system`.

    The loop is closed by the block formula below rather than by
    :func:`control.interconnect`, which linearises numerically and costs tens
    of ms — too slow for Monte Carlo batches and sliders; the two agree to
    rounding (see the tests and :func:`closed_loop_interconnect`).
    """
    plant, ctrl = _loop_parts(scheme, params, load, derivative, N, measurement)
    A, B, C, D = _close_loop(plant, ctrl)
    return ct.ss(A, B, C, D, inputs=_EX_INPUTS + ["w", "fric", "n"], outputs=_OUTPUTS,
                 states=["plant_" + n for n in plant.state_labels] + [f"{scheme}_{n}" for n in ctrl.state_labels],
                 name=f"{scheme} loop")


_dob_cached = lru_cache(maxsize=64)(dob_ss)


def _initial_state(scheme, params, x0, derivative, N, ref0, **mopts):
    """Plant at x0, integrators at zero, DOB in steady motion at (y, ẏ)(0), filters at rest at y(0)."""
    ctrl = controller_system(scheme, params, derivative, N, **mopts)
    xc = np.zeros(ctrl.nstates)
    labels = ctrl.state_labels
    for name in ("differentiator_f0", "observer_o0"):
        if name in labels:
            xc[labels.index(name)] = x0[0]
    if "dob" in scheme:
        idx = [i for i, n in enumerate(labels) if n.startswith("dob_")]
        # at rest at y(0), or in steady motion at ẏ(0): d̂(0) = 0 either way
        xc[idx] = dob_steady_motion_state(_dob_cached(_controller_params(params)), x0[0], x0[1], params.K_an)
    if derivative == "filtered" and scheme.startswith("pid"):
        xc[labels.index("pid_filt")] = (ref0[0] - x0[0]) / N
    return np.concatenate([x0, xc])


def _disc(A, B_zoh, B_foh, h):
    """Exact discretisation: Φ, Γ for held inputs, (G0, G1) for linearly interpolated inputs.

    Van Loan's block exponential of [[A, B, 0], [0, 0, I], [0, 0, 0]]·h gives
    Γ0 = ∫₀ʰ e^{Aσ}dσ B and Γ1 = ∫₀ʰ e^{Aσ}(h−σ)dσ B; a first-order hold is
    x⁺ = Φx + (Γ0 − Γ1/h) u_k + (Γ1/h) u_{k+1}.  (scipy's cont2discrete
    applies one method to all inputs; we need ZOH and FOH side by side.)
    """
    n = A.shape[0]
    B = np.hstack([B_zoh, B_foh])
    m, mf = B.shape[1], B_foh.shape[1]
    M = np.zeros((n + m + mf, n + m + mf))
    M[:n, :n] = A
    M[:n, n:n + m] = B
    M[n + m - mf:n + m, n + m:] = np.eye(mf)
    E = scipy.linalg.expm(M * h)
    Phi, G0 = E[:n, :n], E[:n, n:n + m]
    G1 = E[:n, n + m:]
    Gz = G0[:, :B_zoh.shape[1]]
    Gf0, Gf1 = G0[:, B_zoh.shape[1]:], G1
    return Phi, Gz, Gf0 - Gf1 / h, Gf1 / h


_N_FRAC = 16   # resolution of the table used to split a step at a friction reversal


def _fraction_table(A, b, h):
    """Γ(θ) = ∫₀^θ e^{Aσ} dσ b for θ = j·h/16, j = 0..16 (rows), for splitting steps.

    One matrix exponential at h/16, then Γ(θ + δ) = Γ(θ) + e^{Aθ} Γ(δ).
    """
    n = A.shape[0]
    Phi_d, G_d, _, _ = _disc(A, b.reshape(-1, 1), np.zeros((n, 0)), h / _N_FRAC)
    out = np.zeros((_N_FRAC + 1, n))
    P = np.eye(n)
    for j in range(_N_FRAC):
        out[j + 1] = out[j] + P @ G_d[:, 0]
        P = P @ Phi_d
    return out


@lru_cache(maxsize=64)
def _continuous_model(scheme, params, load, derivative, N, h, phi=None, **mopts):
    """Discretised closed loop; with ``phi`` also the in-boundary-layer loop w = s/φ.

    Input columns of the loop: 0-4 reference and s0 (first-order hold), 5 w,
    6 fric, 7 n (held over the step).
    """
    sys = closed_loop_system(scheme, params, load, derivative, N, **mopts)
    A, B = sys.A, sys.B
    Phi, Gz, G0, G1 = _disc(A, B[:, 5:8], B[:, :5], h)
    cs, ds = sys.C[7], sys.D[7]
    model = dict(sys=sys, Phi=Phi, gw=Gz[:, 0].copy(), gf=Gz[:, 1].copy(), gn=Gz[:, 2].copy(), G0=G0, G1=G1,
                 Jf=_fraction_table(A, B[:, 6], h), cs=cs.copy(), ds=ds[:5].copy(), dsn=float(ds[7]),
                 eig=np.linalg.eigvals(_without_sigma(sys)))
    if phi is not None:
        A_in = A + np.outer(B[:, 5], cs) / phi
        B_in = B[:, :5] + np.outer(B[:, 5], ds[:5]) / phi
        Bz_in = np.column_stack([B[:, 6], B[:, 7] + B[:, 5] * ds[7] / phi])
        P_in, Gz_in, G0_in, G1_in = _disc(A_in, Bz_in, B_in, h)
        model.update(Phi_in=P_in, gf_in=Gz_in[:, 0].copy(), gn_in=Gz_in[:, 1].copy(), G0_in=G0_in,
                     G1_in=G1_in, Jf_in=_fraction_table(A_in, B[:, 6], h))
    return model


# ---------------------------------------------------------------------------
# compiled kernels
# ---------------------------------------------------------------------------
@numba.njit(cache=True)
def _sgn(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@numba.njit(cache=True)
def _switch(s, mode, phi):
    if mode == 1:
        x = s / phi
        return 1.0 if x > 1.0 else (-1.0 if x < -1.0 else x)
    return _sgn(s)


@numba.njit(cache=True)
def _crossing_fraction(v0, a0, v1, a1, h):
    """Root in (0, 1) of the cubic Hermite interpolant of the velocity over one step.

    v0, v1 are ẏ at the step ends and a0, a1 the accelerations ÿ (its
    derivative), so the root locates the friction reversal to O(h⁴).
    """
    lo, hi = 0.0, 1.0
    flo = v0
    for _ in range(40):
        x = 0.5 * (lo + hi)
        x2 = x * x
        x3 = x2 * x
        fx = ((2 * x3 - 3 * x2 + 1) * v0 + (x3 - 2 * x2 + x) * h * a0
              + (-2 * x3 + 3 * x2) * v1 + (x3 - x2) * h * a1)
        if (fx > 0.0) == (flo > 0.0):
            lo, flo = x, fx
        else:
            hi = x
    return 0.5 * (lo + hi)


@numba.njit(cache=True)
def _split_gain(Jf, alpha, out):
    """Γ((1 − α)h) by linear interpolation of the fraction table."""
    x = (1.0 - alpha) * (Jf.shape[0] - 1)
    j = int(x)
    if j >= Jf.shape[0] - 1:
        j = Jf.shape[0] - 2
    r = x - j
    for i in range(out.shape[0]):
        out[i] = (1.0 - r) * Jf[j, i] + r * Jf[j + 1, i]


@numba.njit(cache=True)
def _equivalent_switch(zn, cs, ds, ex_next, csgw, s_noise):
    """w in [−1, 1] that makes s at the end of the step zero (ideal sliding, Eq. (17)).

    ``s_noise`` is the measurement error's share of s, taken as held.
    """
    sp = s_noise
    for j in range(ex_next.shape[0]):
        sp += ds[j] * ex_next[j]
    for i in range(zn.shape[0]):
        sp += cs[i] * zn[i]
    w = -sp / csgw
    return 1.0 if w > 1.0 else (-1.0 if w < -1.0 else w)


@numba.njit(cache=True)
def _measurement_error(y, noise, qstep):
    """Measured minus true position: additive noise, then an encoder of resolution qstep."""
    ym = y + noise
    if qstep > 0.0:
        ym = qstep * np.floor(ym / qstep + 0.5)
    return ym - y


@numba.njit(cache=True)
def _add_friction(zn, g, f):
    """zn += g·f; at rest (f = sgn(ẏ) = 0) f becomes the sign of the motion that follows."""
    if f == 0.0:
        f = _sgn(zn[1])
    for i in range(zn.shape[0]):
        zn[i] += g[i] * f
    return f


@numba.njit(cache=True)
def _run_continuous(Phi, gw, gf, gn, G0, G1, Jf, Phi_in, gf_in, gn_in, G0_in, G1_in, Jf_in, cs, ds, dsn, EX,
                    NOISE, qstep, Cout, Dex, dw, df, dn, z0, mode, phi, limit, h):
    """Fixed exact steps z⁺ = Φ z + g_w w + g_f f + G0 ex_k + G1 ex_{k+1}; returns the outputs.

    mode 0: w = sgn(s) held over the step; mode 1: sat(s/φ) — inside the
    layer the loop w = s/φ is linear and uses its own exact matrices
    (``*_in``); mode 2: the equivalent control (w such that s⁺ = 0, clipped
    to [−1, 1]).  f = sgn(ẏ) (state 1); when ẏ changes sign inside a step,
    the reversal is located and the Coulomb term switched there.
    n_k = position measurement error (NOISE[k] plus the quantisation error
    of an encoder with step ``qstep`` if > 0), held over the step.
    Outputs y = Cout z + Dex ex + dw w + df f + dn n at every step, shape (N+1, ny).
    """
    n_steps = EX.shape[0] - 1
    n = z0.shape[0]
    nx = EX.shape[1]
    ny = Cout.shape[0]
    Y = np.full((n_steps + 1, ny), np.nan)      # NaN after a divergence
    W = np.full(n_steps + 1, np.nan)
    csgw = 0.0
    for i in range(n):
        csgw += cs[i] * gw[i]
    z = z0.copy()
    zn = np.empty(n)
    jf = np.empty(n)
    w_prev = 0.0
    status = -1
    for k in range(n_steps + 1):
        f = _sgn(z[1])
        nk = _measurement_error(z[0], NOISE[k], qstep)
        s = dsn * nk
        for j in range(nx):
            s += ds[j] * EX[k, j]
        for i in range(n):
            s += cs[i] * z[i]
        inside = mode == 1 and abs(s) < phi
        last = k == n_steps
        f_done = False
        if inside:
            w = s / phi
            if not last:
                for i in range(n):
                    acc = gn_in[i] * nk
                    for j in range(nx):
                        acc += G0_in[i, j] * EX[k, j] + G1_in[i, j] * EX[k + 1, j]
                    for j in range(n):
                        acc += Phi_in[i, j] * z[j]
                    zn[i] = acc
                f = _add_friction(zn, gf_in, f)
        elif last:
            w = w_prev if mode == 2 else _switch(s, mode, phi)
        else:
            for i in range(n):
                acc = gn[i] * nk
                for j in range(nx):
                    acc += G0[i, j] * EX[k, j] + G1[i, j] * EX[k + 1, j]
                for j in range(n):
                    acc += Phi[i, j] * z[j]
                zn[i] = acc
            f = _add_friction(zn, gf, f)
            if mode == 2:
                w = _equivalent_switch(zn, cs, ds, EX[k + 1], csgw, dsn * nk)
                # locate a reversal first, so that the chosen w accounts for it (s⁺ = 0 exactly)
                if f != 0.0 and _sgn(zn[1] + gw[1] * w) == -f:
                    alpha = _crossing_fraction(z[1], z[2], zn[1] + gw[1] * w, zn[2] + gw[2] * w, h)
                    _split_gain(Jf, alpha, jf)
                    for i in range(n):
                        zn[i] += -2.0 * f * jf[i]
                    f_done = True
                    w = _equivalent_switch(zn, cs, ds, EX[k + 1], csgw, dsn * nk)
            else:
                w = _switch(s, mode, phi)
            for i in range(n):
                zn[i] += gw[i] * w
        # outputs at t_k with the values applied from t_k
        for r in range(ny):
            acc = dw[r] * w + df[r] * f + dn[r] * nk
            for j in range(nx):
                acc += Dex[r, j] * EX[k, j]
            for i in range(n):
                acc += Cout[r, i] * z[i]
            Y[k, r] = acc
        W[k] = w
        w_prev = w
        if last:
            break
        if f != 0.0 and not f_done and _sgn(zn[1]) == -f:
            # friction reversal inside the step: switch sgn(ẏ) where ẏ = 0
            alpha = _crossing_fraction(z[1], z[2], zn[1], zn[2], h)
            _split_gain(Jf_in if inside else Jf, alpha, jf)
            for i in range(n):
                zn[i] += -2.0 * f * jf[i]
        for i in range(n):
            z[i] = zn[i]
        if not (abs(z[0]) < limit):
            status = k + 1
            break
    return Y, W, status


@numba.njit(cache=True)
def _run_sampled(Phi_p, gv, gf, Jf, Phi_c, Gc, Cc, Dc, cs, ds, R, NOISE, qstep, s0, xp0, xc0, M, mode, phi,
                 limit, h):
    """Digital controller at Ts (ZOH), plant propagated exactly on h = Ts/M (reversals located)."""
    n_samples = R.shape[0]
    npl = xp0.shape[0]
    ncs = xc0.shape[0]
    nin = Gc.shape[1]
    XP = np.full((n_samples * M + 1, npl), np.nan)   # NaN after a divergence
    OUT = np.full((n_samples, Cc.shape[0]), np.nan)
    W = np.full(n_samples, np.nan)
    F = np.zeros(n_samples * M + 1)
    xp = xp0.copy()
    xc = xc0.copy()
    inp = np.zeros(nin)
    xn = np.empty(npl)
    xcn = np.empty(ncs)
    jf = np.empty(npl)
    XP[0] = xp
    for k in range(n_samples):
        inp[0] = xp[0] + _measurement_error(xp[0], NOISE[k], qstep)
        inp[1] = xp[1]
        inp[2] = xp[2]
        for i in range(4):
            inp[3 + i] = R[k, i]
        inp[7] = 0.0
        inp[8] = s0
        s = 0.0
        for i in range(ncs):
            s += cs[i] * xc[i]
        for i in range(nin):
            s += ds[i] * inp[i]
        w = _switch(s, mode, phi)
        inp[7] = w
        W[k] = w
        for r in range(Cc.shape[0]):
            acc = 0.0
            for i in range(ncs):
                acc += Cc[r, i] * xc[i]
            for i in range(nin):
                acc += Dc[r, i] * inp[i]
            OUT[k, r] = acc
        v = OUT[k, 1]
        for r in range(ncs):
            acc = 0.0
            for i in range(ncs):
                acc += Phi_c[r, i] * xc[i]
            for i in range(nin):
                acc += Gc[r, i] * inp[i]
            xcn[r] = acc
        for r in range(ncs):
            xc[r] = xcn[r]
        for m in range(M):
            j = k * M + m
            f = _sgn(xp[1])
            for r in range(npl):
                acc = gv[r] * v
                for i in range(npl):
                    acc += Phi_p[r, i] * xp[i]
                xn[r] = acc
            if f == 0.0:
                f = _sgn(xn[1])      # at rest: the sign of the motion that follows
            for r in range(npl):
                xn[r] += gf[r] * f
            F[j] = f
            if f != 0.0 and _sgn(xn[1]) == -f:
                alpha = _crossing_fraction(xp[1], xp[2], xn[1], xn[2], h)
                _split_gain(Jf, alpha, jf)
                for r in range(npl):
                    xn[r] += -2.0 * f * jf[r]
            for r in range(npl):
                xp[r] = xn[r]
            XP[j + 1] = xp
            if not (abs(xp[0]) < limit):
                return XP, OUT, W, F, j + 1
    F[n_samples * M] = F[n_samples * M - 1]
    return XP, OUT, W, F, -1


# ---------------------------------------------------------------------------
# result
# ---------------------------------------------------------------------------
@dataclass
class SimResult:
    """A simulated run; angles in degrees, time in seconds, controller signals in V.

    ``d_hat`` is None without a DOB and ``s`` None without a GSMC.  ``w`` is
    the value used for sgn(s) (±1, sat(s/φ) or the equivalent control).
    """

    scheme: str
    t: np.ndarray
    yd: np.ndarray
    y: np.ndarray
    ydot: np.ndarray
    yddot: np.ndarray
    u: np.ndarray
    v: np.ndarray
    d: np.ndarray
    d_hat: np.ndarray | None
    s: np.ndarray | None
    w: np.ndarray | None
    params: PaperParams
    options: dict = field(default_factory=dict)
    method: str = ""
    h: float = 0.0
    Ts: float | None = None

    @property
    def e(self) -> np.ndarray:
        """Tracking error y_d − y, deg."""
        return self.yd - self.y

    def _window(self, t0, t1):
        t0 = self.t[0] if t0 is None else t0
        t1 = self.t[-1] if t1 is None else t1
        if not (np.isfinite(t0) and np.isfinite(t1)) or t1 < t0:
            raise ValueError(f"window must satisfy t0 ≤ t1 (finite), got t0={t0!r}, t1={t1!r}")
        if t0 < self.t[0] - 1e-12 or t1 > self.t[-1] + 1e-9:
            raise ValueError(f"window [{t0}, {t1}] is outside the simulated span [{self.t[0]}, {self.t[-1]:.6g}]")
        m = (self.t >= t0 - 1e-12) & (self.t <= t1 + 1e-12)
        if not np.any(m):
            raise ValueError(f"window [{t0}, {t1}] contains no sample (step {self.h:g} s)")
        return m

    def rms(self, t0=None, t1=None, signal: str = "e") -> float:
        """RMS of a signal (default the tracking error) over [t0, t1] (time-weighted, trapezoid)."""
        m = self._window(t0, t1)
        x, t = getattr(self, signal)[m], self.t[m]
        if t.size < 2:
            return float(abs(x[0])) if x.size else float("nan")
        return float(np.sqrt(np.trapezoid(x**2, t) / (t[-1] - t[0])))

    def max_abs(self, t0=None, t1=None, signal: str = "e") -> float:
        """max |signal| over [t0, t1] (default the tracking error)."""
        return float(np.max(np.abs(getattr(self, signal)[self._window(t0, t1)])))

    def total_variation(self, t0=None, t1=None, signal: str = "v") -> float:
        """Σ|Δ signal| over [t0, t1]: a chattering measure (V)."""
        return float(np.sum(np.abs(np.diff(getattr(self, signal)[self._window(t0, t1)]))))

    def switching_rate(self, t0=None, t1=None) -> float:
        """Sign changes of the switch value w per second over [t0, t1] (0 without a GSMC)."""
        if self.w is None:
            return 0.0
        m = self._window(t0, t1)
        sg = np.sign(self.w[m])
        sg = sg[sg != 0]
        span = self.t[m][-1] - self.t[m][0]
        return float(np.count_nonzero(np.diff(sg)) / span) if span > 0 else 0.0


# ---------------------------------------------------------------------------
# public entry point
# ---------------------------------------------------------------------------
def _loop_cause(scheme, params, mopts=None):
    causes = []
    if mopts:
        what = (f"omega_f = {mopts['omega_f']:g} rad/s" if "omega_f" in mopts
                else f"observer_poles = {mopts.get('observer_poles')}")
        causes.append(f"the lag of the {mopts['measurement']} state estimate ({what}; try a faster one)")
    if "gsmc" in scheme:
        chk = check_theorem1(params)
        causes += list(chk.messages)
    if "dob" in scheme:
        sg = small_gain_margin(params)
        if sg >= 1:
            causes.append(f"the DOB inner loop fails the small-gain test ‖QΔ‖∞ = {sg:.3g} ≥ 1 for τ = {params.tau:g} s")
    if not causes:
        causes.append("the gains for this plant (k_p, k_i, k_d or k)")
    return "; ".join(causes)


def _without_sigma(sys) -> np.ndarray:
    """A with the GSMC's σ state removed.

    σ = c(A_n − b_n k)∫x_e only enters s, never the loop, so its column of A
    is zero and its eigenvalue (0, or 1 when sampled) says nothing about the
    stability of the loop; deleting row and column leaves the others exact.
    """
    keep = [i for i, n in enumerate(sys.state_labels) if not n.endswith("gsmc_sigma")]
    return sys.A[np.ix_(keep, keep)]


#: Controller discretisations for a digital controller (those of
#: :func:`control.sample_system` that give a causal controller); "tustin" is
#: the trapezoid rule, "euler" forward Euler.
DISCRETISATIONS = ("zoh", "foh", "tustin", "bilinear", "euler", "backward_diff")
_SIGMA = "gsmc_sigma"


def _check_discretisation(name, method):
    if method not in DISCRETISATIONS:
        raise ValueError(f"{name} must be one of {DISCRETISATIONS}, got {method!r}")


#: How a digital controller's DOB is discretised (:func:`sampled_controller`):
#: ``"held"`` — the DOB is a discrete block fed with the sampled position and
#: the held command v_k actually applied (the default); ``"emulation"`` — the
#: whole continuous controller, with v = u − d̂ closed in continuous time, is
#: discretised as one block (the book's first version, kept for comparison).
DOB_DISCRETISATIONS = ("held", "emulation")


def _check_dob_discretisation(method):
    if method not in DOB_DISCRETISATIONS:
        raise ValueError(f"dob_discretisation must be one of {DOB_DISCRETISATIONS}, got {method!r}")


def _sample_block(sys, Ts, method, sigma_method):
    """``sys`` sampled at ``Ts`` by ``method``, its GSMC state σ (if any) by ``sigma_method``.

    σ never feeds back into the other states (its row and column of A are
    zero), so the block is the parallel connection of σ and the rest and each
    part can be sampled on its own.
    """
    labels = list(sys.state_labels)
    sig = [i for i, n in enumerate(labels) if n.endswith(_SIGMA)]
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


def _held_dob_controller(scheme, Ts, params, derivative, N, discretisation, sigma_discretisation, measurement):
    """Digital controller whose DOB sees the applied command: outer block and DOB sampled apart.

    The outer controller (estimator and PID/GSMC, inputs
    :data:`CONTROLLER_INPUTS` r, outputs u, s) is sampled by
    ``discretisation``; the DOB d̂ = Q G_n⁻¹ y − Q v (inputs y, v) is sampled
    as a block of its own, and the loop v_k = u_k − d̂_k is closed in discrete
    time, so the Q-filter is driven by the held v_k the plant receives.  With
    the zero-order hold d̂_k does not depend on v_k (Q is strictly proper and
    the ZOH keeps D = 0).  A discretisation that gives the v-channel a direct
    term D_v (Tustin: D_v = −Q(2/Ts)) makes an algebraic loop, which is solved
    exactly: v_k = (u_k − a_k)/(1 + D_v), a_k the rest of d̂_k — one division
    the controller can do at the sample.  (``control.interconnect`` refuses
    algebraic loops, hence the block algebra here.)
    """
    full = controller_system(scheme, params, derivative, N, **measurement)
    m = {**dict(measurement="exact", omega_f=DEFAULT_OMEGA_F, observer_poles=DEFAULT_OBSERVER_POLES), **measurement}
    p = _controller_params(params)
    blocks = _outer_blocks(scheme, p, derivative, N, m["measurement"], m["omega_f"], m["observer_poles"])
    outer = _sample_block(_assemble(blocks, ["u"] + (["s"] if "gsmc" in scheme else []), "outer"), Ts,
                          discretisation, sigma_discretisation)
    dob = ct.sample_system(_dob_cached(p), Ts, method=discretisation)       # inputs y, v; output d_hat
    Ao, Bo, Cu, Du, Cs, Ds = outer.A, outer.B, outer.C[0], outer.D[0], outer.C[3], outer.D[3]
    Ad, Bdy, Bdv, Cd, Ddy, Ddv = dob.A, dob.B[:, 0], dob.B[:, 1], dob.C[0], dob.D[0, 0], dob.D[0, 1]
    if 1.0 + Ddv == 0.0:
        raise ValueError(f"the {discretisation} DOB at Ts = {Ts:g} s makes v_k = u_k − d̂_k singular (1 + D_v = 0)")
    ey = np.zeros(len(CONTROLLER_INPUTS))
    ey[CONTROLLER_INPUTS.index("y")] = 1.0
    alpha = 1.0 / (1.0 + Ddv)
    Cv = alpha * np.concatenate([Cu, -Cd])              # v = Cv x + Dv r, x = [x_outer, x_dob]
    Dv = alpha * (Du - Ddy * ey)
    no = Ao.shape[0]
    A = np.block([[Ao, np.zeros((no, Ad.shape[0]))], [np.zeros((Ad.shape[0], no)), Ad]])
    A[no:] += np.outer(Bdv, Cv)
    B = np.vstack([Bo, np.outer(Bdy, ey) + np.outer(Bdv, Dv)])
    Cu_x = np.concatenate([Cu, np.zeros(Ad.shape[0])])
    C = np.vstack([Cu_x, Cv, Cu_x - Cv, np.concatenate([Cs, np.zeros(Ad.shape[0])])])
    D = np.vstack([Du, Dv, Du - Dv, Ds])
    # same states, in the same order, as the continuous controller (its initial state, σ's label)
    assert list(full.state_labels[:no]) == list(outer.state_labels) and A.shape[0] == full.nstates
    return ct.ss(A, B, C, D, Ts, inputs=CONTROLLER_INPUTS, outputs=_CONTROLLER_OUTPUTS,
                 states=full.state_labels, name=f"{scheme} sampled")


def sampled_controller(scheme: str, Ts: float, params: PaperParams = PAPER, derivative: str = "velocity",
                       N: float = 1000.0, discretisation: str = "zoh", sigma_discretisation: str | None = None,
                       dob_discretisation: str = "held", **measurement) -> ct.StateSpace:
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
    """
    if not (np.isfinite(Ts) and Ts > 0):
        raise ValueError(f"Ts (sample time) must be finite and > 0 s, got {Ts!r}")
    sigma_discretisation = discretisation if sigma_discretisation is None else sigma_discretisation
    _check_discretisation("discretisation", discretisation)
    _check_discretisation("sigma_discretisation", sigma_discretisation)
    _check_dob_discretisation(dob_discretisation)
    if "dob" in scheme and dob_discretisation == "held":
        return _held_dob_controller(scheme, Ts, params, derivative, N, discretisation, sigma_discretisation,
                                    measurement)
    ctrl = controller_system(scheme, params, derivative, N, **measurement)
    out = _sample_block(ctrl, Ts, discretisation, sigma_discretisation)
    return out if sigma_discretisation == discretisation else ct.ss(
        out.A, out.B, out.C, out.D, Ts, inputs=CONTROLLER_INPUTS, outputs=ctrl.output_labels,
        states=list(ctrl.state_labels), name=f"{scheme} sampled")


@_single_threaded_blas
def sampled_poles(scheme: str, Ts: float, params: PaperParams = PAPER, load: str = "paper",
                  derivative: str = "velocity", N: float = 1000.0, discretisation: str = "zoh",
                  sigma_discretisation: str | None = None, dob_discretisation: str = "held",
                  **measurement) -> np.ndarray:
    """Eigenvalues (z-plane) of the loop sampled at Ts with the switching terms frozen.

    The plant is sampled with a zero-order hold, the controller by
    :func:`sampled_controller`, and the two are closed like
    :func:`closed_loop_system`; the GSMC's σ, which drives nothing (z = 1
    exactly), is left out.
    """
    plant = plant_ss(params, load)
    ctrl = sampled_controller(scheme, Ts, params, derivative, N, discretisation, sigma_discretisation,
                              dob_discretisation, **measurement)
    A, _, _, _ = _close_loop(ct.sample_system(plant, Ts, method="zoh"), ctrl)
    labels = ["plant_" + n for n in plant.state_labels] + [f"{scheme}_{n}" for n in ctrl.state_labels]
    keep = [i for i, n in enumerate(labels) if not n.endswith("gsmc_sigma")]
    return np.linalg.eigvals(A[np.ix_(keep, keep)])


def sampled_spectral_radius(scheme: str, Ts: float, params: PaperParams = PAPER, load: str = "paper",
                            derivative: str = "velocity", N: float = 1000.0, **options) -> float:
    """max |z| of :func:`sampled_poles`: the sampled loop is stable for small perturbations iff < 1.

    ``**options``: ``discretisation``, ``sigma_discretisation``,
    ``dob_discretisation`` (:func:`sampled_controller`) and the measurement
    options of :func:`controller_system`.
    """
    return float(np.max(np.abs(sampled_poles(scheme, Ts, params, load, derivative, N, **options))))


@_single_threaded_blas
def critical_sample_time(scheme: str, params: PaperParams = PAPER, load: str = "paper",
                         lo: float = 1e-7, hi: float = 0.1, rtol: float = 1e-4, n_scan: int = 61, **kw) -> float:
    """Longest Ts below which the sampled loop is stable (spectral radius < 1).

    Stability need not be lost only once as Ts grows (with some estimators it
    comes back), so a log-spaced scan of ``n_scan`` points over [lo, hi] finds
    the first unstable Ts, then a bisection refines the boundary below it to
    ``rtol``.  Returns ``hi`` if the whole scan is stable.  ``**kw`` go to
    :func:`sampled_spectral_radius` (derivative, N, measurement options).
    """
    grid = np.geomspace(lo, hi, n_scan)
    stable = [sampled_spectral_radius(scheme, T, params, load, **kw) < 1 for T in grid]
    if not stable[0]:
        raise ValueError(f"the {scheme} loop is unstable even at Ts = {lo:g} s")
    if all(stable):
        return hi
    first_bad = stable.index(False)
    lo, hi = grid[first_bad - 1], grid[first_bad]
    while hi - lo > rtol * lo:
        mid = math.sqrt(lo * hi)
        if sampled_spectral_radius(scheme, mid, params, load, **kw) < 1:
            lo = mid
        else:
            hi = mid
    return float(lo)


@_single_threaded_blas
def closed_loop_poles(scheme: str, params: PaperParams = PAPER, load: str = "paper",
                      derivative: str = "velocity", N: float = 1000.0, **measurement) -> np.ndarray:
    """Eigenvalues of the continuous closed loop with the switching terms frozen (σ left out)."""
    return np.linalg.eigvals(_without_sigma(closed_loop_system(scheme, params, load, derivative, N, **measurement)))


#: Smallest τ with which the simulator is validated against solve_ivp (tests).
_TAU_MIN = 1e-4
#: Largest h·|λ|max (fastest closed-loop mode) for the step: the linear part
#: is exact at any h, but the held switch, friction and measurement inputs
#: are not; measured against solve_ivp and h/10, h·|λ| = 3 and 10 are still
#: accurate to 3e-4 and 1e-5 deg.  Above this bound the default step is
#: refined and an explicit h is refused.
_H_LAMBDA_MAX = 20.0


def _real(name, value, rule, ok):
    """``value`` as a float if it is a finite real number satisfying ``ok``; else ValueError naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a real number with {rule}, got {value!r}")
    value = float(value)
    if not math.isfinite(value) or not ok(value):
        raise ValueError(f"{name} must be finite with {rule}, got {value!r}")
    return value


def _as_x0(x0):
    arr = np.asarray(x0, float)
    if arr.shape != (3,) or not np.all(np.isfinite(arr)):
        raise ValueError(f"x0 must be 3 finite numbers [y, ẏ, ÿ] in deg, deg/s, deg/s², got {x0!r}")
    return arr


@_single_threaded_blas
def simulate(scheme: str, t_final: float = 2.0, *, Ts: float | None = None, switch: str = "sgn",
             phi: float | None = None, load: str = "paper", reference=None, derivative: str = "velocity",
             N: float = 1000.0, h: float | None = None, measurement: str = "exact",
             omega_f: float = DEFAULT_OMEGA_F, observer_poles=DEFAULT_OBSERVER_POLES,
             noise_std: float = 0.0, quantization: float = 0.0, seed: int = 0,
             discretisation: str = "zoh", sigma_discretisation: str | None = None,
             dob_discretisation: str = "held", check_stability: bool = True, allow_divergence: bool = False,
             params: PaperParams = PAPER, **overrides) -> SimResult:
    """Simulate one control scheme on the paper's scenario (or a variant).

    Parameters
    ----------
    scheme : {"pid", "pid+dob", "gsmc", "dob+gsmc"}
        ``"gsmc"`` has no DOB (it isolates what the DOB adds); ``"dob+gsmc"``
        is the paper's proposal, v = u − d̂ (Eq. (19)).
    t_final : float
        Simulated time, s.
    Ts : float, optional
        Sample time of a digital controller (ZOH); None = continuous time.
    switch : {"sgn", "sat", "eq"}
        Realisation of sgn(s) in Eq. (10): relay, boundary layer sat(s/φ), or
        the equivalent control of ideal sliding (continuous time only).
    phi : float, optional
        Boundary-layer width (``switch="sat"``), in the unit of s.
    load : {"paper", "none", "friction", "linear"}
        Which torques of Eq. (2) act (see :data:`ehdob_core.plant.LOAD_MODELS`).
    reference : optional
        None (the paper's sine with ``amplitude``/``frequency``), a
        :class:`~ehdob_core.reference.SineReference`, or four callables.
    derivative : {"velocity", "filtered"}
        PID derivative source; ``N`` is the filter bandwidth, rad/s.
    h : float, optional
        Integration step, s (default :data:`DEFAULT_H`; with ``Ts`` it is
        rounded down so that Ts/h is an integer).
    measurement : {"exact", "differentiator", "observer"}
        Where the controller's ẏ, ÿ come from (:mod:`ehdob_core.measurement`):
        the plant state (the paper), a state-variable filter of bandwidth
        ``omega_f`` rad/s, or a Luenberger observer with ``observer_poles``.
    noise_std : float
        Standard deviation of white noise on the measured position, deg: one
        draw per integration step (continuous) or per sample (``Ts``), held
        over it — so the noise has no power above π/h (or π/Ts), and an
        estimator with bandwidth near 1/h sees a band-limited noise.
    quantization : float
        Position-encoder resolution, deg (0 = none).
    seed : int
        Seed of the noise generator (runs are reproducible).
    discretisation, sigma_discretisation : str
        With ``Ts``: how the controller (and, separately, the switching
        function's integral σ) is discretised, one of :data:`DISCRETISATIONS`
        (see :func:`sampled_controller`); default the zero-order hold.
    dob_discretisation : {"held", "emulation"}
        With ``Ts`` and a DOB: ``"held"`` (default) computes d̂ from the
        sampled position and the held command v_k actually applied;
        ``"emulation"`` discretises the continuous DOB loop instead (see
        :func:`sampled_controller`).
    check_stability : bool
        Refuse (ValueError) a loop that is unstable with the switching terms
        frozen (continuous eigenvalues, or the sampled spectral radius with
        ``Ts``).  ``False`` runs it anyway — to watch it blow up.
    allow_divergence : bool
        When |y| exceeds the blow-up limit: False raises
        :class:`SimulationDiverged`; True returns the run cut there (NaN
        afterwards) with ``options["diverged_at"]`` the time, s.
    params : PaperParams
        Base parameters; ``**overrides`` replace any of them by the paper's
        symbol (``tau``, ``q``, ``k``, ``K_a``, ``x0``, ...).

    Returns
    -------
    SimResult

    Raises
    ------
    ValueError
        Unknown scheme or option, bad parameter, or a loop that is unstable
        before simulating (e.g. ``Ts`` too long for the gains).
    SimulationDiverged
        If the response blows up during the run.
    """
    _check_scheme(scheme)
    params = params.replace(**overrides) if overrides else params
    if not isinstance(params, PaperParams):
        raise TypeError("params must be a PaperParams")
    if switch not in SWITCH_MODES:
        raise ValueError(f"switch must be one of {SWITCH_MODES}, got {switch!r}")
    if switch == "sat":
        _real("phi", phi, "phi > 0 (boundary-layer width, needed for switch='sat')", lambda x: x > 0)
    if load not in LOAD_MODELS:
        raise ValueError(f"load must be one of {sorted(LOAD_MODELS)}, got {load!r}")
    if derivative not in DERIVATIVE_MODES:
        raise ValueError(f"derivative must be one of {DERIVATIVE_MODES}, got {derivative!r}")
    _real("N", N, "N > 0 (derivative filter bandwidth, rad/s)", lambda x: x > 0)
    _real("t_final", t_final, "t_final > 0 s", lambda x: x > 0)
    h_given = h is not None
    h = _real("h", DEFAULT_H if h is None else h, "0 < h ≤ 1e-2 s (integration step)", lambda x: 0 < x <= 1e-2)
    if t_final < h:
        raise ValueError(f"t_final = {t_final:g} s must be at least one integration step h = {h:g} s")
    if Ts is not None:
        Ts = _real("Ts", Ts, "Ts > 0 s (sample time)", lambda x: x > 0)
    if "dob" in scheme and params.tau < _TAU_MIN:
        raise ValueError(f"tau = {params.tau:g} s is below {_TAU_MIN:g} s, the range in which the simulator is "
                         f"validated: the DOB's realisation has terms in 1/τ⁴ and its matrix exponential "
                         f"loses accuracy there")
    if "gsmc" in scheme:
        require_theorem1(params)
    ref = SineReference(params.amplitude, params.frequency) if reference is None else as_reference(reference)
    x0 = _as_x0(params.x0)
    has_dob, has_s = "dob" in scheme, "gsmc" in scheme
    # without a switching function the switch realisation is irrelevant
    mode = {"sgn": 0, "sat": 1, "eq": 2}[switch] if has_s else 0
    phi_v = float(phi) if mode == 1 else 1.0
    limit = 1e3 * (params.amplitude + float(np.max(np.abs(x0))) + 1.0)      # (a Python float: inf, not a warning)
    if not math.isfinite(limit):
        raise ValueError("amplitude and x0 are too large to detect a divergence (their scale overflows)")
    if measurement not in MEASUREMENTS:
        raise ValueError(f"measurement must be one of {MEASUREMENTS}, got {measurement!r}")
    for name, val in (("noise_std", noise_std), ("quantization", quantization)):
        _real(name, val, f"{name} ≥ 0 (deg)", lambda x: x >= 0)
    if not isinstance(seed, (int, np.integer)) or isinstance(seed, bool):
        raise TypeError(f"seed must be an integer, got {seed!r}")
    rng = np.random.default_rng(seed)
    mopts = {}
    if measurement != "exact":
        mopts = dict(measurement=measurement)
        if measurement == "differentiator":
            mopts["omega_f"] = _real("omega_f", omega_f, "omega_f > 0 (rad/s)", lambda x: x > 0)
        else:
            try:
                poles = np.atleast_1d(np.asarray(observer_poles, complex))
            except (TypeError, ValueError):
                raise ValueError(f"observer_poles must be 3 numbers, got {observer_poles!r}") from None
            mopts["observer_poles"] = tuple(complex(p_) if p_.imag else float(p_.real) for p_ in poles)
    opts = dict(switch=switch, phi=phi, load=load, derivative=derivative, N=N, noise_std=noise_std,
                quantization=quantization, seed=seed, measurement=measurement, diverged_at=None)
    opts.update(mopts)
    if Ts is not None:
        _check_discretisation("discretisation", discretisation)
        _check_discretisation("sigma_discretisation", discretisation if sigma_discretisation is None
                              else sigma_discretisation)
        _check_dob_discretisation(dob_discretisation)
        opts.update(discretisation=discretisation, sigma_discretisation=sigma_discretisation,
                    dob_discretisation=dob_discretisation)

    if Ts is None:
        mdl = _continuous_model(scheme, params, load, derivative, N, h, phi_v if mode == 1 else None, **mopts)
        sys, eig = mdl["sys"], mdl["eig"]
        fastest = float(np.max(np.abs(eig)))
        if h * fastest > _H_LAMBDA_MAX:
            if h_given:
                raise ValueError(f"h = {h:g} s is too long for this loop's fastest mode ({fastest:.4g} rad/s): "
                                 f"need h·|λ|max ≤ {_H_LAMBDA_MAX:g}, i.e. h ≤ {_H_LAMBDA_MAX / fastest:.3g} s")
            # refine the default step automatically (recorded in .h), dividing t_final exactly
            h = t_final / math.ceil(t_final * fastest / _H_LAMBDA_MAX)
            mdl = _continuous_model(scheme, params, load, derivative, N, h, phi_v if mode == 1 else None, **mopts)
            sys = mdl["sys"]
        if check_stability and np.max(eig.real) >= 0:
            raise ValueError(f"the {scheme} closed loop (switching terms frozen) is unstable, eigenvalue "
                             f"{eig[np.argmax(eig.real)]:.4g}; likely cause: {_loop_cause(scheme, params, mopts)}")
        n_steps = int(round(t_final / h))
        t = np.arange(n_steps + 1) * h
        R = ref(t)
        z0 = _initial_state(scheme, params, x0, derivative, N, R[:, 0], **mopts)
        s0 = float(np.asarray(params.c) @ (R[:3, 0] - x0))
        EX = np.vstack([R, np.full(t.size, s0)])          # (5, N+1)
        EXT = np.ascontiguousarray(EX.T)
        keys = ("Phi", "gf", "gn", "G0", "G1", "Jf")
        inside = tuple(mdl[k + "_in"] if mode == 1 else mdl[k] for k in keys)   # unused unless sat
        noise = noise_std * rng.standard_normal(t.size) if noise_std > 0 else np.zeros(t.size)
        Cout, Dout = sys.C, sys.D
        Y, W, status = _run_continuous(
            mdl["Phi"], mdl["gw"], mdl["gf"], mdl["gn"], mdl["G0"], mdl["G1"], mdl["Jf"], *inside,
            mdl["cs"], mdl["ds"], mdl["dsn"], EXT, noise, float(quantization), Cout,
            np.ascontiguousarray(Dout[:, :5]), Dout[:, 5].copy(), Dout[:, 6].copy(), Dout[:, 7].copy(),
            z0, mode, phi_v, limit, h)
        if status >= 0:
            if not allow_divergence:
                raise SimulationDiverged(f"{scheme}: |y| exceeded {limit:g} deg at t = {status * h:.4g} s; "
                                         f"likely cause: {_loop_cause(scheme, params, mopts)}")
            opts["diverged_at"] = status * h
        y, ydot, yddot, u, v, d, d_hat, s = Y.T
        method = (f"exact LTI discretisation (expm) on h = {h:g} s: reference first-order hold, switch value "
                  f"held per step ({switch}), friction reversals located inside the step")
        Tsr = None
    else:
        if switch == "eq":
            raise ValueError("switch='eq' (ideal sliding) is a continuous-time notion; use Ts=None or 'sgn'/'sat'")
        if not (np.isfinite(Ts) and Ts > 0):
            raise ValueError(f"Ts (sample time) must be finite and > 0 s, got {Ts!r}")
        if Ts > t_final:
            raise ValueError(f"Ts = {Ts:g} s must not exceed t_final = {t_final:g} s")
        dopts = dict(discretisation=discretisation, sigma_discretisation=sigma_discretisation,
                     dob_discretisation=dob_discretisation, **mopts)
        rho = sampled_spectral_radius(scheme, Ts, params, load, derivative, N, **dopts)
        if check_stability and rho >= 1:
            tc = critical_sample_time(scheme, params, load, derivative=derivative, N=N, **dopts)
            raise ValueError(f"Ts = {Ts:g} s is too long for the {scheme} loop: sampled closed loop "
                             f"(switching frozen) has spectral radius {rho:.4g} ≥ 1; it is stable for "
                             f"Ts < {tc:.4g} s with these gains (check_stability=False runs it anyway)")
        M = max(1, int(math.ceil(Ts / h - 1e-9)))
        hh = Ts / M
        n_samples = int(round(t_final / Ts))
        cd = sampled_controller(scheme, Ts, params, derivative, N, **dopts)
        pl = plant_ss(params, load)
        Phi_p, Gp, _, _ = _disc(pl.A, pl.B, np.zeros((3, 0)), hh)
        Jf = _fraction_table(pl.A, pl.B[:, 1], hh)
        t_s = np.arange(n_samples) * Ts
        R = np.ascontiguousarray(ref(t_s).T)
        z0 = _initial_state(scheme, params, x0, derivative, N, R[0], **mopts)
        noise = noise_std * rng.standard_normal(n_samples) if noise_std > 0 else np.zeros(n_samples)
        s0 = float(np.asarray(params.c) @ (R[0, :3] - x0))
        XP, OUT, W, F, status = _run_sampled(
            Phi_p, Gp[:, 0].copy(), Gp[:, 1].copy(), Jf, cd.A, cd.B, cd.C, cd.D,
            cd.C[3].copy(), cd.D[3].copy(), R, noise, float(quantization), s0, x0.copy(), z0[3:].copy(), M, mode, phi_v, limit, hh)
        if status >= 0:
            if not allow_divergence:
                raise SimulationDiverged(f"{scheme} at Ts = {Ts:g} s: |y| exceeded {limit:g} deg at "
                                         f"t = {status * hh:.4g} s; likely cause: sample time too long or "
                                         f"{_loop_cause(scheme, params, mopts)}")
            opts["diverged_at"] = status * hh
        t = np.arange(n_samples * M + 1) * hh
        idx = np.minimum(np.arange(t.size) // M, n_samples - 1)
        y, ydot, yddot = XP.T
        u, v, d_hat, s = OUT[idx].T
        W = W[idx]
        d = pl.C[3] @ XP.T + pl.D[3, 1] * F
        sd = sigma_discretisation if sigma_discretisation not in (None, discretisation) else None
        dd = (f", DOB {'held-command' if dob_discretisation == 'held' else 'emulation'}"
              if "dob" in scheme else "")
        method = (f"digital controller ({discretisation}" + (f", σ {sd}" if sd else "") + dd
                  + f" at Ts = {Ts:g} s), plant exact on h = {hh:g} s")
        Tsr = float(Ts)
        R = ref(t)
        h = hh
    return SimResult(scheme=scheme, t=t, yd=R[0], y=y, ydot=ydot, yddot=yddot, u=u, v=v, d=d,
                     d_hat=d_hat if has_dob else None, s=s if has_s else None,
                     w=W if has_s else None, params=params, options=opts, method=method, h=h, Ts=Tsr)
