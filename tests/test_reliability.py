"""Reliability (issue #9): property-based input checks, reproducibility, the environment itself."""
import inspect
import json
import math
import re
import pathlib
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

import ehdob_core as eh
from ehdob_core import dob, gsmc
from ehdob_core.params import PAPER, SYMBOLS

ROOT = pathlib.Path(__file__).resolve().parents[1]
# derandomize: the same examples on every run (issue #9: all random draws seeded)
FAST = settings(max_examples=25, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])


# --- valid inputs: finite results or a documented error -----------------------------------------
valid_params = st.fixed_dictionaries({
    "K_a": st.floats(PAPER.K_a * 0.8, PAPER.K_a * 1.2),
    "omega_h": st.floats(PAPER.omega_h * 0.8, PAPER.omega_h * 1.2),
    "xi_h": st.floats(PAPER.xi_h * 0.8, PAPER.xi_h * 1.2),
    "M_f0": st.floats(0.0, 6.0),
    "tau": st.floats(0.005, 0.05),
    "q": st.floats(0.0, 10.0),
    "x0": st.tuples(st.floats(-5, 5), st.floats(-50, 50), st.floats(-10, 10)),
})


@FAST
@given(valid_params, st.sampled_from(eh.SCHEMES), st.sampled_from(["sgn", "sat", "eq"]))
def test_random_valid_settings_give_finite_results_or_documented_errors(kw, scheme, switch):
    try:
        r = eh.simulate(scheme, 0.3, switch=switch, phi=2.0 if switch == "sat" else None, **kw)
    except (ValueError, eh.SimulationDiverged) as err:      # documented outcomes, with a message
        assert str(err)
        return
    for name in ("y", "ydot", "u", "v", "d"):
        assert np.all(np.isfinite(getattr(r, name))), name
    assert math.isfinite(r.rms()) and math.isfinite(r.max_abs())


bad_number = st.sampled_from([0.0, -1.0, math.nan, math.inf, -math.inf])


@FAST
@given(st.sampled_from(["tau", "omega_h", "omega_hn", "K_a", "K_an", "frequency", "K_t"]), bad_number)
def test_positive_parameters_reject_bad_values_by_name(name, value):
    with pytest.raises(ValueError) as ei:
        PAPER.replace(**{name: value})
    assert name in str(ei.value)


@FAST
@given(st.sampled_from(["q", "xi_h", "J", "M_f0", "K_d", "K_p", "k_p", "k_i", "k_d", "amplitude"]),
       st.sampled_from([-1e-9, -3.0, math.nan, math.inf]))
def test_nonnegative_parameters_reject_bad_values_by_name(name, value):
    with pytest.raises(ValueError) as ei:
        PAPER.replace(**{name: value})
    assert name in str(ei.value)


@FAST
@given(st.sampled_from(["c", "k", "x0"]),
       st.one_of(st.lists(st.floats(-1, 1), min_size=0, max_size=2), st.lists(st.floats(-1, 1), min_size=4, max_size=6)))
def test_vectors_reject_wrong_lengths(name, value):
    with pytest.raises(ValueError, match=f"{name} must have length 3"):
        PAPER.replace(**{name: value})


_SIM_KEYWORDS = set(inspect.signature(eh.simulate).parameters)


@FAST
@given(st.text(min_size=1, max_size=12).filter(
    lambda s: s.isidentifier() and s not in SYMBOLS and s not in _SIM_KEYWORDS))
def test_unknown_override_names_are_rejected(name):
    with pytest.raises(ValueError, match="unknown parameter name"):
        eh.simulate("pid", 0.1, **{name: 1.0})


@FAST
@given(st.one_of(st.text(max_size=5), st.just(None), st.lists(st.floats(), max_size=2)))
def test_wrong_types_are_type_errors_naming_the_field(value):
    with pytest.raises((TypeError, ValueError)) as ei:
        PAPER.replace(tau=value)
    assert "tau" in str(ei.value)


@FAST
@given(st.text(max_size=10).filter(lambda s: s not in eh.SCHEMES))
def test_unknown_scheme_names(name):
    with pytest.raises(ValueError, match="scheme must be one of"):
        eh.simulate(name, 0.1)


@FAST
@given(st.tuples(st.floats(-2, 2), st.floats(-2, 2), st.floats(-2, 2)))
def test_theorem1_check_agrees_with_hurwitz_test(k):
    p = PAPER.replace(k=k)
    chk = gsmc.check_theorem1(p)
    eig = np.linalg.eigvals(gsmc.closed_loop_matrix(p))
    assert chk.hurwitz == bool(np.all(eig.real < 0))
    if not chk.hurwitz:
        with pytest.raises(ValueError, match="Theorem 1"):
            eh.simulate("dob+gsmc", 0.1, k=k)


@FAST
@given(st.floats(1e-4, 0.1))
def test_q_filter_invariants_for_any_tau(tau):
    Q = dob.q_filter(tau)
    assert abs(Q(0) - 1) < 1e-12 and dob.relative_degree(Q) == 3
    hf = dob.high_frequency_gain(dob.q_gn_inverse(Q, eh.plant.nominal_plant_tf()))
    assert hf == pytest.approx(4 / (PAPER.K_an * PAPER.omega_hn**2 * tau**3), rel=1e-9)


# --- reproducibility -----------------------------------------------------------------------------
def test_runs_are_bitwise_reproducible():
    a = eh.simulate("dob+gsmc", 1.0, noise_std=0.01, seed=11)
    b = eh.simulate("dob+gsmc", 1.0, noise_std=0.01, seed=11)
    for name in ("y", "u", "v", "d_hat", "s"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))


# --- CI can fail: a broken notebook fails nbval ------------------------------------------------
def _notebook(cells):
    return {"cells": [{"cell_type": "code", "execution_count": None, "id": f"c{i}", "metadata": {},
                       "outputs": [], "source": src} for i, src in enumerate(cells)],
            "metadata": {"kernelspec": {"display_name": "Python 3", "language": "python", "name": "python3"}},
            "nbformat": 4, "nbformat_minor": 5}


@pytest.mark.parametrize("broken", [False, True])
def test_nbval_fails_on_a_wrong_derivation(tmp_path, broken):
    # a derivation checked by assert, as the chapters do; the broken copy flips a sign
    sign = "+" if broken else "-"
    cells = ["from ehdob_core import symbolic as S\nimport sympy as sp",
             "r = S.dob_loop_transfer_functions()\n"
             f"paper = S.G_p*S.G_n*(1 {sign} S.Q)/(S.G_n + (S.G_p - S.G_n)*S.Q)\n"
             "assert sp.simplify(r.G_DY - paper) == 0"]
    nb = tmp_path / "derivation.ipynb"
    nb.write_text(json.dumps(_notebook(cells)))
    proc = subprocess.run([sys.executable, "-m", "pytest", "--nbval-lax", "-p", "no:cacheprovider", "-q",
                           "--rootdir", str(tmp_path), "-c", "/dev/null", str(nb)],
                          cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert (proc.returncode != 0) == broken, proc.stdout[-2000:]


# --- the environment -----------------------------------------------------------------------------
def test_runs_inside_a_clean_virtualenv_and_pip_check_passes():
    assert sys.prefix != sys.base_prefix, "tests must run inside the project's virtualenv (scripts/test.sh)"
    cfg = (pathlib.Path(sys.prefix) / "pyvenv.cfg").read_text()
    assert "include-system-site-packages = false" in cfg
    proc = subprocess.run([sys.executable, "-m", "pip", "check", "--disable-pip-version-check"],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    import ehdob_core
    assert pathlib.Path(ehdob_core.__file__).resolve().parent == ROOT / "ehdob_core"


# --- reproducible notebooks: the seeded Monte Carlo chapter gives the same numbers twice -------
_WALL_CLOCK = re.compile(r"in \d+(\.\d+)? s\b")     # "800 runs in 7.4 s": the only legitimate difference


def _text_outputs(nb):
    out = []
    for cell in nb.cells:
        for o in cell.get("outputs", []):
            name = o.get("metadata", {}).get("scrapbook", {}).get("name", "")
            if name == "ms_per_run":                          # a glued wall-clock time
                continue
            data = o.get("data", {})
            texts = (o.get("text"), data.get("text/plain"), data.get("text/markdown"), data.get("text/html"))
            out.append(tuple(_WALL_CLOCK.sub("in <t> s", t) if isinstance(t, str) else t for t in texts))
    return out


@pytest.mark.slow
def test_monte_carlo_notebook_is_reproducible(book_html_dir):
    """A fresh execution of the seeded chapter prints what the book build's execution printed.

    Two processes, started apart (the book's build and this test), must agree
    to the character; the book's executed copy saves a second execution here.
    """
    import nbformat
    from nbclient import NotebookClient

    src = ROOT / "notebooks" / "07-robustness-monte-carlo.ipynb"
    built = ROOT / "book" / "_build" / "jupyter_execute" / "notebooks" / src.name
    assert built.is_file(), f"{built} missing: build the book (scripts/build_book.sh)"
    book_nb = nbformat.read(built, as_version=4)
    nb = nbformat.read(src, as_version=4)
    assert [c.source for c in book_nb.cells] == [c.source for c in nb.cells], \
        f"{built} is older than {src}: rebuild the book (scripts/build_book.sh)"
    NotebookClient(nb, timeout=600, kernel_name="python3",
                   resources={"metadata": {"path": str(src.parent)}}).execute()
    fresh, book = _text_outputs(nb), _text_outputs(book_nb)
    assert fresh == book
    assert sum(1 for o in fresh if any(o)) > 5      # it printed/glued numbers to compare
