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

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
import control as ct

from .params import PAPER, PaperParams
from .reference import SineReference

__all__ = [
    "LOAD_MODELS", "LOAD_SIGNS", "plant_tf", "plant_ss", "actual_plant_tf", "nominal_plant_tf",
    "companion_matrices", "load_torques", "equivalent_disturbance", "load_coefficients", "velocity_tf",
    "model_error", "model_error_by_parameter",
    "velocity_resonance_peak", "StepResponses", "step_responses", "model_error_peak", "ReferenceLoads",
    "loads_along_reference", "InertiaDoubleCount", "inertia_double_count", "block_disturbance",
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


def velocity_resonance_peak(params: PaperParams = PAPER, n: int = 300001) -> float:
    """Peak of |sG_p(jω)|/K_a, the resonance of the speed channel of Eq. (1), found on a grid.

    The plant-and-loads chapter compares it with the closed form 1/(2ξ_h√(1 − ξ_h²)) of a
    second-order system (valid for ξ_h < 1/√2).  The grid is ``n`` points,
    linear in ω from 1 rad/s to 3ω_h.

    Parameters
    ----------
    params : PaperParams
        The actual plant (K_a, ω_h, ξ_h).
    n : int
        Number of grid points, ≥ 2.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
        raise ValueError(f"n must be an integer ≥ 2 (grid points), got {n!r}")
    _, omega, xi = params.plant
    x = np.linspace(1, 3 * omega, n) / omega
    return float(np.max(1 / np.abs(1 - x**2 + 2j * xi * x)))


class StepResponses(NamedTuple):
    """Unit-step responses of :func:`step_responses`: angle (deg per V) and speed (deg/s per V)."""

    y_p: np.ndarray
    y_n: np.ndarray
    v_p: np.ndarray
    v_n: np.ndarray


def step_responses(t, params: PaperParams = PAPER) -> StepResponses:
    """Unit-step responses of the actual plant and the nominal model, angle and speed (Fig. 1.2).

    The plant-and-loads chapter, "Actual plant against nominal model".

    Parameters
    ----------
    t : array_like
        Increasing time grid from 0, s.
    params : PaperParams
        The actual plant (K_a, ω_h, ξ_h) and the nominal model (K_an, ω_hn, ξ_hn) of Eqs. (1) and (6).

    Returns
    -------
    StepResponses
        ``(y_p, y_n, v_p, v_n)``: the angles of G_p and G_n (ramps of slope K)
        and the speeds of :func:`velocity_tf` (settling at the velocity gain).
    """
    t = np.asarray(t, float)
    if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise ValueError("t must be a 1-D increasing grid of finite times (s), at least 2 points")
    G = (actual_plant_tf(params), nominal_plant_tf(params), velocity_tf(*params.plant), velocity_tf(*params.nominal))
    return StepResponses(*(np.asarray(ct.step_response(G_, t).outputs) for G_ in G))


def model_error_peak(omega, params: PaperParams = PAPER) -> tuple[np.ndarray, float, float]:
    """Δ(jω) of :func:`model_error` on a grid, and where its magnitude peaks (the plant-and-loads chapter, Fig. 1.3).

    Returns
    -------
    (Delta, w_peak, Delta_peak) : tuple
        Δ(jω) (complex) on ``omega``, the grid frequency of max |Δ| (rad/s)
        and that maximum (1).
    """
    Delta = model_error(omega, params)
    i = int(np.argmax(np.abs(Delta)))
    return Delta, float(np.asarray(omega, float)[i]), float(np.abs(Delta[i]))


@dataclass(frozen=True)
class ReferenceLoads:
    """The load torques of Eq. (2) along the reference of Sec. 4, as :func:`loads_along_reference` returns them.

    Attributes
    ----------
    t, yd, yd1, yd2, yd3 : numpy.ndarray
        Time (s) and y_d with its three derivatives (deg, deg/s, ...).
    torques : dict
        :func:`load_torques` on (y_d, ẏ_d, ÿ_d): ``T_J, T_f, T_d, T_p, T_L`` (N·m).
    d : numpy.ndarray
        :func:`equivalent_disturbance` along y_d (V).
    amplitudes : dict
        max |T| of ``T_J, T_f, T_d, T_p`` (N·m).
    u_ff : numpy.ndarray
        The nominal feed-forward f ẋ_d of Eq. (10), the control the motion itself needs (V).
    K_t : float
        The torque per unit command that converts the torques into V at the plant input (N·m/V).
    """

    t: np.ndarray
    yd: np.ndarray
    yd1: np.ndarray
    yd2: np.ndarray
    yd3: np.ndarray
    torques: dict
    d: np.ndarray
    amplitudes: dict
    u_ff: np.ndarray
    K_t: float

    @property
    def u_ff_amp(self) -> float:
        """max |u_ff| (V)."""
        return float(np.max(np.abs(self.u_ff)))

    @property
    def others(self) -> float:
        """The largest amplitude of the torques other than friction, T_J, T_d and T_p (N·m)."""
        return max(self.amplitudes["T_J"], self.amplitudes["T_d"], self.amplitudes["T_p"])

    @property
    def lines(self) -> tuple[str, ...]:
        """The printed summary: each amplitude in N·m and at the plant input (V), then max |u_ff|."""
        a = self.amplitudes
        return (*(f"max |{k}| = {a[k]:.3e} N·m -> {a[k] / self.K_t:.3e} V at the input" for k in a),
                f"control the motion needs (nominal model): max |u_ff| = {self.u_ff_amp:.3f} V")


def loads_along_reference(params: PaperParams = PAPER, n: int = 4001) -> ReferenceLoads:
    """The four torques of Eq. (2) over one period of the reference, as if the plant tracked perfectly.

    The plant-and-loads chapter, "The load torques of Eq. (2) over one reference period"
    (Fig. 1.4): y_d = A sin 2πft of Sec. 4 on ``n`` points of [0, 1/f],
    the torques (angles in radians inside, :func:`load_torques`), the
    equivalent input disturbance d = −T_L/K_t and the feed-forward
    u_ff = f ẋ_d of Eq. (10) (:func:`ehdob_core.gsmc.feedforward_gain`).

    Parameters
    ----------
    params : PaperParams
        Reference (A, f), load coefficients (J, M_f0, K_d, K_p, K_t) and the nominal model.
    n : int
        Number of time points, ≥ 2.
    """
    from .gsmc import feedforward_gain          # here: gsmc imports plant

    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 2:
        raise ValueError(f"n must be an integer ≥ 2 (time points), got {n!r}")
    t = np.linspace(0, 1 / params.frequency, n)
    yd, yd1, yd2, yd3 = SineReference(params.amplitude, params.frequency)(t)
    TQ = load_torques(yd, yd1, yd2, params)
    amp = {k: float(np.max(np.abs(TQ[k]))) for k in ("T_J", "T_f", "T_d", "T_p")}
    return ReferenceLoads(t=t, yd=yd, yd1=yd1, yd2=yd2, yd3=yd3, torques=TQ,
                          d=equivalent_disturbance(yd, yd1, yd2, params), amplitudes=amp,
                          u_ff=feedforward_gain(params) @ np.vstack([yd1, yd2, yd3]), K_t=params.K_t)


@dataclass(frozen=True)
class InertiaDoubleCount:
    """What the inertia torque T_J = Jÿ of Eq. (2) does when ω_h already holds the shaft inertia J_t.

    Attributes
    ----------
    J_t : float
        The shaft inertia the book's K_t implies, J_t = 2ξ_hK_t/(K_aω_h), K_a in rad/(s·V) (kg·m²).
    J_ratio : float
        J/J_t.
    omega_shift : float
        Physical model (J added to J_t): the relative drop 1 − (1 + J/J_t)^(−1/2) of ω_h.
    omega_book, zeta_book : float
        Book's model (d = −Jÿ/K_t, the only load): natural frequency (rad/s) and
        damping ratio of the plant's quadratic, from :func:`plant_ss`.
    xi_h : float
        The plant's own damping ratio ξ_h, for comparison.
    """

    J_t: float
    J_ratio: float
    omega_shift: float
    omega_book: float
    zeta_book: float
    xi_h: float

    @property
    def lines(self) -> tuple[str, str, str]:
        """The printed summary (J_t and J/J_t, the physical shift of ω_h, the book's ξ_h)."""
        return (f"J_t = {self.J_t:.4f} kg·m², J/J_t = {self.J_ratio:.2e}",
                f"physical model: omega_h -{100 * self.omega_shift:.2f} %",
                f"book's model:   xi_h {self.xi_h:g} -> {self.zeta_book:.4f}")


def inertia_double_count(params: PaperParams = PAPER) -> InertiaDoubleCount:
    """The inertia torque of Eq. (2) counted twice: its effect in the physical and in the book's model.

    The plant-and-loads chapter, "The inertia torque counts inertia twice": ω_h² = 4β_eD_m²/(V_tJ_t)
    already contains the shaft inertia J_t; the torque balance ties it to the
    book's K_t by J_t = 2ξ_hK_t/(K_aω_h) (K_a in rad/(s·V)).  Physically a
    load inertia J replaces J_t by J_t + J; in the book's model (d = −T_L/K_t,
    lead dropped) T_J adds K_aJ/K_t to the s² coefficient of Eq. (1)
    (read here from the characteristic polynomial of :func:`plant_ss` with
    K_d = K_p = 0 and Coulomb friction as an exogenous input).
    """
    J_t = 2 * params.xi_h * params.K_t / (DEG2RAD * params.K_a * params.omega_h)
    J_ratio = params.J / J_t
    cp = np.poly(plant_ss(params.replace(K_d=0.0, K_p=0.0), load="paper").A)
    omega_book = float(np.sqrt(cp[2]))
    return InertiaDoubleCount(J_t=float(J_t), J_ratio=float(J_ratio), omega_shift=float(1 - 1 / np.sqrt(1 + J_ratio)),
                              omega_book=omega_book, zeta_book=float(cp[1] / (2 * omega_book)), xi_h=params.xi_h)


def block_disturbance(x, params: PaperParams = PAPER, load: str = "paper") -> np.ndarray:
    """The ``d`` output of :func:`plant_ss` for plant states x = [y, ẏ, ÿ] (deg, ...), with fric = sgn(ẏ).

    What the simulator's plant block adds at the input; the plant-and-loads chapter checks it
    against :func:`equivalent_disturbance` (d = −T_L/K_t).

    Parameters
    ----------
    x : array_like, shape (3,) or (N, 3)
        Plant states, deg, deg/s, deg/s².
    params : PaperParams
        Load coefficients and K_t.
    load : str
        Load model (:data:`LOAD_MODELS`).
    """
    x = np.asarray(x, float)
    if x.shape[-1:] != (3,) or x.ndim > 2 or not np.all(np.isfinite(x)):
        raise ValueError(f"x must be finite plant states of shape (3,) or (N, 3), got shape {x.shape}")
    P = plant_ss(params, load=load)
    fric = np.sign(x[..., 1])
    return x @ P.C[3] + P.D[3, 1] * fric
