"""Global sliding mode control, Eqs. (8)-(18).

With the DOB closing the inner loop, the outer loop sees (Eq. (8))

    ẋ = A_n x + b_n (u + d̃),   x = [y, ẏ, ÿ],

with A_n, b_n of the nominal model (the paper's ω_hm, ξ_hm are ω_hn, ξ_hn).
The integral switching function (Eq. (9))

    s(t) = c [x_e(t) − x_e(0)] − c (A_n − b_n k) ∫₀ᵗ x_e dt,   x_e = x_d − x,

is zero at t = 0 whatever the initial state, so there is no reaching phase.
The control law (Eq. (10)) is ``u = k x_e + q sgn(s) + f ẋ_d``.  Along
solutions, ṡ = −c·b_n (q sgn(s) + d̃), so V = s²/2 decreases when
c·b_n > 0 and q > |d̃| (the paper states only the second condition), and on
the surface the error obeys ẋ_e = (A_n − b_n k) x_e (Eq. (18)).
"""
from __future__ import annotations

from typing import NamedTuple

import numpy as np
import scipy.integrate
import scipy.linalg
import control as ct

from .params import PAPER, PaperParams
from .plant import companion_matrices
from .reference import SineReference

__all__ = [
    "SWITCH_MODES", "nominal_state_matrices", "feedforward_gain", "closed_loop_matrix", "switching_function",
    "switch_value", "control_law", "Theorem1Check", "check_theorem1", "require_theorem1", "PAPER_LQR_Q",
    "lqr_gain", "place_gain", "sliding_error_response", "gsmc_ss", "CONTROLLER_INPUTS", "initial_control",
    "equal_pole_gain", "lqr_variant", "slow_pole", "fit_lqr_weights", "as_gain", "uses_k", "equal_pole_kick",
]

#: How sgn(s) of Eq. (10) is realised: the ideal relay, a boundary layer
#: sat(s/φ), or the equivalent control of ideal sliding (Eq. (17)).
SWITCH_MODES = ("sgn", "sat", "eq")

#: Input names shared by every controller block the simulator builds.
CONTROLLER_INPUTS = ["y", "ydot", "yddot", "yd", "yd1", "yd2", "yd3", "w", "s0"]


def nominal_state_matrices(params: PaperParams = PAPER) -> tuple[np.ndarray, np.ndarray]:
    """A_n (3×3) and b_n (3,) of Eq. (8) from the nominal (K_an, ω_hn, ξ_hn)."""
    return companion_matrices(*params.nominal)


def feedforward_gain(params: PaperParams = PAPER) -> np.ndarray:
    """f of Eq. (10): [1/K_an, 2ξ_hn/(K_an ω_hn), 1/(K_an ω_hn²)].

    It satisfies b_n f ẋ_d = ẋ_d − A_n x_d for any x_d = [y_d, ẏ_d, ÿ_d]
    (the identity behind Eqs. (13)-(14)).
    """
    K, w, xi = params.nominal
    return np.array([1.0 / K, 2.0 * xi / (K * w), 1.0 / (K * w**2)])


def closed_loop_matrix(params: PaperParams = PAPER, k=None) -> np.ndarray:
    """A_n − b_n k, the sliding-mode error dynamics of Eq. (18)."""
    A, b = nominal_state_matrices(params)
    k = np.asarray(params.k if k is None else k, float)
    return A - np.outer(b, k)


def switching_function(t, x_e, params: PaperParams = PAPER) -> np.ndarray:
    """Eq. (9) along a sampled error trajectory.

    Parameters
    ----------
    t : array_like, shape (N,)
        Times, s, starting at the initial time.
    x_e : array_like, shape (3, N)
        State error x_d − x at those times.

    Returns
    -------
    ndarray, shape (N,)
        s(t); the integral is the cumulative trapezoid, so s(t₀) = 0 exactly.

    Notes
    -----
    The trapezoid is only as good as the grid: with the paper's k the error
    dynamics have a mode near −18000 rad/s, which a grid coarser than ~10 µs
    does not resolve, and s computed here from such samples is then wrong
    even when the true s is zero.  The simulator integrates σ exactly instead
    (:attr:`ehdob_core.simulate.SimResult.s`).
    """
    t = np.asarray(t, float)
    x_e = np.asarray(x_e, float)
    if x_e.ndim != 2 or x_e.shape[0] != 3 or x_e.shape[1] != t.shape[0]:
        raise ValueError(f"x_e must have shape (3, len(t)) = (3, {t.shape[0]}), got {x_e.shape}")
    c = np.asarray(params.c)
    g = c @ closed_loop_matrix(params)
    integral = scipy.integrate.cumulative_trapezoid(g @ x_e, t, initial=0.0)
    return c @ (x_e - x_e[:, :1]) - integral


def switch_value(s, mode: str = "sgn", phi: float | None = None):
    """The discontinuous factor of Eq. (10): sgn(s), or sat(s/φ) in a boundary layer."""
    if mode == "sgn":
        return np.sign(s)
    if mode == "sat":
        if phi is None or not np.isfinite(phi) or phi <= 0:
            raise ValueError(f"phi (boundary-layer width) must be finite and > 0 for switch='sat', got {phi!r}")
        return np.clip(np.asarray(s) / phi, -1.0, 1.0)
    raise ValueError(f"switch must be 'sgn' or 'sat' here, got {mode!r}")


def control_law(x_e, s, xd_dot, params: PaperParams = PAPER, switch: str = "sgn", phi=None):
    """Eq. (10): u = k x_e + q·sgn(s) + f ẋ_d (sgn replaced by sat(s/φ) if asked).

    ``x_e`` and ``xd_dot`` have shape (3,) or (3, N); ``xd_dot = [ẏ_d, ÿ_d, y_d⁽³⁾]``.
    """
    k = np.asarray(params.k)
    return k @ np.asarray(x_e) + params.q * switch_value(s, switch, phi) + feedforward_gain(params) @ np.asarray(xd_dot)


class Theorem1Check(NamedTuple):
    """Result of :func:`check_theorem1`."""

    ok: bool
    eigenvalues: np.ndarray      #: of A_n − b_n k
    hurwitz: bool                #: condition (1)
    cb: float                    #: c·b_n (must be > 0; the paper leaves it out)
    q_margin: float | None       #: q − |d̃|_max, if a bound on d̃ was given (condition (2))
    messages: tuple[str, ...]    #: one line per failed condition


def check_theorem1(params: PaperParams = PAPER, d_tilde_bound: float | None = None) -> Theorem1Check:
    """Check the conditions of Theorem 1 and say which fails.

    Conditions: (1) A_n − b_n k Hurwitz; c·b_n > 0 (needed for V̇ ≤ 0 in
    Eq. (15), implicit in the paper); (2) q > |d̃| if ``d_tilde_bound`` is given.
    """
    eig = np.linalg.eigvals(closed_loop_matrix(params))
    hurwitz = bool(np.all(eig.real < 0))
    _, b = nominal_state_matrices(params)
    cb = float(np.asarray(params.c) @ b)
    msgs = []
    if not hurwitz:
        bad = ", ".join(f"{e:.4g}" for e in eig if e.real >= 0)
        msgs.append(f"condition (1) fails: A_n − b_n k has eigenvalue(s) {bad} with real part ≥ 0 for k = {params.k}")
    if not cb > 0:
        msgs.append(f"c·b_n = {cb:.4g} ≤ 0: V̇ = −c·b_n|s|(q + d̃ sgn s) is not negative")
    margin = None
    if d_tilde_bound is not None:
        margin = params.q - float(d_tilde_bound)
        if not margin > 0:
            msgs.append(f"condition (2) fails: q = {params.q:g} ≤ |d̃| bound {d_tilde_bound:g}")
    return Theorem1Check(not msgs, eig, hurwitz, cb, margin, tuple(msgs))


def require_theorem1(params: PaperParams = PAPER) -> None:
    """Raise ValueError naming ``k`` (or ``c``) if Theorem 1's structural conditions fail."""
    chk = check_theorem1(params)
    if not chk.ok:
        raise ValueError("k / c violate Theorem 1: " + "; ".join(chk.messages))


#: Diagonal LQR weights (R = 1) that reproduce the paper's k to its printed digits (the GSMC chapter).
PAPER_LQR_Q = (0.1, 0.01, 0.01)


def lqr_gain(params: PaperParams = PAPER, Q=PAPER_LQR_Q, R: float = 1.0) -> np.ndarray:
    """LQR state-feedback gain of (A_n, b_n) from :func:`control.lqr`.

    Parameters
    ----------
    Q : sequence of 3 floats or (3, 3) array
        State weight (a sequence means a diagonal matrix); the default
        :data:`PAPER_LQR_Q` gives the paper's k.
    R : float
        Input weight.

    Raises
    ------
    ValueError
        For a non-finite or indefinite Q, R ≤ 0, or weights whose gain does
        not make A_n − b_n k Hurwitz (e.g. Q = 0, which leaves the integrator
        of Eq. (1) undetected).
    """
    try:
        Q = np.diag(np.asarray(Q, float)) if np.ndim(Q) == 1 else np.asarray(Q, float)
    except (TypeError, ValueError):
        raise ValueError(f"Q must be 3 weights or a 3×3 matrix of real numbers, got {Q!r}") from None
    if Q.shape != (3, 3):
        raise ValueError(f"Q must be 3 weights or a 3×3 matrix, got shape {Q.shape}")
    if not np.all(np.isfinite(Q)):
        raise ValueError(f"Q must be finite, got {Q.tolist()}")
    if not np.all(np.linalg.eigvalsh((Q + Q.T) / 2) >= -1e-12):
        raise ValueError("Q must be positive semidefinite")
    if isinstance(R, bool) or not np.isscalar(R) or not np.isfinite(R) or R <= 0:
        raise ValueError(f"R must be a finite number > 0, got {R!r}")
    A, b = nominal_state_matrices(params)
    K, _, _ = ct.lqr(A, b.reshape(3, 1), Q, np.array([[float(R)]]))
    k = np.asarray(K).ravel()
    if not np.all(np.linalg.eigvals(A - np.outer(b, k)).real < 0):
        raise ValueError(f"Q = {np.diag(Q).tolist()} gives a k that does not make A_n − b_n k Hurwitz: "
                         "weight the position error (Q[0, 0] > 0)")
    return k


def place_gain(params: PaperParams = PAPER, poles=(-10.0, -20.0, -30.0)) -> np.ndarray:
    """Gain k placing the eigenvalues of A_n − b_n k at ``poles`` (:func:`control.place`)."""
    poles = np.asarray(poles, complex)
    if poles.shape != (3,) or not np.all(np.isfinite(poles)):
        raise ValueError(f"poles must be 3 finite numbers, got {poles!r}")
    if np.any(poles.real >= 0):
        raise ValueError(f"poles must lie in the open left half plane, got {poles}")
    A, b = nominal_state_matrices(params)
    return np.asarray(ct.place(A, b.reshape(3, 1), poles)).ravel()


def sliding_error_response(t, x_e0, params: PaperParams = PAPER) -> np.ndarray:
    """x_e(t) = expm((A_n − b_n k) t) x_e(0): the ideal sliding motion of Eq. (18), shape (3, N)."""
    Acl = closed_loop_matrix(params)
    x_e0 = np.asarray(x_e0, float)
    t = np.atleast_1d(np.asarray(t, float))
    return (scipy.linalg.expm(Acl[None] * t[:, None, None]) @ x_e0).T   # batched expm


def gsmc_ss(params: PaperParams = PAPER) -> ct.StateSpace:
    """The GSMC of Eqs. (9)-(10) as a linear block with the switch value as an input.

    Inputs :data:`CONTROLLER_INPUTS` (measured state, reference and its three
    derivatives, the switch value ``w`` = sgn(s) or sat(s/φ), and the constant
    ``s0 = c·x_e(0)``); outputs ``u`` and ``s``; one state σ = c(A_n − b_n k)∫x_e.
    Then s = c x_e − σ − s0 (Eq. (9)) and u = k x_e + q w + f ẋ_d (Eq. (10)).
    """
    c, k, f = np.asarray(params.c), np.asarray(params.k), feedforward_gain(params)
    g = c @ closed_loop_matrix(params)
    B = np.concatenate([-g, g, [0.0, 0.0, 0.0]]).reshape(1, 9)
    C = np.array([[0.0], [-1.0]])
    D = np.zeros((2, 9))
    D[0, :3] = -k
    D[0, 3:6] = k
    D[0, 4:7] += f
    D[0, 7] = params.q
    D[1, :3] = -c
    D[1, 3:6] = c
    D[1, 8] = -1.0
    return ct.ss(np.zeros((1, 1)), B, C, D, inputs=CONTROLLER_INPUTS, outputs=["u", "s"],
                 states=["sigma"], name="gsmc")


def initial_control(params: PaperParams = PAPER, k=None) -> float:
    """u(0) of Eq. (10) on the paper's scenario: k x_e(0) + f ẋ_d(0), V.

    s(0) = 0 by construction (Eq. (9)), so sgn(s(0)) = 0, and the DOB starts
    at rest or in steady motion, d̂(0) = 0: this is also v(0) of DOB+GSMC.
    x_e(0) = x_d(0) − x(0) with the sine reference of ``params``.
    """
    R0 = SineReference(params.amplitude, params.frequency)(np.zeros(1))[:, 0]
    k = np.asarray(params.k if k is None else k, float)
    return float(k @ (R0[:3] - np.asarray(params.x0, float)) + feedforward_gain(params) @ R0[1:])


def equal_pole_gain(params: PaperParams = PAPER, omega0: float = 100.0) -> np.ndarray:
    """The k that puts the three sliding poles (Eq. (18)) at −ω₀: (s + ω₀)³, in closed form.

    The characteristic polynomial of A_n − b_n k is
    s³ + (2ξ_nω_n + K_nω_n²k₃)s² + ω_n²(1 + K_nk₂)s + K_nω_n²k₁, so
    k = [ω₀³, 3ω₀² − ω_n², 3ω₀ − 2ξ_nω_n]/(K_nω_n²).  (:func:`place_gain` needs
    distinct poles.)
    """
    if not (np.isfinite(omega0) and omega0 > 0):
        raise ValueError(f"omega0 must be finite and > 0 rad/s, got {omega0!r}")
    K, w, xi = params.nominal
    return np.array([omega0**3, 3 * omega0**2 - w**2, 3 * omega0 - 2 * xi * w]) / (K * w**2)


def lqr_variant(params: PaperParams = PAPER, q1: float = 0.1, q: float | None = None) -> PaperParams:
    """``params`` with the LQR gain k of Q = diag(q1, 0.01, 0.01), R = 1 (and the switching gain q).

    The paper's k is q1 = 0.1 (:data:`PAPER_LQR_Q`); a larger weight on the
    position error makes the sliding motion of Eq. (18) faster.

    Parameters
    ----------
    params : PaperParams
        The nominal model (A_n, b_n) the gain is designed on.
    q1 : float
        Weight on the position error, > 0.
    q : float, optional
        Switching gain, V (default: that of ``params``).
    """
    if not np.isfinite(q1) or q1 <= 0:
        raise ValueError(f"q1 must be finite and > 0, got {q1!r}")
    k_ = lqr_gain(params, Q=(q1, *PAPER_LQR_Q[1:]))
    return params.replace(k=tuple(float(v) for v in k_), q=float(params.q if q is None else q))


def slow_pole(params: PaperParams = PAPER, k=None) -> complex:
    """The slowest pole of the sliding motion A_n − b_n k (Eq. (18)): the eigenvalue of least |Re|."""
    eig = np.linalg.eigvals(closed_loop_matrix(params, k))
    return complex(eig[np.argmin(np.abs(eig.real))])


def fit_lqr_weights(k, params: PaperParams = PAPER, q1: float = 0.1, start=(1e-3, 1e-3)) -> tuple[float, float]:
    """The weights (q2, q3) of Q = diag(q1, q2, q3), R = 1 whose LQR gain matches k₂ and k₃.

    Two equations in two unknowns, solved by :func:`scipy.optimize.least_squares`
    in log q (so the weights stay positive), to tolerances 1e-14.

    Parameters
    ----------
    k : sequence of 3 floats
        The gain to match (its k₁ fixes q1 = k₁² with R = 1; q1 is given).
    params : PaperParams
        The nominal model the gain was designed on.
    q1 : float
        The weight on the position error, > 0.
    start : (float, float)
        Initial (q2, q3), > 0.
    """
    import scipy.optimize

    k = np.asarray(k, float)
    if k.shape != (3,) or not np.all(np.isfinite(k)):
        raise ValueError(f"k must be 3 finite numbers, got {k!r}")
    if not np.isfinite(q1) or q1 <= 0 or np.any(np.asarray(start, float) <= 0):
        raise ValueError(f"q1 and start must be > 0, got q1={q1!r}, start={start!r}")

    def mismatch(log_q23):
        return lqr_gain(params, Q=(q1, *np.exp(log_q23)), R=1.0)[1:] - k[1:]

    fit = scipy.optimize.least_squares(mismatch, x0=np.log(start), xtol=1e-14, ftol=1e-14, gtol=1e-14)
    q2, q3 = np.exp(fit.x)
    return float(q2), float(q3)


def as_gain(k) -> tuple[float, float, float]:
    """A sliding gain k = [k1, k2, k3] of Eq. (10) as the tuple of floats ``PaperParams(k=...)`` stores."""
    k = tuple(float(x) for x in np.asarray(k, float).ravel())
    if len(k) != 3 or not all(np.isfinite(k)):
        raise ValueError(f"k must have three finite entries [k1, k2, k3], got {k!r}")
    return k


def uses_k(scheme: str) -> bool:
    """True for the schemes whose outer controller is the GSMC (Eq. (10)): only they use the gain k."""
    from .schemes import get
    return get(scheme).outer == "gsmc"


def equal_pole_kick(params: PaperParams = PAPER, omega0: float = 100.0) -> float:
    """The kick v(0) = u(0) of Eq. (10) (s(0) = 0, d̂(0) = 0) with three sliding poles at −ω₀.

    :func:`initial_control` with k = :func:`equal_pole_gain` (ω₀).
    """
    return initial_control(params, equal_pole_gain(params, omega0))
