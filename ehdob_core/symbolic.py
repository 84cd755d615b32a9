"""Symbolic derivations of the paper's equations (sympy).

Every claim of Zheng's Sections 3.1-3.2 that can be checked by algebra is
*derived* here from its premises, next to the expression the paper prints, so
that the notebooks can display both and the tests can assert
``simplify(derived - paper) == 0``:

* the DOB closed loop of Fig. 1 and its transfer functions, Eqs. (3)-(5);
* the binomial Q-filter of Eq. (7), its relative degree, properness of
  ``Q·G_n⁻¹`` and the order of the zero of ``1 − Q`` at ``s = 0``;
* the tracking-error system, Eqs. (13)-(14);
* the switching function (9), its value at ``t = 0`` and its derivative (12);
* the Lyapunov step, Eq. (15), the equivalent control (17) and the sliding
  dynamics (18) with their characteristic polynomial.

The functions are short and return sympy objects (or NamedTuples of them).
The shared symbols are module attributes (``s``, ``tau``, ``K_an``, ...), so
a caller can substitute numbers into any returned expression.

Sign convention
---------------
The switching function's value ``s`` appears only through ``sgn(s)`` and
``|s|``.  Instead of ``sympy.sign`` (whose products such as
``s·sign(s)`` simplify to ``Piecewise`` expressions that ``simplify`` does not
reliably reduce) we write ``s = sgn_s·abs_s`` with a plain symbol
``sgn_s ∈ {−1, +1}`` and a positive symbol ``abs_s = |s|``.  The only fact
about ``sgn_s`` used anywhere is ``sgn_s² = 1``, applied explicitly by
:func:`reduce_sign` (remainder modulo ``sgn_s² − 1``).  The case ``s = 0`` is
excluded, as in the paper's proof, where ``sgn(0)`` plays no role
(``V̇ = 0`` there).
"""
from __future__ import annotations

from typing import NamedTuple

import sympy as sp

__all__ = [
    # symbols
    "s", "t", "tau", "K_an", "omega_hn", "xi_hn",
    "G_p", "G_n", "Q", "u", "d", "v", "y", "d_hat",
    "c", "k", "q", "d_tilde", "d_tilde_1", "u_1", "sgn_s", "abs_s", "x_e", "y_d",
    # Section 3.1
    "DOBTransferFunctions", "dob_loop_transfer_functions",
    "hydraulic_transfer_function", "nominal_model",
    "binomial_q_filter", "q_filter_paper",
    "relative_degree", "q_times_gn_inverse_is_proper", "high_frequency_gain",
    "order_of_zero_at_origin", "residual_disturbance_final_value",
    # Section 3.2
    "nominal_state_space", "feedforward_gain", "desired_state",
    "ErrorSystem", "error_system",
    "switching_function", "switching_function_at_zero",
    "SwitchingDerivative", "switching_function_derivative",
    "reduce_sign", "LyapunovStep", "lyapunov_step",
    "EquivalentControl", "equivalent_control",
    "sliding_characteristic_polynomial",
]

# ---------------------------------------------------------------------------
# Symbols
# ---------------------------------------------------------------------------
#: Laplace variable.
s = sp.Symbol("s")
#: Time.
t = sp.Symbol("t", real=True)
#: Q-filter time constant, Eq. (7).
tau = sp.Symbol("tau", positive=True)
#: Nominal gain, natural frequency and damping ratio, Eq. (6) (the paper's
#: ω_hm, ξ_hm in Eqs. (8), (10) are these).
K_an, omega_hn, xi_hn = sp.symbols("K_an omega_hn xi_hn", positive=True)

#: Blocks of Fig. 1: actual plant, nominal model, Q-filter (SISO, so they
#: commute and plain symbols suffice).
G_p, G_n, Q = sp.symbols("G_p G_n Q")
#: Signals of Fig. 1: controller output u, equivalent disturbance d, plant
#: input v (Eq. (19)), output y and disturbance estimate d̂.
u, d, v, y = sp.symbols("u d v y")
d_hat = sp.Symbol(r"\hat{d}")

#: Switching-function weights (Eq. (9)) and feedback gain (Eq. (10)), rows.
c = sp.Matrix([sp.symbols("c1:4", real=True)]).reshape(1, 3)
k = sp.Matrix([sp.symbols("k1:4", real=True)]).reshape(1, 3)
#: Switching gain, Eq. (10).
q = sp.Symbol("q", real=True)
#: Disturbance left over by the DOB, d̃ = d − d̂, Eq. (8).
d_tilde = sp.Symbol(r"\tilde{d}", real=True)
#: Transformed input and disturbance of the error system, Eq. (14); the
#: paper's Eqs. (15)-(17) are written in them (d̃_1 = −d̃).
u_1 = sp.Symbol("u_1", real=True)
d_tilde_1 = sp.Symbol(r"\tilde{d}_1", real=True)
#: sgn(s) and |s| of the switching function (see "Sign convention" above).
sgn_s = sp.Symbol(r"\operatorname{sgn}(s)", real=True)
abs_s = sp.Symbol("|s|", positive=True)
#: Tracking error x_e = x_d − x at time t, Eq. (9), as a column of symbols.
x_e = sp.Matrix(sp.symbols("e1:4", real=True))
#: Desired output y_d(t), an arbitrary (three times differentiable) function.
y_d = sp.Function("y_d", real=True)(t)


# ---------------------------------------------------------------------------
# Section 3.1: disturbance observer
# ---------------------------------------------------------------------------
class DOBTransferFunctions(NamedTuple):
    """Transfer functions of the DOB loop, Fig. 1 and Eqs. (3)-(5)."""

    G_UY: sp.Expr
    """∂y/∂u solved from the loop equations."""
    G_DY: sp.Expr
    """∂y/∂d solved from the loop equations."""
    G_UY_paper: sp.Expr
    """Eq. (4) as printed."""
    G_DY_paper: sp.Expr
    """Eq. (5) as printed."""
    d_hat: sp.Expr
    """The estimate d̂ in terms of u and d."""
    Q_to_1: tuple
    """(G_UY, G_DY) at Q = 1 (inside the filter bandwidth): (G_n, 0)."""
    Q_to_0: tuple
    """(G_UY, G_DY) at Q = 0 (outside the bandwidth): (G_p, G_p)."""


def dob_loop_transfer_functions() -> DOBTransferFunctions:
    """Solve the DOB block diagram (Fig. 1) for y and d̂.

    The loop equations of Fig. 1 are

    * plant with input disturbance: ``y = G_p (v + d)``;
    * observer: ``d̂ = Q (G_n⁻¹ y − v)``;
    * compensation, Eq. (19): ``v = u − d̂``.

    They are solved with :func:`sympy.solve` for ``(y, v, d̂)``; by
    superposition, Eq. (3), ``G_UY = ∂y/∂u`` and ``G_DY = ∂y/∂d``.

    Returns
    -------
    DOBTransferFunctions
        Derived and printed (Eqs. (4)-(5)) transfer functions, the estimate
        ``d̂`` and the limits ``Q → 1`` and ``Q → 0``.  The limits are
        substitutions: the expressions are rational in ``Q`` and their common
        denominator equals ``G_n`` (``G_p``) at ``Q = 0`` (``Q = 1``), so it
        does not vanish there.
    """
    loop = [
        sp.Eq(y, G_p * (v + d)),
        sp.Eq(d_hat, Q * (y / G_n - v)),
        sp.Eq(v, u - d_hat),
    ]
    sol = sp.solve(loop, [y, v, d_hat], dict=True)[0]
    y_sol = sp.expand(sol[y])
    G_UY = sp.simplify(sp.diff(y_sol, u))
    G_DY = sp.simplify(sp.diff(y_sol, d))
    den = G_n + (G_p - G_n) * Q
    return DOBTransferFunctions(
        G_UY=G_UY,
        G_DY=G_DY,
        G_UY_paper=G_p * G_n / den,
        G_DY_paper=G_p * G_n * (1 - Q) / den,
        d_hat=sp.simplify(sol[d_hat]),
        Q_to_1=(sp.simplify(G_UY.subs(Q, 1)), sp.simplify(G_DY.subs(Q, 1))),
        Q_to_0=(sp.simplify(G_UY.subs(Q, 0)), sp.simplify(G_DY.subs(Q, 0))),
    )


def hydraulic_transfer_function(gain, omega, xi) -> sp.Expr:
    """Valve-controlled cylinder model ``K/(s(s²/ω² + 2ξs/ω + 1))``.

    This is Eq. (1) for the actual plant ``(K_a, ω_h, ξ_h)`` and Eq. (6) for
    the nominal model ``(K_an, ω_hn, ξ_hn)``.

    Parameters
    ----------
    gain, omega, xi : sympy expression or number
        Velocity gain, hydraulic natural frequency and damping ratio.

    Returns
    -------
    sympy.Expr
        Rational function of :data:`s`, written as in the paper.
    """
    return gain / (s * (s**2 / omega**2 + 2 * xi / omega * s + 1))


def nominal_model() -> sp.Expr:
    """Nominal model ``G_n(s)`` of Eq. (6) in the symbols ``K_an, ω_hn, ξ_hn``."""
    return hydraulic_transfer_function(K_an, omega_hn, xi_hn)


def binomial_q_filter(time_constant=tau, order: int = 4, rel_degree: int = 3) -> sp.Expr:
    """Binomial low-pass Q-filter with unit DC gain, generalising Eq. (7).

    ``Q(s) = N(s) / (τs + 1)^order`` where ``N`` is the binomial expansion of
    ``(τs + 1)^order`` truncated after degree ``order − rel_degree``::

        N(s) = Σ_{i=0}^{order−rel_degree} C(order, i) (τs)^i .

    Then ``Q`` has relative degree ``rel_degree``, ``Q(0) = 1``, and
    ``1 − Q`` has a zero of multiplicity ``order − rel_degree + 1`` at
    ``s = 0`` (its numerator is the rest of the expansion).  The defaults give
    Eq. (7), ``Q = (4τs + 1)/(τs + 1)⁴``.

    Parameters
    ----------
    time_constant : sympy expression or number, optional
        ``τ > 0``; defaults to the symbol :data:`tau`.
    order : int, optional
        Denominator degree (default 4).
    rel_degree : int, optional
        Relative degree, ``1 ≤ rel_degree ≤ order`` (default 3).

    Returns
    -------
    sympy.Expr
        ``Q(s)`` with the denominator kept as a power of ``(τs + 1)``.

    Raises
    ------
    ValueError
        If ``rel_degree`` is outside ``[1, order]``.
    """
    order, rel_degree = int(order), int(rel_degree)
    if not 1 <= rel_degree <= order:
        raise ValueError(f"need 1 <= rel_degree <= order, got rel_degree={rel_degree}, order={order}")
    ts = time_constant * s
    numerator = sum(sp.binomial(order, i) * ts**i for i in range(order - rel_degree + 1))
    return numerator / (ts + 1) ** order


def q_filter_paper() -> sp.Expr:
    """Eq. (7) exactly as printed: ``(4τs + 1)/(τ⁴s⁴ + 4τ³s³ + 6τ²s² + 4τs + 1)``."""
    return (4 * tau * s + 1) / (tau**4 * s**4 + 4 * tau**3 * s**3 + 6 * tau**2 * s**2 + 4 * tau * s + 1)


def _numerator_denominator(expr, var) -> tuple[sp.Poly, sp.Poly]:
    """Coprime numerator and denominator of a rational function, as polynomials in ``var``."""
    num, den = sp.fraction(sp.cancel(sp.together(expr)))
    num, den = sp.Poly(num, var), sp.Poly(den, var)
    if num.is_zero:
        raise ValueError("the zero function has no relative degree or zero order")
    return num, den


def relative_degree(expr, var=s) -> int:
    """Relative degree ``deg(den) − deg(num)`` of a rational function.

    Parameters
    ----------
    expr : sympy.Expr
        Nonzero rational function of ``var`` (coefficients may be symbols).
    var : sympy.Symbol, optional
        The variable, default the Laplace variable :data:`s`.

    Returns
    -------
    int
        Positive for strictly proper, 0 for biproper, negative for improper
        functions: Eq. (6) has 3, its inverse −3, Eq. (7) has 3.
    """
    num, den = _numerator_denominator(expr, var)
    return den.degree() - num.degree()


def q_times_gn_inverse_is_proper(Q_filter=None, model=None) -> bool:
    """Whether ``Q(s)·G_n⁻¹(s)`` is proper (the paper's "regular"), Sec. 3.1.

    ``rel.deg(Q·G_n⁻¹) = rel.deg(Q) − rel.deg(G_n)``, so the product is proper
    iff ``rel.deg(Q) ≥ rel.deg(G_n)`` (= 3 for Eq. (6)).  The paper says
    "not smaller than that of ``G_n⁻¹``", which read literally (``G_n⁻¹`` has
    relative degree −3) would allow any proper ``Q``; the condition that makes
    the observer realisable compares with ``G_n``.

    Parameters
    ----------
    Q_filter : sympy.Expr, optional
        Q-filter; default Eq. (7), :func:`binomial_q_filter`.
    model : sympy.Expr, optional
        Nominal model; default Eq. (6), :func:`nominal_model`.

    Returns
    -------
    bool
    """
    Q_filter = binomial_q_filter() if Q_filter is None else Q_filter
    model = nominal_model() if model is None else model
    return relative_degree(Q_filter / model) >= 0


def high_frequency_gain(expr, var=s) -> sp.Expr:
    """``lim_{s→∞} expr`` of a rational function, from its leading coefficients.

    For Eq. (7) times the inverse of Eq. (6) this is ``4/(K_an ω_hn² τ³)``:
    the observer amplifies measurement noise at high frequency by this factor.

    Parameters
    ----------
    expr : sympy.Expr
        Nonzero rational function of ``var``.
    var : sympy.Symbol, optional
        Default :data:`s`.

    Returns
    -------
    sympy.Expr
        0 if strictly proper, the ratio of leading coefficients if biproper,
        ``sympy.zoo`` (complex infinity) if improper.
    """
    num, den = _numerator_denominator(expr, var)
    rel = den.degree() - num.degree()
    if rel > 0:
        return sp.S.Zero
    if rel < 0:
        return sp.zoo
    return sp.simplify(num.LC() / den.LC())


def order_of_zero_at_origin(expr, var=s) -> int:
    """Multiplicity of ``s = 0`` as a zero of a rational function.

    Negative values are the order of a pole.  For ``1 − Q`` with ``Q`` of
    Eq. (7) it is 2, because
    ``1 − Q = τ²s²(τ²s² + 4τs + 6)/(τs + 1)⁴``.  ``expr`` and ``var`` as in
    :func:`high_frequency_gain`; returns an int.
    """
    num, den = _numerator_denominator(expr, var)
    lowest_power = [min(monom[0] for monom in poly.monoms()) for poly in (num, den)]
    return lowest_power[0] - lowest_power[1]


def residual_disturbance_final_value(Q_filter, power: int) -> sp.Expr:
    """Steady state of ``d̃ = (1 − Q) d`` for the polynomial disturbance ``d = tᵖ``.

    When ``G_p = G_n`` the loop of Fig. 1 gives ``d̂ = Q d`` (see
    :func:`dob_loop_transfer_functions`), so the disturbance left to the GSMC
    is ``d̃ = (1 − Q) d``.  With ``D(s) = p!/s^{p+1}`` the final-value theorem
    gives ``lim_{s→0} s (1 − Q(s)) D(s)``: zero for ``p`` below the order of
    the zero of ``1 − Q`` at the origin (steps and ramps for Eq. (7)),
    ``12τ²`` for ``p = 2`` with Eq. (7), infinite beyond.

    Parameters
    ----------
    Q_filter : sympy.Expr
        Stable Q-filter with ``Q(0) = 1``.
    power : int
        ``p ≥ 0``.

    Returns
    -------
    sympy.Expr
    """
    D = sp.factorial(power) / s ** (power + 1)
    return sp.limit(sp.cancel(s * (1 - Q_filter) * D), s, 0)


# ---------------------------------------------------------------------------
# Section 3.2: global sliding mode controller
# ---------------------------------------------------------------------------
def nominal_state_space() -> tuple[sp.Matrix, sp.Matrix]:
    """``(A_n, b_n)`` of Eq. (8), state ``x = [y, ẏ, ÿ]ᵀ``.

    The paper's ``ω_hm, ξ_hm`` are read as the nominal ``ω_hn, ξ_hn`` of
    Eq. (6), whose controllable realisation this is.
    """
    A_n = sp.Matrix([[0, 1, 0], [0, 0, 1], [0, -omega_hn**2, -2 * xi_hn * omega_hn]])
    b_n = sp.Matrix([0, 0, K_an * omega_hn**2])
    return A_n, b_n


def feedforward_gain() -> sp.Matrix:
    """Row ``f = [1/K_an, 2ξ_hn/(K_an ω_hn), 1/(K_an ω_hn²)]`` of Eq. (10)."""
    return sp.Matrix([[1 / K_an, 2 * xi_hn / (K_an * omega_hn), 1 / (K_an * omega_hn**2)]])


def desired_state() -> tuple[sp.Matrix, sp.Matrix]:
    """``(x_d, ẋ_d)`` with ``x_d = [y_d, ẏ_d, ÿ_d]ᵀ`` for an arbitrary ``y_d(t)``, Eq. (9)."""
    x_d = sp.Matrix([y_d, y_d.diff(t), y_d.diff(t, 2)])
    return x_d, x_d.diff(t)


def _error_derivative(control) -> sp.Matrix:
    """``ẋ_e = ẋ_d − ẋ`` with ``ẋ`` from the plant (8), ``x = x_d − x_e``."""
    A_n, b_n = nominal_state_space()
    x_d, x_d_dot = desired_state()
    x = x_d - x_e
    return x_d_dot - A_n * x - b_n * (control + d_tilde)


def _control_law() -> sp.Expr:
    """Eq. (10): ``u = k x_e + q sgn(s) + f ẋ_d``."""
    _, x_d_dot = desired_state()
    return (k * x_e)[0] + q * sgn_s + (feedforward_gain() * x_d_dot)[0]


class ErrorSystem(NamedTuple):
    """Tracking-error system, Eqs. (13)-(14)."""

    x_e_dot: sp.Matrix
    """Derived ``ẋ_d − A_n x − b_n(u + d̃)`` with ``x = x_d − x_e``."""
    x_e_dot_paper: sp.Matrix
    """Eq. (13) ``A_n x_e + b_n(u_1 + d̃_1)`` with ``u_1, d̃_1`` of Eq. (14)."""
    u_1: sp.Expr
    """Eq. (14): ``−u + f ẋ_d``."""
    d_tilde_1: sp.Expr
    """Eq. (14): ``−d̃``."""
    residual: sp.Matrix
    """Simplified difference derived − paper (zero vector)."""
    feedforward_residual: sp.Matrix
    """``ẋ_d − A_n x_d − b_n f ẋ_d``, simplified (zero vector for any y_d)."""


def error_system() -> ErrorSystem:
    """Rewrite plant (8) in the error ``x_e = x_d − x``, Eqs. (13)-(14).

    The step rests on the identity ``ẋ_d − A_n x_d = b_n f ẋ_d``: ``x_d`` is
    a chain of derivatives, so only its last row differs, by
    ``y⃛_d + 2ξω ÿ_d + ω² ẏ_d = K ω² f ẋ_d``.  This is what makes ``f ẋ_d``
    in Eq. (10) the exact feedforward of the nominal model.

    Returns
    -------
    ErrorSystem
        Derived and printed forms and their (zero) residuals.
    """
    A_n, b_n = nominal_state_space()
    x_d, x_d_dot = desired_state()
    f = feedforward_gain()
    derived = _error_derivative(u)
    u1 = -u + (f * x_d_dot)[0]
    d1 = -d_tilde
    paper = A_n * x_e + b_n * (u1 + d1)
    return ErrorSystem(
        x_e_dot=derived,
        x_e_dot_paper=paper,
        u_1=u1,
        d_tilde_1=d1,
        residual=sp.simplify(derived - paper),
        feedforward_residual=sp.simplify(x_d_dot - A_n * x_d - b_n * f * x_d_dot),
    )


def _error_signal() -> sp.Matrix:
    """``x_e(t)`` as a column of undefined functions of time (for Eq. (9))."""
    return sp.Matrix([sp.Function(f"e{i}", real=True)(t) for i in (1, 2, 3)])


def switching_function() -> sp.Expr:
    """Integral switching function of Eq. (9) at time ``t``.

    ``s(t) = c[x_e(t) − x_e(0)] − c(A_n − b_n k) ∫₀ᵗ x_e(ϑ) dϑ`` with
    ``x_e(t)`` undefined functions ``e1(t), e2(t), e3(t)`` and symbolic
    ``c = [c1, c2, c3]``, ``k = [k1, k2, k3]``.  (Eq. (9) prints
    ``c = [c1 > 0, 1]``, two entries for a three-state system; Sec. 4 uses
    three, ``c = [2, 1, 1]``.)

    Returns
    -------
    sympy.Expr
        Contains unevaluated :class:`sympy.Integral` objects.
    """
    A_n, b_n = nominal_state_space()
    vartheta = sp.Symbol("vartheta", real=True)     # the book's ϑ (the paper writes τ, the Q-filter's constant)
    e = _error_signal()
    integral = e.subs(t, vartheta).applyfunc(lambda ei: sp.Integral(ei, (vartheta, 0, t)))
    return (c * (e - e.subs(t, 0)) - c * (A_n - b_n * k) * integral)[0]


def switching_function_at_zero() -> sp.Expr:
    """``s(0)`` from Eq. (9): identically 0, whatever ``x_e(0)``, ``c``, ``k``.

    Both terms vanish, ``x_e(0) − x_e(0)`` and an integral over ``[0, 0]``;
    this is the "global" property (no reaching phase) claimed after Eq. (9).
    """
    return sp.simplify(switching_function().subs(t, 0).doit())


class SwitchingDerivative(NamedTuple):
    """Time derivative of Eq. (9) against Eq. (12)."""

    derived: sp.Expr
    """``d s(t)/dt`` computed by sympy (Leibniz rule) from Eq. (9)."""
    paper: sp.Expr
    """Eq. (12)'s bracket ``c ẋ_e − c(A_n − b_n k) x_e``."""
    residual: sp.Expr
    """``simplify(derived − paper)`` (zero)."""


def switching_function_derivative() -> SwitchingDerivative:
    """Differentiate Eq. (9) in time and compare with the bracket of Eq. (12)."""
    A_n, b_n = nominal_state_space()
    e = _error_signal()
    derived = sp.diff(switching_function(), t).doit()
    paper = (c * e.diff(t) - c * (A_n - b_n * k) * e)[0]
    return SwitchingDerivative(derived, paper, sp.simplify(derived - paper))


def reduce_sign(expr) -> sp.Expr:
    """Apply ``sgn_s² = 1``: remainder of ``expr`` modulo ``sgn_s² − 1``.

    ``expr`` must be polynomial in :data:`sgn_s`; the result is affine in it.
    """
    return sp.rem(sp.expand(expr), sgn_s**2 - 1, sgn_s)


class LyapunovStep(NamedTuple):
    """The reaching argument, Eqs. (11)-(15), under the control law (10)."""

    s_dot: sp.Expr
    """``ṡ`` from Eq. (12) with ``ẋ_e`` from plant (8) and ``u`` from (10)."""
    s_dot_claimed: sp.Expr
    """``−c b_n (q sgn(s) + d̃)``."""
    c_b_n: sp.Expr
    """``c b_n = c3 K_an ω_hn²``; Theorem 1 needs it positive (unstated)."""
    V_dot: sp.Expr
    """``V̇ = s ṡ`` with ``s = sgn_s·|s|`` and ``sgn_s² = 1`` applied."""
    V_dot_claimed: sp.Expr
    """``−c b_n |s| (q + d̃ sgn(s))``."""
    V_dot_paper: sp.Expr
    """Eq. (15) as printed, ``−c b_n |s| [q − d̃_1 sgn(s)]``, in :data:`d_tilde_1`
    (substitute ``d̃_1 = −d̃``, Eq. (14), to compare)."""


def lyapunov_step() -> LyapunovStep:
    """Derive ``ṡ`` and ``V̇`` of Eqs. (11)-(15) under the control law (10).

    ``ṡ`` is :func:`switching_function_derivative` with the derivatives of
    ``x_e`` taken from the plant (8) (through :func:`error_system`'s
    derivation) and ``u = k x_e + q sgn(s) + f ẋ_d``.  The feedforward and
    the state terms cancel, leaving ``ṡ = −c b_n (q sgn(s) + d̃)``, so

        ``V̇ = s ṡ = −c b_n |s| (q + d̃ sgn(s))``,

    which is negative for ``s ≠ 0`` iff ``c b_n (q + d̃ sgn(s)) > 0`` for the
    actual sign of ``s``; for both signs this needs ``c b_n > 0`` (i.e.
    ``c3 > 0``, missing from Theorem 1) together with ``q > |d̃|`` (condition
    (2)).

    Returns
    -------
    LyapunovStep
    """
    e = _error_signal()
    to_symbols = dict(zip(e.diff(t), _error_derivative(_control_law())))
    to_symbols.update(zip(e, x_e))
    s_dot = sp.expand(switching_function_derivative().derived.xreplace(to_symbols))
    _, b_n = nominal_state_space()
    cb = sp.expand((c * b_n)[0])
    s_value = sgn_s * abs_s
    return LyapunovStep(
        s_dot=s_dot,
        s_dot_claimed=-cb * (q * sgn_s + d_tilde),
        c_b_n=cb,
        V_dot=reduce_sign(s_value * s_dot),
        V_dot_claimed=-cb * abs_s * (q + d_tilde * sgn_s),
        V_dot_paper=-cb * abs_s * (q - d_tilde_1 * sgn_s),
    )


class EquivalentControl(NamedTuple):
    """Equivalent control and sliding motion, Eqs. (16)-(18)."""

    u_1eq: sp.Expr
    """``u_1`` solved from ``ṡ = 0``, Eq. (16)."""
    u_1eq_paper: sp.Expr
    """Eq. (17): ``−k x_e − d̃_1``."""
    x_e_dot: sp.Matrix
    """Eq. (13) with ``u_1 = u_1eq`` substituted."""
    x_e_dot_paper: sp.Matrix
    """Eq. (18): ``(A_n − b_n k) x_e``."""


def equivalent_control() -> EquivalentControl:
    """Solve Eq. (16) for the equivalent control and substitute it into (13).

    ``ṡ = c(A_n x_e + b_n u_1 + b_n d̃_1) − c(A_n − b_n k) x_e`` is affine in
    ``u_1`` with coefficient ``c b_n``; :func:`sympy.solve` divides by it, so
    the result assumes ``c b_n ≠ 0``, the same condition the reaching step
    needs in its strict form ``c b_n > 0``.  Everything is in the symbols
    :data:`u_1` and :data:`d_tilde_1` of Eq. (14), as in the paper.

    Returns
    -------
    EquivalentControl
    """
    A_n, b_n = nominal_state_space()
    s_dot = (c * (A_n * x_e + b_n * u_1 + b_n * d_tilde_1) - c * (A_n - b_n * k) * x_e)[0]
    (u1_eq,) = sp.solve(sp.Eq(s_dot, 0), u_1)
    return EquivalentControl(
        u_1eq=sp.expand(u1_eq),
        u_1eq_paper=(-k * x_e)[0] - d_tilde_1,
        x_e_dot=sp.expand(A_n * x_e + b_n * (u1_eq + d_tilde_1)),
        x_e_dot_paper=(A_n - b_n * k) * x_e,
    )


def sliding_characteristic_polynomial(var=s) -> sp.Expr:
    """``det(var·I − (A_n − b_n k))``, the characteristic polynomial of Eq. (18).

    Expanded and collected in ``var``; it equals
    ``var³ + (2ξω + Kω²k3) var² + (ω² + Kω²k2) var + Kω²k1``
    (``K, ω, ξ`` nominal), so ``k`` assigns all three poles and condition (1)
    of Theorem 1 is the Hurwitz test of these coefficients.
    """
    A_n, b_n = nominal_state_space()
    M = A_n - b_n * k
    return sp.collect(sp.expand((var * sp.eye(3) - M).det()), var)
