"""The electro-hydraulic servo plant, Eq. (1), and its load torques, Eq. (2).

Eq. (1):  G_p(s) = K_a / ( s (s²/ω_h² + 2 ξ_h s/ω_h + 1) ).

State space with x = [y, ẏ, ÿ] (the state of Eq. (8)):

    ẋ = A x + b w,   A = [[0, 1, 0], [0, 0, 1], [0, −ω_h², −2 ξ_h ω_h]],
    b = [0, 0, K_a ω_h²],

where ``w`` is the plant input (controller output plus equivalent load
disturbance, ``w = v + d``).

Loads (Eq. (2)) — the paper never says how a torque reaches the plant input or
in which unit.  The book's defaults (see :data:`ehdob_core.params.CONVENTIONS`)
are: the total load torque T_L = T_J + T_f + T_d + T_p opposes motion and acts as
the equivalent input disturbance ``d = −T_L / K_t`` (K_t = 1), and because J,
K_d and K_p are given per radian, T_L is evaluated with angles in radians while
the simulation itself runs in degrees.
"""
from __future__ import annotations

import numpy as np
import control as ct

from .params import PAPER, PaperParams

__all__ = [
    "LOAD_MODELS", "LOAD_SIGNS", "plant_tf", "plant_ss", "actual_plant_tf", "nominal_plant_tf",
    "companion_matrices", "load_torques", "equivalent_disturbance", "load_coefficients", "velocity_tf",
    "model_error", "model_error_by_parameter",
]

DEG2RAD = np.pi / 180.0

#: Load models accepted by ``load=``: which torques of Eq. (2) act.
LOAD_MODELS = {
    "paper": ("T_J", "T_f", "T_d", "T_p"),
    "none": (),
    "friction": ("T_f",),
    "linear": ("T_J", "T_d", "T_p"),
    "reversed": ("T_J", "T_f", "T_d", "T_p"),
}

#: Sign of the load in ``d = sign·T_L/K_t``: −1 (the torques oppose motion, the book's
#: convention) for every model except ``"reversed"`` (the same torques aiding motion,
#: d = +T_L/K_t: the other reading of Eq. (2), whose sign the paper does not state).
LOAD_SIGNS = {"reversed": 1.0}


def _check_positive(name, value):
    if not np.isfinite(value) or value <= 0:
        raise ValueError(f"{name} must be finite and > 0, got {value!r}")


def companion_matrices(K: float, omega: float, xi: float) -> tuple[np.ndarray, np.ndarray]:
    """A and b of Eq. (1) in the state x = [y, ẏ, ÿ] (the form of Eq. (8)).

    Parameters
    ----------
    K : float
        Gain K_a (or K_an), deg/(s·V).
    omega : float
        Natural frequency ω_h (or ω_hn), rad/s.
    xi : float
        Damping ratio ξ_h (or ξ_hn).
    """
    _check_positive("K", K)
    _check_positive("omega", omega)
    if not np.isfinite(xi) or xi < 0:
        raise ValueError(f"xi must be finite and ≥ 0, got {xi!r}")
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, -omega**2, -2.0 * xi * omega]])
    b = np.array([0.0, 0.0, K * omega**2])
    return A, b


def plant_tf(K: float, omega: float, xi: float) -> ct.TransferFunction:
    """Eq. (1)/(6) as a transfer function ``K / (s (s²/ω² + 2ξ s/ω + 1))``."""
    _check_positive("K", K)
    _check_positive("omega", omega)
    return ct.tf([K], [1.0 / omega**2, 2.0 * xi / omega, 1.0, 0.0])


def actual_plant_tf(params: PaperParams = PAPER) -> ct.TransferFunction:
    """The actual plant G_p(s) of Eq. (1) with (K_a, ω_h, ξ_h)."""
    return plant_tf(*params.plant)


def nominal_plant_tf(params: PaperParams = PAPER) -> ct.TransferFunction:
    """The nominal model G_n(s) of Eq. (6) with (K_an, ω_hn, ξ_hn)."""
    return plant_tf(*params.nominal)


def load_coefficients(params: PaperParams = PAPER, load: str = "paper") -> tuple[np.ndarray, float]:
    """Equivalent input disturbance as ``d = −(l·x) − m·sgn(ẏ)`` with x in degrees.

    For ``load="reversed"`` (:data:`LOAD_SIGNS`) ``l`` and ``m`` are negated.

    Returns
    -------
    l : ndarray, shape (3,)
        Linear part (T_p, T_d, T_J) per degree, divided by K_t: V per (deg, deg/s, deg/s²).
    m : float
        Coulomb part M_f0 / K_t, V.
    """
    if load not in LOAD_MODELS:
        raise ValueError(f"load must be one of {sorted(LOAD_MODELS)}, got {load!r}")
    act = LOAD_MODELS[load]
    l = np.array([
        params.K_p if "T_p" in act else 0.0,
        params.K_d if "T_d" in act else 0.0,
        params.J if "T_J" in act else 0.0,
    ]) * DEG2RAD / params.K_t
    m = params.M_f0 / params.K_t if "T_f" in act else 0.0
    if LOAD_SIGNS.get(load, -1.0) > 0:          # d = +T_L/K_t
        l, m = -l, -m
    return l, m


def plant_ss(params: PaperParams = PAPER, load: str = "paper", nominal: bool = False) -> ct.StateSpace:
    """Plant of Eq. (1) with the linear load torques folded in, as named state space.

    Inputs ``v`` (controller output, V) and ``fric`` (the value of sgn(ẏ), so
    that the Coulomb torque is an exogenous input the simulator sets); outputs
    ``y, ydot, yddot`` (deg, deg/s, deg/s²) and ``d`` (the equivalent input
    disturbance of the loads, V).  States ``y, ydot, yddot``.

    The plant input is ``v + d`` with ``d = −T_L/K_t`` (Eq. (2), book
    conventions), so ``ẋ = A x + b (v + d)``.
    """
    A, b = companion_matrices(*(params.nominal if nominal else params.plant))
    l, m = load_coefficients(params, load)
    Acl = A - np.outer(b, l)
    B = np.column_stack([b, -m * b])
    C = np.vstack([np.eye(3), -l])
    D = np.zeros((4, 2))
    D[3, 1] = -m
    return ct.ss(Acl, B, C, D, inputs=["v", "fric"], outputs=["y", "ydot", "yddot", "d"],
                 states=["y", "ydot", "yddot"], name="plant")


def load_torques(y_deg, ydot_deg, yddot_deg, params: PaperParams = PAPER) -> dict:
    """The four load torques of Eq. (2) (N·m) for angles given in degrees.

    Angles are converted to radians first because J, K_d and K_p are per
    radian (Sec. 4 units).  sgn(0) = 0.

    Returns
    -------
    dict
        Keys ``T_J, T_f, T_d, T_p, T_L`` (arrays like the inputs).
    """
    y = np.asarray(y_deg, float) * DEG2RAD
    yd = np.asarray(ydot_deg, float) * DEG2RAD
    ydd = np.asarray(yddot_deg, float) * DEG2RAD
    out = dict(T_J=params.J * ydd, T_f=params.M_f0 * np.sign(yd), T_d=params.K_d * yd, T_p=params.K_p * y)
    out["T_L"] = out["T_J"] + out["T_f"] + out["T_d"] + out["T_p"]
    return out


def equivalent_disturbance(y_deg, ydot_deg, yddot_deg, params: PaperParams = PAPER, load: str = "paper"):
    """Equivalent input disturbance d = −T_L/K_t (V) of the chosen load model."""
    l, m = load_coefficients(params, load)
    y, yd, ydd = (np.asarray(a, float) for a in (y_deg, ydot_deg, yddot_deg))
    return -(l[0] * y + l[1] * yd + l[2] * ydd) - m * np.sign(yd)


def velocity_tf(K: float, omega: float, xi: float) -> ct.TransferFunction:
    """The speed channel s·G of Eq. (1)/(6): ``K / (s²/ω² + 2ξ s/ω + 1)``, deg/s per V.

    The plant without its integrator: a unit step of u gives a speed that
    settles at the velocity gain K (Chapter 1's step responses).

    Parameters
    ----------
    K : float
        Gain K_a (or K_an), deg/(s·V), > 0.
    omega : float
        Natural frequency ω_h (or ω_hn), rad/s, > 0.
    xi : float
        Damping ratio ξ_h (or ξ_hn), ≥ 0.
    """
    _check_positive("K", K)
    _check_positive("omega", omega)
    if not np.isfinite(xi) or xi < 0:
        raise ValueError(f"xi must be finite and ≥ 0, got {xi!r}")
    return ct.tf([K], [1.0 / omega**2, 2.0 * xi / omega, 1.0])


def model_error(omega, params: PaperParams = PAPER) -> np.ndarray:
    """The multiplicative model error Δ(jω) = G_p(jω)/G_n(jω) − 1 of Eqs. (1) and (6) (complex, 1).

    Parameters
    ----------
    omega : array_like
        Frequencies, rad/s, finite and > 0.
    params : PaperParams
        The actual plant (K_a, ω_h, ξ_h) and the nominal model (K_an, ω_hn, ξ_hn).
    """
    w = np.asarray(omega, float)
    if w.size == 0 or not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise ValueError("omega must be a non-empty array of finite frequencies > 0 (rad/s)")
    jw = 1j * w
    ratio = np.squeeze(actual_plant_tf(params)(jw)) / np.squeeze(nominal_plant_tf(params)(jw))
    return np.reshape(ratio - 1, w.shape)


def model_error_by_parameter(omega, params: PaperParams = PAPER, names=("K_a", "omega_h", "xi_h")) -> dict:
    """|Δ(jω)| when only one parameter of the actual plant differs from the nominal model.

    For each name the plant is the nominal model with that one parameter set
    to its value in ``params`` (the others equal to the nominal ones), so each
    curve shows what that parameter alone contributes to Δ (Chapter 1's
    exercises).  Returns ``{name: |Δ(jω)|}`` on ``omega`` (rad/s).

    Parameters
    ----------
    omega : array_like
        Frequencies, rad/s, finite and > 0.
    params : PaperParams
        The plant whose parameters are taken one at a time.
    names : sequence of str
        Parameters of the actual plant, among ``"K_a"``, ``"omega_h"``, ``"xi_h"``.
    """
    allowed = ("K_a", "omega_h", "xi_h")
    bad = [n for n in names if n not in allowed]
    if bad or not len(names):
        raise ValueError(f"names must be a non-empty selection of {allowed}, got {tuple(names)!r}")
    base = params.nominal_as_actual()
    return {n: np.abs(model_error(omega, base.replace(**{n: getattr(params, n)}))) for n in names}
