"""Self-check exercises: registry (ehdob_core.selfcheck), directive, page logic.

* every expected value against an independent computation (own formulas,
  own matrices, scipy/control -- not the registry's code path);
* the judging rule: the right answer is accepted, answers outside the
  tolerance are rejected as too low / too high, text is "invalid";
* the page's JavaScript (book/_ext/static/ehdob-selfcheck.js) gives the same
  verdicts as the Python rule on the same inputs (run with node);
* the built pages carry the values the registry computes, one self-check per
  chapter at least.  In headless chromium a wrong and a right answer are typed
  into every self-check of the book by tests/test_offline.py (pages opened as
  file://, no network), with :func:`type_wrong_and_right` below.
"""
from __future__ import annotations

import json
import math
import re
import shutil
import subprocess
from pathlib import Path

import control as ct
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm
from scipy.optimize import brentq, minimize_scalar

import browser_support as bs
from ehdob_core import selfcheck as S
from ehdob_core.params import PAPER

JS = bs.ROOT / "book" / "_ext" / "static" / "ehdob-selfcheck.js"
DEG2RAD = np.pi / 180


# ----------------------------------------------------------------------------- independent models
def _companion(K, w, xi):
    return np.array([[0, 1, 0], [0, 0, 1], [0, -w**2, -2 * xi * w]], float), np.array([0, 0, K * w**2], float)


def _actual_with_loads(p=PAPER):
    """Actual plant of Eq. (1) with the linear load torques folded in (d = -(K_p y + K_d y' + J y'')·π/180/K_t)."""
    A, b = _companion(*p.plant)
    lin = np.array([p.K_p, p.K_d, p.J]) * DEG2RAD / p.K_t
    return A - np.outer(b, lin), b


def _hyd(K, w, xi, s):
    return K / (s * (s**2 / w**2 + 2 * xi * s / w + 1))


def _Q(tau, s):
    return (4 * tau * s + 1) / (tau * s + 1) ** 4


def _hinf(f, lo=-2, hi=6):
    """max |f(jω)| over ω: dense grid, then a bounded refinement around the peak."""
    w = np.logspace(lo, hi, 20001)
    mag = np.abs(f(1j * w))
    i = int(np.argmax(mag))
    a, b = np.log10(w[max(i - 1, 0)]), np.log10(w[min(i + 1, w.size - 1)])
    res = minimize_scalar(lambda lw: -abs(f(1j * 10**lw)), bounds=(a, b), method="bounded",
                          options={"xatol": 1e-10})
    return max(mag[i], -res.fun)


def _small_gain(p):
    def f(s):
        return _Q(p.tau, s) * (_hyd(*p.plant, s) / _hyd(*p.nominal, s) - 1)
    return _hinf(f)


def _sampled_gsmc_radius(Ts, p=PAPER):
    A, b = _actual_with_loads(p)
    M = np.zeros((4, 4))
    M[:3, :3], M[:3, 3] = A * Ts, b * Ts
    E = expm(M)                                   # [[Φ, Γ], [0, 1]]
    Phi, Gam = E[:3, :3], E[:3, 3]
    return max(abs(np.linalg.eigvals(Phi - np.outer(Gam, np.array(p.k)))))


def _max_re_root_gsmc_filter(w_f, p=PAPER):
    A, b = _actual_with_loads(p)
    Dp = np.poly(A)                                # det(sI - A)
    Np = b[2]                                      # companion form: constant numerator
    k1, k2, k3 = p.k
    F = np.poly([-w_f] * 3)
    char = np.polyadd(np.polymul(Dp, F), Np * w_f**3 * np.array([k3, k2, k1]))
    return np.roots(char).real.max()


def _max_re_root_pid_dob(p):
    A, b = _actual_with_loads(p)
    Dp, Np = np.poly(A), b[2]
    Kn, wn, xin = p.nominal
    Dn, Nn = np.array([1 / wn**2, 2 * xin / wn, 1, 0]), Kn
    tau = p.tau
    Dq, Nq = np.poly([-1 / tau] * 4) * tau**4, np.array([4 * tau, 1])
    # s·Dp·Dq·Nn·(1 + C G_p + Q(G_p/G_n - 1)) with C = k_p + k_i/s + k_d s
    s_ = np.array([1, 0])
    term1 = Nn * np.polymul(s_, np.polymul(Dp, Dq))
    term2 = Nn * Np * np.polymul([p.k_d, p.k_p, p.k_i], Dq)
    term3 = np.polymul(np.polymul(s_, Nq), np.polysub(Np * Dn, Nn * Dp))
    char = np.polyadd(np.polyadd(term1, term2), term3)
    return np.roots(char).real.max()


def _rms_by_ivp(scheme, t_final=2.0, params=PAPER):
    from ivp_reference import ivp_simulate

    t = np.linspace(0.0, t_final, 20001)
    t_ivp, y = ivp_simulate(scheme, params, t)
    e = PAPER.amplitude * np.sin(2 * np.pi * PAPER.frequency * t_ivp) - y
    return float(np.sqrt(np.mean(e**2)))


def _primer_reaching_time_by_ivp():
    e = S.PRIMER_EXAMPLE
    c, q, D = e["c"], e["q"], e["D"]

    def rhs(t, z):
        x1, x2 = z
        s = c * x1 + x2
        u = -c * x2 - q * np.sign(s)              # the relay: ds/dt = -q sgn(s) + d
        return [x2, u + D * np.sign(s)]           # the worst disturbance pushes s away from 0

    hit = lambda t, z: c * z[0] + z[1]
    hit.terminal = True
    sol = solve_ivp(rhs, (0, 100), [e["x1"], e["x2"]], events=hit, rtol=1e-11, atol=1e-12, max_step=0.01)
    return float(sol.t_events[0][0])


def _q_bandwidth():
    tau = PAPER.tau
    f = lambda w: abs(_Q(tau, 1j * w)) - 10 ** (-3 / 20)      # 3 dB below the DC gain 1
    w = np.logspace(-1, 4, 5001)
    i = int(np.argmax(np.array([f(x) for x in w]) < 0))      # first grid point below -3 dB
    return brentq(f, w[i - 1], w[i], xtol=1e-12)


def _slow_time_constant():
    K, w, xi = PAPER.nominal
    k1, k2, k3 = PAPER.k
    k3 = S.CHECK_K3_FACTOR * k3
    r = np.roots([1, 2 * xi * w + K * w**2 * k3, w**2 + K * w**2 * k2, K * w**2 * k1])
    return -1 / r[np.argmin(np.abs(r.real))].real


def _lqr_k1_from(q1):
    A, b = _companion(*PAPER.nominal)
    K, _, _ = ct.lqr(A, b.reshape(3, 1), np.diag([q1, 0.01, 0.01]), [[1.0]])
    return float(np.asarray(K)[0, 0])


def _friction_drift_by_simulation():
    G = ct.tf([PAPER.K_a * PAPER.omega_h**2], [1, 2 * PAPER.xi_h * PAPER.omega_h, PAPER.omega_h**2, 0])
    t = np.linspace(0, 1.0, 20001)
    y = ct.forced_response(G, t, np.full_like(t, S.CHECK_M_F0 / PAPER.K_t)).outputs
    return float(np.gradient(y, t)[-1])


_HALF_K3 = PAPER.replace(k=(PAPER.k[0], PAPER.k[1], S.CHECK_K3_FACTOR * PAPER.k[2]))

INDEPENDENT = {
    "ch01-model-error-dc": lambda: 100 * (_hyd(S.CHECK_K_A, *PAPER.plant[1:], 1e-7j) / _hyd(*PAPER.nominal, 1e-7j)
                                           - 1).real,
    "ch01-friction-drift": _friction_drift_by_simulation,
    "ch02-q-bandwidth": _q_bandwidth,
    "ch02-small-gain": lambda: _small_gain(PAPER.replace(tau=S.CHECK_TAU_SMALL_GAIN)),
    "ch03-slow-time-constant": _slow_time_constant,
    "ch03-lqr-q1": None,     # checked the other way round below: the weight gives back the paper's k1
    "ch04-rms-pid-dob": lambda: _rms_by_ivp("pid+dob", params=PAPER.replace(tau=S.RMS_CHECK_TAU)),
    "ch05-small-gain-mismatch": lambda: _small_gain(PAPER.replace(omega_h=50.0)),
    "ch06-critical-sample-time": lambda: 1e3 * brentq(lambda T: _sampled_gsmc_radius(T, _HALF_K3) - 1, 1e-5, 1e-3,
                                                      xtol=1e-12),
    "ch07-unstable-pole": lambda: _max_re_root_pid_dob(PAPER.replace(omega_h=S.UNSTABLE_CHECK_OMEGA_H)),
    "ch08-triple-pole-k1": lambda: 100.0**3 / (PAPER.K_an * PAPER.omega_hn**2),
    "ch09-phi-equal-tau": lambda: PAPER.c[2] * PAPER.K_an * PAPER.omega_hn**2 * PAPER.q * S.LAYER_CHECK_T,
    "ch10-omega-f-limit": lambda: 10 ** brentq(lambda lw: _max_re_root_gsmc_filter(10**lw, _HALF_K3), 2.0, 5.0,
                                               xtol=1e-10),
    "primer-reaching-time": _primer_reaching_time_by_ivp,
}
#: relative agreement required (far inside each question's own tolerance)
AGREE = {"ch02-small-gain": 1e-4, "ch05-small-gain-mismatch": 1e-4,   # dob.small_gain_margin: a 4000-point grid
         "ch04-rms-pid-dob": 2e-3, "ch06-critical-sample-time": 2e-3, "ch07-unstable-pole": 2e-3,
         "ch10-omega-f-limit": 2e-3, "ch01-friction-drift": 1e-3, "primer-reaching-time": 1e-5}


# ----------------------------------------------------------------------------- the registry
def test_every_question_has_an_independent_check():
    assert set(INDEPENDENT) == set(S.ids()), "add an independent computation for every self-check question"


@pytest.mark.parametrize("qid", [q for q, f in INDEPENDENT.items() if f is not None])
def test_expected_value_agrees_with_an_independent_computation(qid):
    q = S.get(qid)
    other = INDEPENDENT[qid]()
    rtol = AGREE.get(qid, 1e-6)
    assert math.isclose(q.expected, other, rel_tol=rtol), f"{qid}: registry {q.expected!r}, independent {other!r}"
    assert rtol < (q.rel_tol or q.tolerance / abs(q.expected)) / 5


def test_lqr_weight_gives_back_the_paper_k1():
    q = S.get("ch03-lqr-q1")
    assert math.isclose(_lqr_k1_from(q.expected), S.CHECK_K1, rel_tol=1e-6)


def test_claims_of_the_worked_answers_hold():
    assert S.get("ch02-small-gain").expected < 1          # "far below 1"
    assert S.get("ch05-small-gain-mismatch").expected > 1  # "> 1: no longer guaranteed"
    assert S.get("ch07-unstable-pole").expected > 0        # "unstable"
    assert _max_re_root_pid_dob(PAPER) < 0                 # ... and the paper's plant is stable


@pytest.mark.parametrize("qid", S.ids())
def test_right_accepted_wrong_rejected(qid):
    q = S.get(qid)
    e, tol = q.expected, q.tolerance
    assert tol > 0 and q.tolerance_text().startswith("±")
    assert q.check(S.format_number(e, 4)) == "right"          # what the worked answer shows, one more digit
    assert q.check(repr(e)) == "right"
    assert q.check(repr(e + 0.9 * tol)) == "right" and q.check(repr(e - 0.9 * tol)) == "right"
    assert q.check(repr(e + 1.5 * tol)) == "too high"
    assert q.check(repr(e - 1.5 * tol)) == "too low"
    assert q.check("") == "invalid" and q.check("about ten") == "invalid"
    assert q.answer_text() == "" or S.format_number(e, q.digits) in q.answer_text()


def test_parse_answer_rules():
    assert S.parse_answer(" 1,5 ") == 1.5 and S.parse_answer("\u22122e-3") == -0.002
    assert S.parse_answer("+.5") == 0.5 and S.parse_answer("3.") == 3.0
    for bad in ("", " ", "1.2.3", "1e", "1 000", "inf", "nan", "1e999", "0x10", "½", "١٢", "5 ms", "--1"):
        assert S.parse_answer(bad) is None, bad
    with pytest.raises(TypeError):
        S.parse_answer(1.5)


def test_registry_errors_name_the_problem():
    with pytest.raises(KeyError, match="did you mean 'ch02-q-bandwidth'"):
        S.get("ch02-q-bandwith")
    with pytest.raises(ValueError, match="exactly one of rel_tol and abs_tol"):
        S.Question("ch01-x", "01", "p", "1", lambda: 1.0, "h", rel_tol=0.1, abs_tol=0.1)


# ----------------------------------------------------------------------------- the page's JavaScript
CASES = [" 88.5 ", "88,5", "\u221288.5", "-0", "1e2", "1E-3", ".5", "5.", "+7", "", "abc", "1 000", "1.2.3",
         "1e999", "١٢", "Infinity", "0x1A", "\u00a02.5\u202f", "2.5\n", "NaN", "1_000", "³"]


def test_page_javascript_mirrors_the_python_rule(tmp_path):
    node = shutil.which("node") or shutil.which("nodejs")
    if node is None:
        pytest.fail("node is needed to run the self-check JavaScript (apt-get install nodejs; npm brings it)",
                    pytrace=False)
    js_text = JS.read_text(encoding="utf8")
    pattern = re.search(r'var ANSWER_PATTERN = "((?:[^"\\]|\\.)*)";', js_text).group(1)
    assert json.loads(f'"{pattern}"') == S.ANSWER_PATTERN, "the JS pattern is not ehdob_core.selfcheck's"
    judged = [(c, e, t) for c in CASES for e, t in ((88.5, 2.0), (-1.0, 0.5), (0.0, 1e-9))]
    script = (f"const m = require({json.dumps(str(JS))});\n"
              f"const cases = {json.dumps(judged)};\n"
              "console.log(JSON.stringify(cases.map(([c, e, t]) => [m.parseAnswer(c), m.judge(m.parseAnswer(c), e, t)])));")
    out = subprocess.run([node, "-e", script], capture_output=True, text=True, timeout=60, check=True).stdout
    js = json.loads(out)
    py = [[S.parse_answer(c), S.judge(S.parse_answer(c), e, t)] for c, e, t in judged]
    mismatches = [(c, e, t, j, p) for (c, e, t), j, p in zip(judged, js, py) if j != p]
    assert not mismatches, f"JS and Python disagree (case, expected, tol, js, python): {mismatches}"


# ----------------------------------------------------------------------------- the built pages
_BOX = re.compile(r'<div class="admonition ehdob-selfcheck" id="selfcheck-([^"]+)" data-selfcheck="[^"]+" '
                  r'data-expected="([^"]+)" data-tolerance="([^"]+)">')


def _boxes(book_html_dir):
    out = {}
    for doc in bs.toc_pages():
        for qid, exp, tol in _BOX.findall((book_html_dir / f"{doc}.html").read_text(encoding="utf8")):
            out[qid] = (doc, float(exp), float(tol))
    return out


def test_built_pages_carry_the_registry_values(book_html_dir):
    boxes = _boxes(book_html_dir)
    chapters = {q.chapter for q in map(S.get, S.ids()) if q.chapter != "primer"}
    for ch in sorted(chapters):
        assert any(doc.startswith(f"notebooks/{ch}-") for doc, _, _ in boxes.values()), f"chapter {ch} has no self-check"
    for qid, (doc, exp, tol) in boxes.items():
        q = S.get(qid)
        assert doc.startswith("notebooks/") and (q.chapter == "primer" or doc.startswith(f"notebooks/{q.chapter}-")), (qid, doc)
        assert exp == q.expected and tol == q.tolerance, f"{qid} on {doc}: page {exp}, {tol}; registry {q.expected}, {q.tolerance}"
    missing = [qid for qid in S.ids() if qid not in boxes and S.get(qid).chapter != "primer"]
    assert not missing, f"questions of the registry on no page: {missing}"


def type_wrong_and_right(driver, qid: str) -> str | None:
    """In the loaded page, type a wrong answer (Enter) and the right one (the Check button) into
    the self-check ``qid``; ``None`` if the page judged both as the Python rule does, else what
    went wrong.  Used by tests/test_offline.py, which opens every page as file:// (no network)."""
    from selenium.webdriver.common.by import By
    from selenium.webdriver.common.keys import Keys

    q = S.get(qid)
    box = driver.find_element(By.ID, f"selfcheck-{qid}")
    field = box.find_element(By.CSS_SELECTOR, "input.ehdob-selfcheck-input")
    label = box.find_elements(By.CSS_SELECTOR, f'label[for="{field.get_attribute("id")}"]')
    result = box.find_element(By.CSS_SELECTOR, ".ehdob-selfcheck-result")
    hint = box.find_element(By.CSS_SELECTOR, "details.ehdob-selfcheck-hint")
    if not label or not label[0].text.startswith("Your answer") or result.get_attribute("aria-live") != "polite":
        return f"{qid}: no label for the input, or the result is not announced (aria-live)"
    driver.execute_script("arguments[0].scrollIntoView({block: 'center'});", box)
    wrong = repr(q.expected + 3 * q.tolerance)
    field.clear()
    field.send_keys(wrong, Keys.ENTER)                     # Enter submits
    verdict_wrong, text_wrong = box.get_attribute("data-verdict"), result.text
    hint_open = hint.get_attribute("open") is not None
    field.clear()
    field.send_keys(S.format_number(q.expected, 4))
    box.find_element(By.CSS_SELECTOR, "button.ehdob-selfcheck-button").click()
    verdict_right, text_right = box.get_attribute("data-verdict"), result.text
    if (verdict_wrong == q.check(wrong) == "too high" and "too high" in text_wrong and hint_open
            and verdict_right == "right" and text_right.startswith("Right")
            and field.get_attribute("aria-invalid") == "false"):
        return None
    return (f"{qid}: wrong -> {verdict_wrong!r} {text_wrong!r} (hint open {hint_open}); "
            f"right -> {verdict_right!r} {text_right!r}")


def pages_with_selfchecks(book_html_dir) -> dict[str, list[str]]:
    """``{docname: [question ids]}`` of the built book."""
    out: dict[str, list[str]] = {}
    for qid, (doc, _, _) in _boxes(book_html_dir).items():
        out.setdefault(doc, []).append(qid)
    return out


def test_the_results_chapter_check_is_not_the_printed_number_and_its_answer_holds():
    # the chapter's tables print PID+DOB at the paper's tau; the self-check asks at 5 ms, and its answer
    # says that this is a little worse
    import ehdob_core as eh

    paper_tau = eh.simulate("pid+dob", 2.0).rms(0.0, 2.0)
    q = S.get("ch04-rms-pid-dob")
    assert S.RMS_CHECK_TAU != PAPER.tau
    assert paper_tau < q.expected < 1.1 * paper_tau


# --------------------------------------------------------------------------- the questions' file
_ONE = """
[[question]]
id = "ch01-test-question"
chapter = "01"
prompt = 'What is $K_a$ with {x:g} added?'
format = "FMT"
unit = "deg/(s V)"
compute = "_model_error_dc_percent"
rel_tol = 0.02
hint = 'Add.'
"""


def test_the_questions_file_is_read_in_book_order_with_every_field():
    text = (Path(S.__file__).with_name(S.QUESTIONS_FILE)).read_text(encoding="utf-8")
    assert list(S.load_questions(text)) == S.ids()
    assert S.ids()[0].startswith("ch01") and S.ids()[-1].startswith("primer")
    for q in S.QUESTIONS.values():
        assert q.prompt and q.hint and callable(q.compute)
        assert '\\"' not in q.hint + q.prompt + q.answer        # a literal backslash-quote would show on the page
    # the primer's prompt is filled from PRIMER_EXAMPLE, the numbers its compute function uses
    assert f"= ({S.PRIMER_EXAMPLE['x1']:g}, {S.PRIMER_EXAMPLE['x2']:g})" in S.get("primer-reaching-time").prompt


def test_a_bad_questions_file_is_refused_with_the_reason(monkeypatch):
    monkeypatch.setitem(S._FORMATS, "FMT", {"x": 1.5})
    q = S.load_questions(_ONE)["ch01-test-question"]
    assert q.prompt == "What is $K_a$ with 1.5 added?" and q.compute is S._model_error_dc_percent
    with pytest.raises(ValueError, match="unknown field"):
        S.load_questions(_ONE + 'colour = "red"\n')
    with pytest.raises(ValueError, match="compute must name a function"):
        S.load_questions(_ONE.replace('"_model_error_dc_percent"', '"os.system"'))
    with pytest.raises(ValueError, match="unknown format"):
        S.load_questions(_ONE.replace('format = "FMT"', 'format = "NOPE"'))
    with pytest.raises(ValueError, match="duplicate self-check id"):
        S.load_questions(_ONE + _ONE)
