"""The disturbance observer, Eqs. (3)-(7).

Figure 1 of the paper (lost, rebuilt in the book): the plant input is
``v + d``; the observer forms

    d̂ = Q(s) [ G_n⁻¹(s) y − v ],     v = u − d̂   (Eq. (19)),

so that, by superposition, ``y = G_UY u + G_DY d`` (Eqs. (3)-(5)).  ``G_n⁻¹``
alone is improper; only the product ``Q G_n⁻¹`` is ever realised, which is
proper exactly when the relative degree of Q is at least that of G_n (three):
the paper's "relative degree of Q not smaller than that of G_n⁻¹" must be read
this way (G_n⁻¹ has relative degree −3).
"""
from __future__ import annotations

from dataclasses import dataclass
from math import comb

import numpy as np
import scipy.linalg
import scipy.signal
import control as ct

from .params import PAPER, PaperParams
from .plant import actual_plant_tf, nominal_plant_tf

__all__ = [
    "binomial_q_filter", "q_filter", "relative_degree", "is_proper", "q_gn_inverse", "high_frequency_gain",
    "check_q_properness", "loop_transfer_functions", "G_UY", "G_DY", "dob_ss", "dob_rest_state",
    "dob_steady_motion_state", "small_gain_margin", "tau_robust_range", "friction_residual",
    "inner_loop_poles", "friction_spikes", "disturbance_gains", "tau_stability_scan",
    "power_residuals", "q_peak", "InnerLoopScan", "inner_loop_scan", "disturbance_amplification",
    "omega_h_stability_scan",
]


def _check_tau(tau):
    if isinstance(tau, bool) or not np.isscalar(tau) or not np.isfinite(tau) or tau <= 0:
        raise ValueError(f"tau must be a finite number > 0 (Q-filter time constant, s), got {tau!r}")


def binomial_q_filter(tau: float, order: int = 4, rel_degree: int = 3) -> ct.TransferFunction:
    """Binomial Q-filter ``Q = Σ_{i≤order−rel_degree} C(order,i)(τs)^i / (τs+1)^order``.

    The numerator is the low-order part of the binomial expansion of the
    denominator, so ``1 − Q`` has a zero of multiplicity ``order − rel_degree + 1``
    at ``s = 0``.  Eq. (7) is ``order=4, rel_degree=3``: Q = (4τs+1)/(τs+1)⁴.

    Parameters
    ----------
    tau : float
        Time constant τ > 0, s.
    order : int
        Denominator degree n ≥ 1.
    rel_degree : int
        Relative degree r, 1 ≤ r ≤ n.
    """
    _check_tau(tau)
    if not isinstance(order, (int, np.integer)) or order < 1:
        raise ValueError(f"order must be an integer ≥ 1, got {order!r}")
    if not isinstance(rel_degree, (int, np.integer)) or not 1 <= rel_degree <= order:
        raise ValueError(f"rel_degree must be an integer with 1 ≤ rel_degree ≤ order={order}, got {rel_degree!r}")
    den = [comb(order, i) * tau**i for i in range(order, -1, -1)]
    num = [comb(order, i) * tau**i for i in range(order - rel_degree, -1, -1)]
    return ct.tf(num, den)


def q_filter(tau: float = PAPER.tau) -> ct.TransferFunction:
    """The paper's Q-filter, Eq. (7): (4τs + 1)/(τ⁴s⁴ + 4τ³s³ + 6τ²s² + 4τs + 1)."""
    return binomial_q_filter(tau, 4, 3)


def _siso_polys(G):
    num = np.trim_zeros(np.atleast_1d(np.squeeze(G.num[0][0])), "f")
    den = np.trim_zeros(np.atleast_1d(np.squeeze(G.den[0][0])), "f")
    return num, den


def relative_degree(G: ct.TransferFunction) -> int:
    """deg(den) − deg(num) of a SISO transfer function."""
    num, den = _siso_polys(G)
    return len(den) - len(num)


def is_proper(G: ct.TransferFunction) -> bool:
    """True if the SISO transfer function has relative degree ≥ 0."""
    return relative_degree(G) >= 0


def q_gn_inverse(Q: ct.TransferFunction, G_n: ct.TransferFunction) -> ct.TransferFunction:
    """The product ``Q G_n⁻¹`` formed as one transfer function (num_Q den_Gn / den_Q num_Gn)."""
    nq, dq = _siso_polys(Q)
    ng, dg = _siso_polys(G_n)
    return ct.tf(np.polymul(nq, dg), np.polymul(dq, ng))


def high_frequency_gain(G: ct.TransferFunction) -> float:
    """lim_{s→∞} G(s): the ratio of leading coefficients if biproper, 0 if strictly proper.

    Raises ValueError for an improper G (the limit is infinite).
    """
    num, den = _siso_polys(G)
    if len(num) > len(den):
        raise ValueError("G is improper: its high-frequency gain is infinite")
    return float(num[0] / den[0]) if len(num) == len(den) else 0.0


def check_q_properness(Q: ct.TransferFunction, G_n: ct.TransferFunction) -> None:
    """Raise ValueError unless ``Q G_n⁻¹`` is proper (relative degree of Q ≥ that of G_n).

    This is the correct reading of the paper's condition below Eq. (6).
    """
    rq, rg = relative_degree(Q), relative_degree(G_n)
    if rq < rg:
        raise ValueError(
            f"Q·G_n⁻¹ is improper: the relative degree of Q ({rq}) must be at least that of "
            f"G_n ({rg}) — the paper's 'not smaller than that of G_n⁻¹' means this"
        )


def _dob_blocks(G_p, G_n, Q):
    check_q_properness(Q, G_n)
    P = ct.ss(G_p, inputs="w", outputs="y", name="G_p")
    QGi = ct.ss(q_gn_inverse(Q, G_n), inputs="y", outputs="p", name="QGn_inv")
    Qs = ct.ss(Q, inputs="v", outputs="qv", name="Q")
    dhat = ct.summing_junction(["p", "-qv"], "d_hat", name="dhat_sum")
    vsum = ct.summing_junction(["u", "-d_hat"], "v", name="v_sum")
    wsum = ct.summing_junction(["v", "d"], "w", name="w_sum")
    return [P, QGi, Qs, dhat, vsum, wsum]


def loop_transfer_functions(G_p=None, G_n=None, Q=None, params: PaperParams = PAPER, as_tf: bool = False):
    """G_UY and G_DY of Eqs. (4)-(5), obtained by interconnecting Fig. 1's blocks.

    The loop is closed by :func:`control.interconnect` (no hand algebra).

    Parameters
    ----------
    G_p, G_n, Q : control.TransferFunction, optional
        Plant, nominal model and Q-filter; default those of ``params``.
    params : PaperParams
    as_tf : bool
        Return minimal transfer functions instead of the (numerically
        better conditioned) state-space systems.  The conversion cancels the
        pole-zero pairs the loop creates, to a relative tolerance.

    Returns
    -------
    (G_UY, G_DY) : tuple of control.StateSpace (or TransferFunction)
    """
    G_p = actual_plant_tf(params) if G_p is None else G_p
    G_n = nominal_plant_tf(params) if G_n is None else G_n
    Q = q_filter(params.tau) if Q is None else Q
    sys = ct.interconnect(_dob_blocks(G_p, G_n, Q), inplist=["u", "d"], outlist=["y"])
    g_uy, g_dy = sys[0, 0], sys[0, 1]
    if as_tf:
        # minreal on the transfer functions (state-space minreal needs slycot).
        return (ct.minreal(ct.tf(g_uy), tol=1e-6, verbose=False),
                ct.minreal(ct.tf(g_dy), tol=1e-6, verbose=False))
    return g_uy, g_dy


def G_UY(params: PaperParams = PAPER, **kw):
    """Eq. (4): from the outer control ``u`` to ``y`` with the DOB in the loop."""
    return loop_transfer_functions(params=params, **kw)[0]


def G_DY(params: PaperParams = PAPER, **kw):
    """Eq. (5): from the equivalent disturbance ``d`` to ``y`` with the DOB in the loop."""
    return loop_transfer_functions(params=params, **kw)[1]


def dob_ss(params: PaperParams = PAPER, Q: ct.TransferFunction | None = None) -> ct.StateSpace:
    """Minimal state-space realisation of ``d̂ = Q G_n⁻¹ y − Q v`` (inputs y, v; output d_hat).

    No derivative of ``y`` is ever taken: ``Q G_n⁻¹`` is proper and shares Q's
    denominator with ``Q``, so both channels are realised together with
    deg(den Q) states (the dual of scipy's single-input ``tf2ss``), then
    diagonally balanced.
    """
    Q = q_filter(params.tau) if Q is None else Q
    G_n = nominal_plant_tf(params)
    check_q_properness(Q, G_n)
    QGi = q_gn_inverse(Q, G_n)
    nq, dq = _siso_polys(Q)
    n1, d1 = _siso_polys(QGi)
    # Both channels share dq (d1 = dq·num(G_n), num(G_n) a constant for Eq. (6)).
    if len(d1) != len(dq):
        raise ValueError("dob_ss needs a nominal model with a constant numerator, as Eq. (6) has")
    scale = d1[0] / dq[0]
    n1 = n1 / scale
    n = len(dq)
    num = np.vstack([np.pad(n1, (n - len(n1), 0)), -np.pad(nq, (n - len(nq), 0))])
    A, B, C, D = scipy.signal.tf2ss(num, dq)     # one input, two outputs ...
    A, B, C, D = A.T, C.T, B.T, D.T              # ... its dual: two inputs, one output
    # Diagonal balancing: the companion form has entries up to 1/τ⁴ (≈ 2·10⁷ at the
    # paper's τ); scaling the states brings them near 1/τ, which keeps the matrix
    # exponentials of the simulator cheap and accurate.
    _, (scale, _) = scipy.linalg.matrix_balance(A, permute=False, separate=True)
    A, B, C = A * (1 / scale)[:, None] * scale[None, :], B / scale[:, None], C * scale[None, :]
    return ct.ss(A, B, C, D, inputs=["y", "v"], outputs=["d_hat"],
                 states=[f"q{i}" for i in range(A.shape[0])], name="dob")


def dob_rest_state(dob: ct.StateSpace, y0: float, v0: float = 0.0) -> np.ndarray:
    """Observer state at rest (ẋ = 0) for constant inputs y = y0, v = v0.

    With this start there is no spurious initial kick in d̂ (its value is then
    ``−Q(0)·v0 = −v0``, since ``Q G_n⁻¹`` has a zero at s = 0).
    """
    return -np.linalg.solve(dob.A, dob.B @ np.array([y0, v0]))


def dob_steady_motion_state(dob: ct.StateSpace, y0: float, ydot0: float, K_an: float) -> np.ndarray:
    """Observer state at t = 0 after steady motion y = y0 + ẏ0·t with the nominal input v = ẏ0/K_an.

    The filter states are then affine in t, x(t) = a + b t, with A b + B_y ẏ0 = 0
    and A a + B [y0, v0] = b; d̂(0) = 0 because the nominal model explains the
    motion exactly.  For ẏ0 = 0 this is :func:`dob_rest_state`.
    """
    v0 = ydot0 / K_an
    b = -np.linalg.solve(dob.A, dob.B[:, 0] * ydot0)
    return np.linalg.solve(dob.A, b - dob.B @ np.array([y0, v0]))


def small_gain_margin(params: PaperParams = PAPER, n_freq: int = 4000) -> float:
    """‖Q Δ‖∞ with Δ = (G_p − G_n)/G_n, evaluated on a dense log grid.

    The inner DOB loop is robustly stable against the multiplicative model
    error Δ if this is < 1 (small-gain theorem).  Δ = G_p/G_n − 1 is proper
    here (G_p, G_n have equal relative degree).
    """
    jw = 1j * np.logspace(-2, 6, n_freq)
    # the three frequency responses by Horner's scheme on the coefficients (what TransferFunction.__call__
    # computes, without its per-call overhead: this runs on every DOB simulation that asks for it)
    Qv, Gp, Gn = (np.polyval(num, jw) / np.polyval(den, jw)
                  for num, den in map(_siso_polys, (q_filter(params.tau), actual_plant_tf(params),
                                                    nominal_plant_tf(params))))
    return float(np.max(np.abs(Qv * (Gp - Gn) / Gn)))


def tau_robust_range(params: PaperParams = PAPER, taus=None) -> tuple[np.ndarray, np.ndarray]:
    """‖Q Δ‖∞ over a grid of τ (default 10⁻⁴…10⁻¹ s) for the small-gain test."""
    taus = np.logspace(-4, -1, 61) if taus is None else np.asarray(taus, float)
    return taus, np.array([small_gain_margin(params.replace(tau=float(t))) for t in taus])


def friction_residual(tau: float, t, params: PaperParams = PAPER) -> tuple[np.ndarray, np.ndarray]:
    """The Coulomb friction along the reference, d, and what the DOB leaves of it, d̃ = (1 − Q) d.

    d = −M_f0 sgn(ẏ_d)/K_t with ẏ_d ∝ cos 2πft (the paper's sine): a square
    wave.  1 − Q starts in steady state at t = 0, so d̃ shows the response to
    the jumps only: each passes at its full height 2M_f0/K_t (1 − Q(∞) = 1)
    and dies out on the time scale of τ with zero area (1 − Q has a double
    zero at s = 0).  ``t``: a time grid starting at 0, s.  Returns (d, d̃), V.
    """
    _check_tau(tau)
    t = np.asarray(t, float)
    one_minus_Q = ct.ss(1 - q_filter(tau))
    d = -params.M_f0 / params.K_t * np.sign(np.cos(2 * np.pi * params.frequency * t))
    x_ss = -np.linalg.solve(one_minus_Q.A, one_minus_Q.B[:, 0] * d[0])
    return d, np.asarray(ct.forced_response(one_minus_Q, t, d, X0=x_ss).outputs)


def inner_loop_poles(params: PaperParams = PAPER) -> tuple[np.ndarray, np.ndarray]:
    """Poles of Fig. 1's loop (:func:`loop_transfer_functions`) without the integrator, and the roots of 1 + QΔ.

    The block-by-block loop has the plant's integrator (s = 0, which G_n
    has too), the roots of the numerator of 1 + QΔ, Δ = G_p/G_n − 1, and the
    modes that realising Q and QG_n⁻¹ twice adds at −1/τ.  Returns (the
    loop's other eigenvalues, the roots of num(1 + QΔ)).
    """
    guy, _ = loop_transfer_functions(params=params)
    eig = np.linalg.eigvals(guy.A)
    i0 = int(np.argmin(np.abs(eig)))
    if abs(eig[i0]) > 1e-5:
        raise ValueError(f"expected the plant's integrator among the loop's poles, smallest |λ| = {abs(eig[i0]):.3g}")
    nq, dq = _siso_polys(q_filter(params.tau))
    quad = lambda w, xi: np.array([1 / w**2, 2 * xi / w, 1.0])      # noqa: E731  (s²/ω² + 2ξs/ω + 1)
    n_delta = np.polysub(params.K_a * quad(params.omega_hn, params.xi_hn), params.K_an * quad(params.omega_h, params.xi_h))
    d_delta = params.K_an * quad(params.omega_h, params.xi_h)
    return np.delete(eig, i0), np.roots(np.polyadd(np.polymul(dq, d_delta), np.polymul(nq, n_delta)))


def _check_taus(taus) -> np.ndarray:
    taus = np.atleast_1d(np.asarray(taus, float))
    if taus.ndim != 1 or taus.size == 0 or not np.all(np.isfinite(taus)) or np.any(taus <= 0):
        raise ValueError(f"taus must be a non-empty 1-D sequence of finite time constants > 0 (s), got {taus!r}")
    return taus


def friction_spikes(taus, t, params: PaperParams = PAPER) -> dict:
    """The residual d̃ = (1 − Q) d of the friction square wave for several τ, and its spike after a reversal.

    For each τ, :func:`friction_residual` on ``t``, measured over the half
    period that follows the first velocity reversal of the reference
    (t_rev = 1/(4f), up to t_rev + 1/(2f)).

    Parameters
    ----------
    taus : sequence of float
        Time constants of Eq. (7), s, > 0.
    t : array_like
        Time grid from 0, s (covering at least one reversal).
    params : PaperParams
        M_f0, K_t, the switching gain q and the reference frequency f.

    Returns
    -------
    dict
        ``{tau: dict(d, res, peak, above_q, area)}``: the square wave d and
        d̃ (V), the largest |d̃| after the reversal (V), the time from the
        reversal to the last sample with |d̃| > q (s), and the area of d̃
        over the half period (V·s).
    """
    taus = _check_taus(taus)
    t = np.asarray(t, float)
    t_rev = 0.25 / params.frequency
    after = (t > t_rev) & (t < t_rev + 0.5 / params.frequency)
    if not after.any():
        raise ValueError(f"t must cover the first reversal of the reference at t = {t_rev:g} s")
    out = {}
    for tau_ in taus:
        d_sq, d_res = friction_residual(float(tau_), t, params)
        big = np.where(after & (np.abs(d_res) > params.q))[0]
        out[float(tau_)] = dict(d=d_sq, res=d_res, peak=np.max(np.abs(d_res[after])),
                                above_q=t[big[-1]] - t_rev if big.size else 0.0,
                                area=np.trapezoid(d_res[after], t[after]))
    return out


def disturbance_gains(taus, omega, params: PaperParams = PAPER) -> dict:
    """|Q(jω)|, |1 − Q(jω)| and |G_DY(jω)| of Eqs. (5) and (7) for several τ.

    Parameters
    ----------
    taus : sequence of float
        Time constants of Eq. (7), s, > 0.
    omega : array_like
        Frequencies, rad/s.
    params : PaperParams
        The plant and nominal model (its τ is replaced by each of ``taus``).

    Returns
    -------
    dict
        ``{tau: dict(Q, one_minus_Q, G_DY)}``: magnitudes on ``omega``
        (1, 1, deg/V); ``G_DY`` from :func:`loop_transfer_functions`.
    """
    taus = _check_taus(taus)
    omega = np.asarray(omega, float)          # an array: control reads a 2-element list as limits
    out = {}
    for tau_ in taus:
        Qt = q_filter(float(tau_))
        _, gdy = loop_transfer_functions(params=params.replace(tau=float(tau_)))
        out[float(tau_)] = dict(Q=ct.frequency_response(Qt, omega).magnitude,
                                one_minus_Q=ct.frequency_response(1 - Qt, omega).magnitude,
                                G_DY=ct.frequency_response(gdy, omega).magnitude)
    return out


def tau_stability_scan(params: PaperParams = PAPER, taus=None) -> tuple[np.ndarray, np.ndarray]:
    """The τ of a grid where the small-gain test fails, and those where the inner loop is really unstable.

    The small-gain test (:func:`small_gain_margin` < 1) is sufficient only:
    every unstable τ fails it, not every failing τ is unstable.

    Parameters
    ----------
    params : PaperParams
        Plant and nominal model (τ is replaced by each grid value).
    taus : sequence of float, optional
        The grid, s (default 10⁻⁴…10⁻¹ s, 61 points, as :func:`tau_robust_range`).

    Returns
    -------
    (fails, unstable) : tuple of numpy.ndarray
        The τ with ‖QΔ‖∞ ≥ 1, and the τ whose inner loop
        (:func:`inner_loop_poles`) has a pole with positive real part.
    """
    taus = np.logspace(-4, -1, 61) if taus is None else _check_taus(taus)
    fails = taus[tau_robust_range(params, taus)[1] >= 1]
    return fails, taus[inner_loop_scan(params, taus).slowest > 0]


def power_residuals(tau: float, t, powers=(1, 2)) -> dict:
    """What the DOB leaves of a disturbance d = t^p: d̃ = (1 − Q) t^p by :func:`control.forced_response`.

    The disturbance-observer chapter, "The Q-filter and the disturbances it rejects", checks the
    final values:
    0 for a ramp (1 − Q has a double zero at s = 0), 12τ² for a parabola.

    Parameters
    ----------
    tau : float
        Time constant of Eq. (7), s, > 0.
    t : array_like
        Increasing time grid from 0, s.
    powers : sequence of int
        Exponents p ≥ 0.

    Returns
    -------
    dict
        ``{p: d̃(t)}``, from rest at t = 0.
    """
    _check_tau(tau)
    t = np.asarray(t, float)
    if t.ndim != 1 or t.size < 2 or not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0):
        raise ValueError("t must be a 1-D increasing grid of finite times (s), at least 2 points")
    bad = [p for p in powers if isinstance(p, bool) or not isinstance(p, (int, np.integer)) or p < 0]
    if bad or not len(powers):
        raise ValueError(f"powers must be a non-empty sequence of integers ≥ 0, got {tuple(powers)!r}")
    omQ = 1 - q_filter(tau)
    return {int(p): np.asarray(ct.forced_response(omQ, t, t**p).outputs) for p in powers}


def q_peak(order: int = 4, rel_degree: int = 3, x=None) -> tuple[float, float]:
    """‖Q‖∞ of a binomial Q-filter and where it peaks, as a function of x = τω (the same for every τ).

    The disturbance-observer chapter, "Robust stability of the inner loop", argues with it:
    |Q(jω)| depends on τω only, so ‖QΔ‖∞ ≤ ‖Q‖∞‖Δ‖∞ for every τ.  Eq. (7) is
    ``order=4, rel_degree=3`` (:func:`binomial_q_filter`).

    Parameters
    ----------
    order, rel_degree : int
        The filter's denominator degree and relative degree.
    x : array_like, optional
        The grid of τω (default 10⁻³…10³, 60001 points, logarithmic), > 0.

    Returns
    -------
    (Q_inf, x_pk) : tuple of float
        max |Q(jx/τ)| over the grid, and the x where it is reached.
    """
    x = np.logspace(-3, 3, 60001) if x is None else np.asarray(x, float)
    if x.ndim != 1 or x.size == 0 or not np.all(np.isfinite(x)) or np.any(x <= 0):
        raise ValueError("x must be a non-empty 1-D grid of finite values tau*omega > 0")
    mag = np.abs(np.squeeze(binomial_q_filter(1.0, order, rel_degree)(1j * x)))
    i = int(np.argmax(mag))
    return float(mag[i]), float(x[i])


@dataclass(frozen=True)
class InnerLoopScan:
    """The DOB's inner loop over a grid of τ, as :func:`inner_loop_scan` returns it.

    Attributes
    ----------
    taus : numpy.ndarray
        The grid, s.
    slowest : numpy.ndarray
        Per τ, the largest real part of the loop's poles other than the integrator (1/s).
    root_gap : numpy.ndarray
        Per τ, the largest distance of a root of num(1 + QΔ) to the nearest pole, relative to the root.
    """

    taus: np.ndarray
    slowest: np.ndarray
    root_gap: np.ndarray


def inner_loop_scan(params: PaperParams = PAPER, taus=None) -> InnerLoopScan:
    """:func:`inner_loop_poles` over a grid of τ (Fig. 2.4's slowest pole).

    The disturbance-observer chapter, "Robust stability of the inner loop": the
    slowest pole per τ and how close the roots of 1 + QΔ are to the loop's poles.
    ``params`` and the grid ``taus`` are those of :func:`tau_stability_scan`.
    """
    taus = np.logspace(-4, -1, 61) if taus is None else _check_taus(taus)
    slowest, gap = [], []
    for tau_ in taus:
        rest, roots = inner_loop_poles(params.replace(tau=float(tau_)))
        slowest.append(rest.real.max())
        gap.append(max(np.min(np.abs(rest - r_)) / abs(r_) for r_ in roots))
    return InnerLoopScan(taus=taus, slowest=np.array(slowest), root_gap=np.array(gap))


def disturbance_amplification(omega, params: PaperParams = PAPER) -> dict:
    """|G_DY/G_p| and |1 − Q| on a frequency grid: where the observer amplifies the disturbance.

    G_DY/G_p is the loop's disturbance response relative to the bare plant
    (Eq. (5) over Eq. (1)); it exceeds 1 where |1 − Q| does, above the filter band.

    Parameters
    ----------
    omega : array_like
        Frequencies, rad/s, finite and > 0.
    params : PaperParams
        Plant, nominal model and τ.

    Returns
    -------
    dict
        ``ratio`` (|G_DY/G_p|) and ``one_minus_Q`` (|1 − Q|) on ``omega``.
    """
    w = np.asarray(omega, float)
    if w.ndim != 1 or w.size == 0 or not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise ValueError("omega must be a non-empty 1-D array of finite frequencies > 0 (rad/s)")
    jw = 1j * w
    _, gdy = loop_transfer_functions(params=params)
    ratio = np.abs(np.squeeze(gdy(jw)) / np.squeeze(actual_plant_tf(params)(jw)))
    one_minus_Q = np.abs(1 - np.squeeze(q_filter(params.tau)(jw)))
    return dict(ratio=np.reshape(ratio, w.shape), one_minus_Q=np.reshape(one_minus_Q, w.shape))


def omega_h_stability_scan(omegas, taus=None, params: PaperParams = PAPER) -> dict:
    """:func:`tau_stability_scan` for several actual ω_h (the disturbance-observer chapter, exercise ex-02-2).

    Parameters
    ----------
    omegas : sequence of float
        Natural frequencies ω_h of the actual plant, rad/s, > 0.
    taus : sequence of float, optional
        The τ grid, s (default as :func:`tau_stability_scan`).
    params : PaperParams
        The plant (its ω_h replaced) with the paper's τ for ``paper_unstable``.

    Returns
    -------
    dict
        ``{omega_h: dict(fails, unstable, paper_unstable)}``: the τ failing the
        small-gain test, the τ whose inner loop is unstable, and whether the
        inner loop is unstable at ``params.tau``.
    """
    omegas = np.atleast_1d(np.asarray(omegas, float))
    if omegas.ndim != 1 or omegas.size == 0 or not np.all(np.isfinite(omegas)) or np.any(omegas <= 0):
        raise ValueError(f"omegas must be a non-empty 1-D sequence of finite frequencies > 0 (rad/s), got {omegas!r}")
    out = {}
    for wh in omegas:
        p_ = params.replace(omega_h=float(wh))
        fails, unstable = tau_stability_scan(p_, taus)
        paper_unstable = bool(inner_loop_poles(p_)[0].real.max() > 0)
        out[float(wh)] = dict(fails=fails, unstable=unstable, paper_unstable=paper_unstable)
    return out
