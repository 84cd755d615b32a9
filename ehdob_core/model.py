"""Loop assembly: the controller of a scheme as one LTI block, and the closed loop.

Between switching instants the whole closed loop — plant (Eq. (1)) with the
linear load torques (Eq. (2)), DOB (Eqs. (3)-(7)), GSMC (Eqs. (9)-(10)) or
PID, and an optional state estimator (:mod:`ehdob_core.measurement`) — is
linear time-invariant, driven by the reference, by the switch value ``w``
(sgn(s), sat(s/φ) or the equivalent control), by the Coulomb sign sgn(ẏ) and
by the position-measurement error ``n``.  The controller is assembled with
:func:`control.interconnect` (:func:`controller_system`); the loop is closed
by the block formula :func:`close_loop`, checked against
:func:`closed_loop_interconnect` in the tests.

What a scheme is comes from :mod:`ehdob_core.schemes`; the outer
controller's block from :data:`OUTER_BLOCKS`.  Model assembly is cached
(:mod:`ehdob_core.cache`) per controller, i.e. with the plant-only fields of
the parameters reset (:func:`controller_params`).
"""
from __future__ import annotations

import numpy as np
import control as ct

from .blas import single_threaded
from . import schemes
from .cache import cached, read_only_ss
from .dob import dob_ss, dob_steady_motion_state
from .errors import check_keywords
from .gsmc import CONTROLLER_INPUTS, gsmc_ss
from .measurement import differentiator_ss, observer_ss
from .options import ControllerOptions, MeasurementOptions
from .params import PAPER, PaperParams
from .pid import pid_ss
from .plant import plant_ss

__all__ = ["OUTER_BLOCKS", "CONTROLLER_OUTPUTS", "LOOP_INPUTS", "LOOP_OUTPUTS", "PLANT_FIELDS", "controller_params",
           "controller_options", "controller_block", "outer_block", "dob_block", "controller_system",
           "closed_loop_system", "loop_system", "closed_loop_interconnect", "close_loop", "stability_matrix",
           "closed_loop_poles", "initial_state", "SIGMA_STATE"]

#: The outer controller's LTI block, by :attr:`ehdob_core.schemes.Scheme.outer`.
OUTER_BLOCKS = {
    "pid": lambda params, copts: pid_ss(params, copts.derivative, copts.N),
    "gsmc": lambda params, copts: gsmc_ss(params),
}
#: Outputs of every controller block (``d_hat`` and ``s`` are zero where the scheme has none).
CONTROLLER_OUTPUTS = ["u", "v", "d_hat", "s"]
#: Inputs of the closed loop: reference and derivatives, s(0), switch value, Coulomb sign, measurement error.
LOOP_INPUTS = ["yd", "yd1", "yd2", "yd3", "s0", "w", "fric", "n"]
#: Outputs of the closed loop.
LOOP_OUTPUTS = ["y", "ydot", "yddot", "u", "v", "d", "d_hat", "s"]
#: Fields that do not enter any controller (the actual plant, the loads, the scenario, the actuator).
PLANT_FIELDS = ("K_a", "omega_h", "xi_h", "J", "M_f0", "K_d", "K_p", "K_t", "amplitude", "frequency", "x0",
                "v_max")
_MEASUREMENT_KEYWORDS = ("measurement", "omega_f", "observer_poles")
#: Label suffix of the GSMC's σ state, which only feeds s (never the loop).
SIGMA_STATE = "gsmc_sigma"


def controller_params(params: PaperParams) -> PaperParams:
    """``params`` with the plant-only fields at their paper values: the controller's cache key."""
    return params.replace(**{f: getattr(PAPER, f) for f in PLANT_FIELDS})


def controller_options(derivative: str = ControllerOptions.derivative, N: float = ControllerOptions.N,
                       **measurement) -> ControllerOptions:
    """:class:`ControllerOptions` from the positional keywords of the public functions."""
    check_keywords("the estimator options", measurement, _MEASUREMENT_KEYWORDS, "keyword")
    return ControllerOptions(derivative, N, MeasurementOptions(**measurement))


def _relabel(sys, inputs=None, outputs=None):
    return ct.ss(sys.A, sys.B, sys.C, sys.D, inputs=inputs or sys.input_labels,
                 outputs=outputs or sys.output_labels, states=sys.state_labels, name=sys.name)


def _outer_blocks(scheme: str, params: PaperParams, copts: ControllerOptions) -> list:
    """The controller without its DOB: the state estimator (if any) and the PID or GSMC block."""
    sch = schemes.get(scheme)
    base = OUTER_BLOCKS[sch.outer](params, copts)
    m = copts.measurement
    if m.measurement == "exact":
        return [base]
    est = (differentiator_ss(m.omega_f) if m.measurement == "differentiator" else
           observer_ss(params, m.observer_poles, "u" if sch.has_dob else "v"))
    est = _relabel(est, inputs=["y"] + est.input_labels[1:], outputs=["y_hat", "ydot_hat", "yddot_hat"])
    return [est, _relabel(base, inputs=["y_hat", "ydot_hat", "yddot_hat"] + base.input_labels[3:])]


def _assemble(blocks, outs, name) -> ct.StateSpace:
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
    for i, n in enumerate(CONTROLLER_OUTPUTS):
        if n in outs:
            C[i], D[i, cols] = sys.C[outs.index(n)], sys.D[outs.index(n)]
    return read_only_ss(ct.ss(sys.A, B, C, D, inputs=CONTROLLER_INPUTS, outputs=CONTROLLER_OUTPUTS,
                              states=sys.state_labels, name=name))


@cached(64)
def dob_block(params: PaperParams) -> ct.StateSpace:
    """The DOB of Eqs. (3)-(7) (:func:`ehdob_core.dob.dob_ss`), cached per controller parameters."""
    return read_only_ss(dob_ss(params))


@cached(256)
def controller_block(scheme: str, params: PaperParams, copts: ControllerOptions) -> ct.StateSpace:
    """The controller of ``scheme`` as one named LTI block (see :func:`controller_system`)."""
    key = controller_params(params)
    if key != params:        # build (and cache) once per controller, whatever the plant
        return controller_block(scheme, key, copts)
    sch = schemes.get(scheme)
    blocks = _outer_blocks(scheme, params, copts)
    if sch.has_dob:
        blocks += [dob_ss(params), ct.summing_junction(["u", "-d_hat"], "v", name="v_sum")]
    else:
        blocks += [ct.summing_junction(["u"], "v", name="v_sum")]
    outs = ["u", "v"] + (["d_hat"] if sch.has_dob else []) + (["s"] if sch.has_switching_function else [])
    return _assemble(blocks, outs, scheme)


@cached(256)
def outer_block(scheme: str, params: PaperParams, copts: ControllerOptions) -> ct.StateSpace:
    """The controller of ``scheme`` without its DOB (outputs u, s; v, d_hat zero): the outer loop alone."""
    key = controller_params(params)
    if key != params:
        return outer_block(scheme, key, copts)
    outs = ["u"] + (["s"] if schemes.get(scheme).has_switching_function else [])
    return _assemble(_outer_blocks(scheme, params, copts), outs, "outer")


def controller_system(scheme: str, params: PaperParams = PAPER, derivative: str = ControllerOptions.derivative,
                      N: float = ControllerOptions.N, **measurement) -> ct.StateSpace:
    """The controller of ``scheme`` as one named LTI block.

    Inputs :data:`ehdob_core.gsmc.CONTROLLER_INPUTS` (``y, ydot, yddot`` are
    what is measured); outputs ``u, v, d_hat, s`` (``d_hat`` and ``s`` are
    identically zero where the scheme has no DOB or no switching function).
    With a DOB, ``v = u − d̂`` (Eq. (19)).  ``**measurement`` (``measurement``,
    ``omega_f``, ``observer_poles``, see :class:`~ehdob_core.options.MeasurementOptions`):
    with an estimator the PID/GSMC see the estimates of
    :mod:`ehdob_core.measurement` built from the measured position alone.
    """
    schemes.check_scheme(scheme)
    return controller_block(scheme, params, controller_options(derivative, N, **measurement))


def close_loop(plant, ctrl):
    """A, B, C, D of plant + controller in feedback (continuous or discrete alike).

    Plant inputs (v, fric), outputs (y, ẏ, ÿ, d), no feedthrough to y, ẏ, ÿ;
    controller inputs :data:`CONTROLLER_INPUTS`, outputs (u, v, d̂, s).  Loop
    inputs :data:`LOOP_INPUTS`; the measured position is y + n.  Outputs
    :data:`LOOP_OUTPUTS`; states: plant's, then controller's.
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


@cached(256)
def loop_system(scheme: str, params: PaperParams, load: str, copts: ControllerOptions) -> ct.StateSpace:
    """The closed loop of :func:`closed_loop_system`, keyed by option objects (cached)."""
    plant, ctrl = plant_ss(params, load), controller_block(scheme, params, copts)
    A, B, C, D = close_loop(plant, ctrl)
    return read_only_ss(ct.ss(A, B, C, D, inputs=LOOP_INPUTS, outputs=LOOP_OUTPUTS,
                              states=["plant_" + n for n in plant.state_labels]
                              + [f"{scheme}_{n}" for n in ctrl.state_labels], name=f"{scheme} loop"))


def closed_loop_system(scheme: str, params: PaperParams = PAPER, load: str = "paper",
                       derivative: str = ControllerOptions.derivative, N: float = ControllerOptions.N,
                       **measurement) -> ct.StateSpace:
    """Plant + loads + controller as one LTI system.

    Inputs ``yd, yd1, yd2, yd3, s0, w, fric, n``; outputs ``y, ydot, yddot, u,
    v, d, d_hat, s``; states: the plant's [y, ẏ, ÿ], then the controller's.
    ``n`` is added to the measured position (noise and quantisation error);
    ``**measurement`` are the estimator options of :func:`controller_system`.

    The loop is closed by the block formula :func:`close_loop` rather than by
    :func:`control.interconnect`, which linearises numerically and costs tens
    of ms — too slow for Monte Carlo batches and sliders; the two agree to
    rounding (see the tests and :func:`closed_loop_interconnect`).
    """
    schemes.check_scheme(scheme)
    return loop_system(scheme, params, load, controller_options(derivative, N, **measurement))


def closed_loop_interconnect(scheme: str, params: PaperParams = PAPER, load: str = "paper",
                             derivative: str = ControllerOptions.derivative, N: float = ControllerOptions.N,
                             **measurement) -> ct.StateSpace:
    """The closed loop of :func:`closed_loop_system`, built by :func:`control.interconnect`.

    This is the reference construction (named signals, sensor junctions); the
    simulator uses the equivalent closed form of :func:`closed_loop_system`,
    which the tests check against it.
    """
    plant = plant_ss(params, load)
    ctrl = _relabel(controller_system(scheme, params, derivative, N, **measurement),
                    inputs=["y_m", "ydot_m", "yddot_m"] + CONTROLLER_INPUTS[3:])
    sensor = [ct.summing_junction(["y", "n"], "y_m", name="position_sensor"),
              ct.summing_junction(["ydot"], "ydot_m", name="velocity_sensor"),
              ct.summing_junction(["yddot"], "yddot_m", name="acceleration_sensor")]
    return ct.interconnect([plant, ctrl] + sensor, inplist=LOOP_INPUTS, outlist=LOOP_OUTPUTS,
                           inputs=LOOP_INPUTS, outputs=LOOP_OUTPUTS, name=f"{scheme} loop")


def stability_matrix(A: np.ndarray, state_labels) -> np.ndarray:
    """A with the GSMC's σ state removed.

    σ = c(A_n − b_n k)∫x_e only enters s, never the loop, so its column of A
    is zero (the unit vector once sampled) and its eigenvalue (0, or 1 when
    sampled) says nothing about the stability of the loop; deleting row and
    column leaves the other eigenvalues exact.
    """
    keep = [i for i, n in enumerate(state_labels) if not n.endswith(SIGMA_STATE)]
    return np.asarray(A)[np.ix_(keep, keep)]


@single_threaded
def closed_loop_poles(scheme: str, params: PaperParams = PAPER, load: str = "paper",
                      derivative: str = ControllerOptions.derivative, N: float = ControllerOptions.N,
                      **measurement) -> np.ndarray:
    """Eigenvalues of the continuous closed loop with the switching terms frozen (σ left out)."""
    sys = closed_loop_system(scheme, params, load, derivative, N, **measurement)
    return np.linalg.eigvals(stability_matrix(sys.A, sys.state_labels))


def initial_state(scheme: str, params: PaperParams, x0, copts: ControllerOptions, ref0) -> np.ndarray:
    """Plant at x0, integrators at zero, DOB in steady motion at (y, ẏ)(0), filters at rest at y(0)."""
    ctrl = controller_block(scheme, params, copts)
    xc = np.zeros(ctrl.nstates)
    labels = ctrl.state_labels
    for name in ("differentiator_f0", "observer_o0"):
        if name in labels:
            xc[labels.index(name)] = x0[0]
    if schemes.get(scheme).has_dob:
        dob = dob_block(controller_params(params))
        idx = [labels.index(f"{dob.name}_{n}") for n in dob.state_labels]       # interconnect's state names
        # at rest at y(0), or in steady motion at ẏ(0): d̂(0) = 0 either way
        xc[idx] = dob_steady_motion_state(dob, x0[0], x0[1], params.K_an)
    if copts.derivative == "filtered" and "pid_filt" in labels:
        xc[labels.index("pid_filt")] = (ref0[0] - x0[0]) / copts.N
    return np.concatenate([x0, xc])
