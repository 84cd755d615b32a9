"""Self-check questions of the book: one number per question, computed here.

Each chapter page shows a few questions whose answer is a number (a time
constant, a pole, a critical sample time, an RMS error ...).  The reader types
an answer and the page -- no kernel, no network -- says whether it lies within
the stated tolerance of the expected value.  This module is the one registry
of those questions: the Sphinx directive ``{selfcheck} <id>``
(``book/_ext/ehdob_selfcheck.py``) looks a question up here and writes its
expected value and tolerance, computed *at build time* by ``ehdob_core``, into
the page; nothing is typed.

The check itself is deliberately trivial so that the page's JavaScript
(``book/_ext/static/ehdob-selfcheck.js``) can mirror :func:`parse_answer` and
:func:`judge` line by line (``tests/test_selfcheck.py`` runs both on the same
inputs):

* an answer is a decimal number, optionally signed, with an optional
  exponent (``1.2e-3``); surrounding spaces are ignored, a comma is read as
  the decimal point and the Unicode minus sign as ``-``; anything else is
  "not a number";
* it is right when ``|answer - expected| <= tolerance``, where the
  (absolute) tolerance is the question's absolute tolerance or its relative
  tolerance times ``|expected|``; otherwise it is "too low" or "too high".

Examples
--------
>>> from ehdob_core import selfcheck
>>> q = selfcheck.get("ch03-lqr-q1")
>>> selfcheck.judge(q.expected, q.expected, q.tolerance)
'right'
>>> selfcheck.parse_answer(" −1,5e2 ")
-150.0
"""
from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass, field
from typing import Callable

import numpy as np

# QUESTIONS itself is left out of __all__: the API reference would print the whole dict.
__all__ = ["Question", "get", "ids", "by_chapter", "parse_answer", "judge", "check",
           "format_number", "ANSWER_PATTERN", "TRIMMED", "PRIMER_EXAMPLE"]

#: What counts as a number (the whole trimmed text must match; ASCII digits only), mirrored
#: verbatim in ``book/_ext/static/ehdob-selfcheck.js``.
ANSWER_PATTERN = r"[+-]?(?:[0-9]+(?:\.[0-9]*)?|\.[0-9]+)(?:[eE][+-]?[0-9]+)?"
#: Characters trimmed at both ends of an answer (JavaScript's ``trim`` knows more; this set is explicit).
TRIMMED = " \t\n\r\f\v\u00a0\u202f"
_ANSWER = re.compile(ANSWER_PATTERN)


def parse_answer(text: str) -> float | None:
    """The number a reader typed, or ``None`` if it is not one (see the module docstring)."""
    if not isinstance(text, str):
        raise TypeError(f"text must be a str, got {type(text).__name__}")
    s = text.strip(TRIMMED).replace("\u2212", "-").replace(",", ".")
    if not _ANSWER.fullmatch(s):
        return None
    value = float(s)
    return value if math.isfinite(value) else None


def judge(answer: float | None, expected: float, tolerance: float) -> str:
    """``"invalid"`` (no number), ``"right"``, ``"too low"`` or ``"too high"``."""
    if answer is None:
        return "invalid"
    if abs(answer - expected) <= tolerance:
        return "right"
    return "too low" if answer < expected else "too high"


def format_number(value: float, digits: int = 3) -> str:
    """``value`` with ``digits`` significant digits, plain (no exponent) between 1e-4 and 1e6."""
    if value == 0 or not math.isfinite(value):
        return f"{value:g}"
    mag = math.floor(math.log10(abs(value)))
    if -4 <= mag < 6:
        decimals = max(digits - 1 - mag, 0)
        return f"{value:.{decimals}f}"
    return f"{value:.{digits - 1}e}"


@dataclass(frozen=True)
class Question:
    """One self-check question.

    Parameters
    ----------
    id : str
        Key of the question (``chNN-...`` or ``primer-...``), used by the directive.
    chapter : str
        ``"01"`` ... ``"10"`` or ``"primer"``.
    prompt : str
        The question, MyST Markdown (``$...$`` maths allowed).
    unit : str
        Unit of the answer, shown next to the input (``"1"``: dimensionless).
    compute : callable
        ``compute() -> float``: the expected value, from ``ehdob_core``.
    rel_tol, abs_tol : float
        Exactly one: the tolerance relative to ``|expected|`` or absolute (in ``unit``).
    hint : str
        Shown on request (MyST Markdown).
    answer : str
        Optional worked answer (MyST Markdown); ``{value}`` is replaced by the
        expected value with ``digits`` significant digits.
    digits : int
        Significant digits of the value in the worked answer.
    why_tolerance : str
        Why this tolerance (for the maintainers; not shown).
    """

    id: str
    chapter: str
    prompt: str
    unit: str
    compute: Callable[[], float] = field(repr=False)
    hint: str
    rel_tol: float | None = None
    abs_tol: float | None = None
    answer: str = ""
    digits: int = 3
    why_tolerance: str = ""

    def __post_init__(self):
        if (self.rel_tol is None) == (self.abs_tol is None):
            raise ValueError(f"question {self.id!r}: give exactly one of rel_tol and abs_tol")
        tol = self.rel_tol if self.rel_tol is not None else self.abs_tol
        if not (isinstance(tol, (int, float)) and math.isfinite(tol) and tol > 0):
            raise ValueError(f"question {self.id!r}: the tolerance must be a finite number > 0, got {tol!r}")
        if not re.fullmatch(r"(?:ch\d\d|primer)-[a-z0-9-]+", self.id):
            raise ValueError(f"question id must look like 'ch03-name' or 'primer-name', got {self.id!r}")

    @property
    def expected(self) -> float:
        """The expected value (computed once per process)."""
        return _expected(self.id)

    @property
    def tolerance(self) -> float:
        """Absolute tolerance, in ``unit``."""
        if self.abs_tol is not None:
            return float(self.abs_tol)
        return float(self.rel_tol) * abs(self.expected)

    def tolerance_text(self) -> str:
        """How the page states the tolerance, e.g. ``"±2 %"`` or ``"±0.05 deg"``.

        A relative tolerance is stated as a percentage only: its absolute size
        (2 % of the expected value) would give the answer away.
        """
        if self.rel_tol is not None:
            return f"±{100 * self.rel_tol:g} %"
        unit = "" if self.unit in ("", "1") else f" {self.unit}"
        return f"±{format_number(self.tolerance, 2)}{unit}"

    def answer_text(self) -> str:
        return self.answer.replace("{value}", format_number(self.expected, self.digits))

    def check(self, text: str) -> str:
        """Judge a typed answer exactly as the page does."""
        return judge(parse_answer(text), self.expected, self.tolerance)


@functools.lru_cache(maxsize=None)
def _expected(qid: str) -> float:
    value = float(QUESTIONS[qid].compute())
    if not math.isfinite(value):
        raise ValueError(f"question {qid!r}: the computed expected value is not finite ({value!r})")
    return value


def check(qid: str, text: str) -> str:
    """Judge ``text`` as an answer to question ``qid``."""
    return get(qid).check(text)


# ----------------------------------------------------------------------------- the computations
def _paper():
    from .params import PAPER

    return PAPER


#: The plant chapter prints the paper's numbers; its self-checks ask about other ones (K_a, M_f0 below).
CHECK_K_A = 20.0        # deg/(s V), instead of the paper's 18.5
CHECK_M_F0 = 1.2        # N m, instead of the paper's 3
#: The DOB chapter prints the small-gain number at the paper's tau; its self-check asks at 40 ms.
CHECK_TAU_SMALL_GAIN = 0.04
#: The GSMC chapter prints the slow pair of the paper's k; its self-check halves k3 ...
CHECK_K3_FACTOR = 0.5
#: ... and asks for the LQR weight q1 of another k1 (V/deg).
CHECK_K1 = 0.5


def _model_error_dc_percent() -> float:
    P = _paper()
    return 100.0 * (CHECK_K_A / P.K_an - 1.0)


def _friction_drift_speed() -> float:
    P = _paper()
    return P.K_a * CHECK_M_F0 / P.K_t


def _q_bandwidth() -> float:
    import control as ct
    from .dob import q_filter

    return float(ct.bandwidth(q_filter(_paper().tau)))


def _small_gain(**changes) -> float:
    from .dob import small_gain_margin

    return small_gain_margin(_paper().replace(**changes) if changes else _paper())


def _half_k3():
    """The paper's parameters with k3 halved (the GSMC, going-digital and measuring chapters print the paper's k)."""
    P = _paper()
    return P.replace(k=(P.k[0], P.k[1], CHECK_K3_FACTOR * P.k[2]))


def _slow_time_constant() -> float:
    from .gsmc import closed_loop_matrix

    eig = np.linalg.eigvals(closed_loop_matrix(_half_k3()))
    return float(-1.0 / eig[np.argmin(np.abs(eig.real))].real)


def _lqr_q1() -> float:
    return CHECK_K1 ** 2


#: The self-check of the results chapter asks about a tau the chapter does not print (its tables give the
#: paper's tau): 5 ms.
RMS_CHECK_TAU = 5e-3


def _rms_pid_dob() -> float:
    from .simulate import simulate

    return float(simulate("pid+dob", 2.0, params=_paper().replace(tau=RMS_CHECK_TAU)).rms(0.0, 2.0))


def _critical_sample_time_ms() -> float:
    from .simulate import critical_sample_time

    return 1e3 * critical_sample_time("dob+gsmc", _half_k3())


#: The robustness chapter prints the eigenvalue at half the paper's omega_h; its self-check asks about 40 rad/s.
UNSTABLE_CHECK_OMEGA_H = 40.0


def _unstable_pole_low_omega_h() -> float:
    from .simulate import closed_loop_poles

    lam = closed_loop_poles("pid+dob", _paper().replace(omega_h=UNSTABLE_CHECK_OMEGA_H))
    return float(lam.real.max())


def _triple_pole_k1(w0: float = 100.0) -> float:
    import control as ct
    from .gsmc import nominal_state_matrices

    A, b = nominal_state_matrices(_paper())
    # control.acker accepts a repeated pole (control.place does not)
    return float(np.asarray(ct.acker(A, b.reshape(3, 1), [-w0] * 3)).ravel()[0])


#: The chattering chapter prints the width phi_tau for T_phi = tau; its self-check asks for T_phi = 1 ms.
LAYER_CHECK_T = 1e-3


def _phi_for_layer_time_constant() -> float:
    from .gsmc import check_theorem1

    P = _paper()
    return check_theorem1(P).cb * P.q * LAYER_CHECK_T


def _omega_f_limit_gsmc() -> float:
    from scipy.optimize import brentq
    from .simulate import closed_loop_poles

    def max_re(log_w):
        lam = closed_loop_poles("gsmc", _half_k3(), measurement="differentiator", omega_f=float(10 ** log_w))
        return float(lam.real.max())

    # the measuring chapter: unstable at 100 rad/s, stable at 1e5 rad/s, one crossing in between
    return float(10 ** brentq(max_re, 2.0, 5.0, xtol=1e-9))


#: The primer's plant and relay (chapter "sliding-mode primer", ehdob_core.primer): ẋ₁ = x₂,
#: ẋ₂ = u + d, |d| ≤ D, s = c x₁ + x₂; its c, q, D, from another of its starting points.
PRIMER_EXAMPLE = {"x1": -1.5, "x2": -2.0, "c": 1.0, "q": 1.0, "D": 0.5}


def _primer_reaching_time() -> float:
    from . import primer

    e = PRIMER_EXAMPLE
    return primer.reaching_time_bound(primer.switching_value(e["x1"], e["x2"], e["c"]), e["q"], e["D"])


# ----------------------------------------------------------------------------- the registry
_LIST = [
    Question(
        "ch01-model-error-dc", "01",
        prompt=r"The nominal model $G_n$ of Eq. (6) and the actual plant $G_p$ of Eq. (1) differ. Suppose the "
               r"actual valve gain were $K_a$ = 20 deg/(s·V) instead of the paper's 18.5, all else as in the paper. "
               r"What is the model error at low frequency, $\Delta(0) = G_p(0)/G_n(0) - 1$ "
               r"(both have the integrator; compare $sG_p$ and $sG_n$ at $s = 0$), in per cent?",
        unit="%", compute=_model_error_dc_percent, rel_tol=0.02,
        hint=r"$\lim_{s\to0} sG(s) = K$ for $G = K/(s(s^2/\omega^2 + 2\xi s/\omega + 1))$: only the gains matter.",
        answer=r"$\Delta(0) = K_a/K_{an} - 1$ = {value} %.",
        why_tolerance="2 %: a reader rounding K_a/K_an to three digits is inside",
    ),
    Question(
        "ch01-friction-drift", "01",
        prompt=r"Without any controller, a constant Coulomb friction torque $M_{f0}$ acts on the plant as the "
               r"input disturbance $d = -M_{f0}/K_t$. For a lighter friction, $M_{f0}$ = 1.2 N·m (the paper's: 3 N·m), "
               r"how fast (the magnitude of the steady speed) does the angle drift, in deg/s?",
        unit="deg/s", compute=_friction_drift_speed, rel_tol=0.02,
        hint=r"A constant input $u$ makes Eq. (1) turn at the speed $K_a u$ (the velocity gain).",
        answer=r"$K_a M_{f0}/K_t$ = {value} deg/s (in magnitude; against the motion).",
        why_tolerance="2 %: three-digit arithmetic",
    ),
    Question(
        "ch02-q-bandwidth", "02",
        prompt=r"What is the bandwidth of the paper's Q-filter, Eq. (7), with $\tau$ = 0.015 s: the lowest "
               r"frequency at which $|Q(j\omega)|$ falls 3 dB below its DC gain, in rad/s?",
        unit="rad/s", compute=_q_bandwidth, rel_tol=0.03,
        hint=r"$|Q|$ depends on $\tau\omega$ only. Solve $|Q(j\omega)| = 10^{-3/20}$ for the smallest $\omega$, or call "
             r"`control.bandwidth(dob.q_filter(PAPER.tau))`.",
        answer=r"{value} rad/s. (The zero at $-1/(4\tau)$ lifts $|Q|$ above 1 before it rolls off.)",
        why_tolerance="3 %: read off a Bode plot to about a tenth of a decade's grid",
    ),
    Question(
        "ch02-small-gain", "02",
        prompt=r"Evaluate the small-gain number of the DOB's inner loop, $\|Q\Delta\|_\infty$, "
               r"for the paper's plant with a slower Q-filter, $\tau$ = 40 ms. (It must be below 1 for robust stability.)",
        unit="1", compute=lambda: _small_gain(tau=CHECK_TAU_SMALL_GAIN), rel_tol=0.02,
        hint=r"Evaluate $|Q(j\omega)\,(G_p(j\omega)/G_n(j\omega) - 1)|$ on a dense logarithmic grid "
             r"around $\omega_h$ and take the maximum (`dob.small_gain_margin`).",
        answer=r"$\|Q\Delta\|_\infty$ = {value}, far below 1.",
        why_tolerance="2 %: a coarse frequency grid misses the peak by less",
    ),
    Question(
        "ch03-slow-time-constant", "03",
        prompt=r"The sliding motion obeys $\dot{\mathbf x}_e = (\mathbf A_n - \mathbf b_n\mathbf k)\mathbf x_e$, "
               r"Eq. (18). Halve the paper's $k_3$ (keep $k_1$, $k_2$): what is the time constant "
               r"$-1/\mathrm{Re}\,\lambda$ of the slowest eigenvalue, in s?",
        unit="s", compute=_slow_time_constant, rel_tol=0.02,
        hint=r"Build $\mathbf A_n - \mathbf b_n\mathbf k$ (`gsmc.closed_loop_matrix`), take the eigenvalues, "
             r"and use the pair closest to the imaginary axis.",
        answer=r"{value} s: the paper's slow pair (damping ratio 0.78) splits into two real poles, the slower "
               r"one a little faster than the pair's 0.72 s; the very fast real pole halves.",
        why_tolerance="2 %: three-digit eigenvalues",
    ),
    Question(
        "ch03-lqr-q1", "03",
        prompt=r"With $R = 1$ the Riccati equation gives $k_1 = \sqrt{q_1}$. Which weight $q_1$ gives "
               r"$k_1$ = 0.5 V/deg (the paper's: 0.3162)?",
        unit="1", compute=_lqr_q1, rel_tol=0.01,
        hint=r"Square $k_1$.",
        answer=r"$q_1 = k_1^2$ = {value} (the paper's $k_1$ = 0.3162 comes from the round weight 0.1).",
        why_tolerance="1 %: k1 is printed to four digits",
        digits=4,
    ),
    Question(
        "ch04-rms-pid-dob", "04",
        prompt=r"Simulate the paper's scenario (Sec. 4) with PID + DOB for 2 s, but with a faster Q-filter, "
               r"$\tau$ = 5 ms instead of the paper's 15 ms: what is the RMS of the tracking error "
               r"$e = y_d - y$ over $0 \le t \le 2$ s, in deg?",
        unit="deg", compute=_rms_pid_dob, rel_tol=0.03,
        hint=r"`eh.simulate(\"pid+dob\", 2.0, params=PAPER.replace(tau=0.005)).rms(0, 2)`; by hand: "
             r"$\sqrt{\frac1N\sum e_i^2}$ over the samples.",
        answer=r"{value} deg, a little more than with the paper's $\tau$ (the chapter's table): a faster "
               r"Q-filter does not by itself mean a smaller tracking error.",
        why_tolerance="3 %: another integrator or sampling of e gives the same to well below 1 %",
    ),
    Question(
        "ch05-small-gain-mismatch", "05",
        prompt=r"Suppose the actual hydraulic frequency is $\omega_h$ = 50 rad/s instead of 95 rad/s, all else as in "
               r"the paper. What is $\|Q\Delta\|_\infty$ at the paper's $\tau$? Is the inner loop still "
               r"guaranteed to be stable?",
        unit="1", compute=lambda: _small_gain(omega_h=50.0), rel_tol=0.02,
        hint=r"As in the DOB chapter, with `PAPER.replace(omega_h=50.0)`; compare the result with 1.",
        answer=r"{value} > 1: the small-gain test no longer guarantees the inner loop's stability at this $\tau$.",
        why_tolerance="2 %: grid resolution",
    ),
    Question(
        "ch06-critical-sample-time", "06",
        prompt=r"Halve the paper's $k_3$ (keep $k_1$, $k_2$). What is then the critical sample time $T_c$ of "
               r"the digital DOB + GSMC loop (zero-order hold), the longest $T_s$ with a spectral radius below 1, "
               r"in ms?",
        unit="ms", compute=_critical_sample_time_ms, rel_tol=0.02,
        hint=r"The fast pole sets it: bisect on the spectral radius of the sampled loop "
             r"(`eh.critical_sample_time(\"dob+gsmc\", p)` with `p = PAPER.replace(k=...)`), or estimate it "
             r"from $T_c \approx 2/(K_a\omega_h^2 k_3)$.",
        answer=r"$T_c$ = {value} ms, about twice the paper's: $T_c$ scales like $1/k_3$.",
        why_tolerance="2 %: the bisection tolerance is 1e-4; a reader's estimate from the fast pole is not accepted",
    ),
    Question(
        "ch07-unstable-pole", "07",
        prompt=r"Lower the actual hydraulic frequency to $\omega_h$ = 40 rad/s (the paper's: 95 rad/s). The "
               r"PID + DOB loop is unstable: what is the largest real part of its closed-loop eigenvalues, in 1/s?",
        unit="1/s", compute=_unstable_pole_low_omega_h, rel_tol=0.02,
        hint=r"`eh.closed_loop_poles(\"pid+dob\", PAPER.replace(omega_h=40.0))`, or the roots of "
             r"$1 + CG_p + Q\Delta = 0$.",
        answer=r"{value} 1/s > 0: unstable, although the PID alone is stable on this plant.",
        why_tolerance="2 %: three-digit root",
    ),
    Question(
        "ch08-triple-pole-k1", "08",
        prompt=r"Place all three eigenvalues of $\mathbf A_n - \mathbf b_n\mathbf k$ at $-100$ rad/s. "
               r"What is $k_1$?",
        unit="V/deg", compute=_triple_pole_k1, rel_tol=0.01,
        hint=r"Match $\det(s\mathbf I - \mathbf A_n + \mathbf b_n\mathbf k)$ with $(s + \omega_0)^3$; "
             r"the constant term gives $K_{an}\omega_{hn}^2 k_1 = \omega_0^3$.",
        answer=r"$k_1 = \omega_0^3/(K_{an}\omega_{hn}^2)$ = {value} V/deg.",
        why_tolerance="1 %: exact formula",
    ),
    Question(
        "ch09-phi-equal-tau", "09",
        prompt=r"Inside the boundary layer, $s$ obeys a first-order lag with time constant "
               r"$T_\varphi = \varphi/(\mathbf c\mathbf b_n q)$. For which width $\varphi$ is $T_\varphi$ "
               r"= 1 ms (paper's $\mathbf c$ and $q$), in deg (the unit of $s$)?",
        unit="deg", compute=_phi_for_layer_time_constant, rel_tol=0.02,
        hint=r"$\mathbf c\mathbf b_n$ is the product of the switching-function weights with the input "
             r"column of Eq. (8); then $\varphi = \mathbf c\mathbf b_n q\,T_\varphi$.",
        answer=r"$\varphi = \mathbf c\mathbf b_n q\,T_\varphi$ = {value} deg.",
        why_tolerance="2 %: arithmetic",
    ),
    Question(
        "ch10-omega-f-limit", "10",
        prompt=r"The GSMC gets $\dot y$ and $\ddot y$ from the state-variable filter "
               r"$F(s) = \omega_f^3/(s + \omega_f)^3$. With the paper's $k_3$ halved (keep $k_1$, $k_2$), above "
               r"which bandwidth $\omega_f^*$ is the loop (switching frozen, no DOB) stable, in rad/s?",
        unit="rad/s", compute=_omega_f_limit_gsmc, rel_tol=0.03,
        hint=r"Bisect on the sign of the largest real part of the closed-loop eigenvalues "
             r"(`eh.closed_loop_poles(\"gsmc\", measurement=\"differentiator\", omega_f=...)`) between "
             r"100 and $10^5$ rad/s; the rule $\omega_f^* \approx \frac98\omega_c$ lands within 2 %.",
        answer=r"$\omega_f^*$ = {value} rad/s: a smaller $k_3$ means a slower fast pole, which a slower filter "
               r"can follow.",
        why_tolerance="3 %: the 9/8 rule of thumb of the chapter is accepted",
    ),
    Question(
        "primer-reaching-time", "primer",
        prompt=(r"The primer's double integrator $\dot x_1 = x_2$, $\dot x_2 = u + d$ with $|d| \le D$ = {D:g} "
                r"and its relay on the switching line $s = c x_1 + x_2$, $c$ = {c:g}, $q$ = {q:g}, which makes "
                r"$\dot s = -q\,\mathrm{{sgn}}(s) + d$, starts at $x(0)$ = ({x1:g}, {x2:g}). "
                r"What is the longest possible reaching time (worst disturbance), in s?").format(**PRIMER_EXAMPLE),
        unit="s", compute=_primer_reaching_time, rel_tol=0.02,
        hint=r"$|s|$ shrinks at least at the rate $q - D$; first compute $s(0)$.",
        answer=r"$t_r \le |s(0)|/(q - D)$ = {value} s, reached exactly when $d = D\,\mathrm{sgn}(s)$.",
        why_tolerance="2 %: exact formula",
    ),
]

#: id -> :class:`Question`, in book order.
QUESTIONS: dict[str, Question] = {}
for _q in _LIST:
    if _q.id in QUESTIONS:
        raise ValueError(f"duplicate self-check id {_q.id!r}")
    QUESTIONS[_q.id] = _q
del _q


def get(qid: str) -> Question:
    """The question ``qid``; ``KeyError`` naming the known ids otherwise."""
    if not isinstance(qid, str):
        raise TypeError(f"qid must be a str, got {type(qid).__name__}")
    try:
        return QUESTIONS[qid]
    except KeyError:
        import difflib

        near = difflib.get_close_matches(qid, QUESTIONS, n=1)
        hint = f" (did you mean {near[0]!r}?)" if near else ""
        raise KeyError(f"unknown self-check question {qid!r}{hint}; known: {', '.join(QUESTIONS)}") from None


def ids() -> list[str]:
    """Every question id, in book order."""
    return list(QUESTIONS)


def by_chapter() -> dict[str, list[str]]:
    """``{chapter: [ids]}`` in book order."""
    out: dict[str, list[str]] = {}
    for q in QUESTIONS.values():
        out.setdefault(q.chapter, []).append(q.id)
    return out
