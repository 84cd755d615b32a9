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

import dataclasses
import functools
import importlib.resources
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


def _small_gain_at_check_tau() -> float:
    return _small_gain(tau=CHECK_TAU_SMALL_GAIN)


#: The mismatch question's actual hydraulic frequency, rad/s (the paper's: 95).
MISMATCH_CHECK_OMEGA_H = 50.0


def _small_gain_at_omega_h_50() -> float:
    return _small_gain(omega_h=MISMATCH_CHECK_OMEGA_H)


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
#: The questions' text (MyST Markdown), one TOML table per question in book order: data, beside this module.
QUESTIONS_FILE = "selfcheck_questions.toml"
#: Dicts a question's ``format`` may name: their entries fill the prompt's ``{name}`` fields.
_FORMATS = {"PRIMER_EXAMPLE": PRIMER_EXAMPLE}


def load_questions(text: str) -> dict[str, Question]:
    """``{id: Question}`` from the TOML text of :data:`QUESTIONS_FILE`, in its order.

    Each table gives the fields of :class:`Question`; ``compute`` names a
    function of this module (its expected value), ``format`` optionally a dict
    of :data:`_FORMATS`.  ``ValueError`` for an unknown field, function or
    format and for a repeated id.
    """
    try:
        import tomllib
    except ModuleNotFoundError:                       # Python 3.10
        import tomli as tomllib

    fields = {f.name for f in dataclasses.fields(Question)} | {"format"}
    out: dict[str, Question] = {}
    for entry in tomllib.loads(text).get("question", []):
        entry = dict(entry)
        qid = entry.get("id", "?")
        unknown = set(entry) - fields
        if unknown:
            raise ValueError(f"self-check question {qid!r}: unknown field(s) {sorted(unknown)}")
        name = entry.pop("compute", None)
        compute = globals().get(name) if isinstance(name, str) and name.startswith("_") else None
        if not callable(compute):
            raise ValueError(f"self-check question {qid!r}: compute must name a function of "
                             f"ehdob_core.selfcheck, got {name!r}")
        fmt = entry.pop("format", None)
        if fmt is not None:
            if fmt not in _FORMATS:
                raise ValueError(f"self-check question {qid!r}: unknown format {fmt!r}; known: {sorted(_FORMATS)}")
            entry["prompt"] = entry["prompt"].format(**_FORMATS[fmt])
        if qid in out:
            raise ValueError(f"duplicate self-check id {qid!r}")
        out[qid] = Question(compute=compute, **entry)
    return out


#: id -> :class:`Question`, in book order.
QUESTIONS: dict[str, Question] = load_questions(
    importlib.resources.files(__package__).joinpath(QUESTIONS_FILE).read_text(encoding="utf-8"))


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
