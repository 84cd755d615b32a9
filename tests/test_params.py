"""Parameters: one validated source of truth (issue #2, item 1)."""
import dataclasses
import math

import pytest

from ehdob_core.params import PAPER, PaperParams, SYMBOLS, parameter_table, CONVENTIONS


def test_paper_values_sec4():
    # Spot-check against the paper's Sec. 4 text.
    assert (PAPER.K_a, PAPER.omega_h, PAPER.xi_h) == (18.5, 95.0, 0.35)
    assert (PAPER.K_an, PAPER.omega_hn, PAPER.xi_hn) == (18.0, 100.0, 0.30)
    assert (PAPER.J, PAPER.M_f0, PAPER.K_d, PAPER.K_p) == (0.0001, 3.0, 0.0020, 0.010)
    assert (PAPER.k_p, PAPER.k_i, PAPER.k_d, PAPER.tau) == (3.0, 0.01, 0.2, 0.015)
    assert PAPER.c == (2.0, 1.0, 1.0) and PAPER.k == (0.3162, 0.2207, 0.0997) and PAPER.q == 0.5
    assert PAPER.x0 == (0.5, 0.0, 0.0) and PAPER.amplitude == 10.0 and PAPER.frequency == 1.0


def test_every_field_has_unit_source_meaning():
    rows = parameter_table()
    assert [r["symbol"] for r in rows] == list(SYMBOLS)
    for r in rows:
        assert r["unit"] and r["source"] and r["meaning"] and r["group"], r


def test_frozen_and_replace():
    with pytest.raises(dataclasses.FrozenInstanceError):
        PAPER.tau = 1.0
    p = PAPER.replace(tau=0.03, q=1.0, k=[0.5, 0.3, 0.1])
    assert (p.tau, p.q, p.k) == (0.03, 1.0, (0.5, 0.3, 0.1))
    assert PAPER.tau == 0.015  # original untouched
    assert p.nominal_as_actual().plant == p.nominal


def test_replace_unknown_name_lists_valid_ones():
    with pytest.raises(ValueError, match="unknown parameter name.*'taux'.*tau"):
        PAPER.replace(taux=1.0)


@pytest.mark.parametrize("name,value,rule", [
    ("tau", 0.0, "τ > 0"), ("tau", -0.1, "τ > 0"), ("q", -0.5, "q ≥ 0"),
    ("omega_h", 0.0, "ω_h > 0"), ("omega_hn", -1.0, "ω_hn > 0"),
    ("xi_h", -0.1, "ξ_h ≥ 0"), ("xi_hn", -0.1, "ξ_hn ≥ 0"), ("K_a", 0.0, "K_a > 0"),
    ("M_f0", -1.0, "M_f0 ≥ 0"), ("frequency", 0.0, "frequency > 0"),
])
def test_rule_violations_name_field_and_rule(name, value, rule):
    with pytest.raises(ValueError) as ei:
        PAPER.replace(**{name: value})
    assert name in str(ei.value) and rule in str(ei.value)


@pytest.mark.parametrize("name", ["tau", "q", "K_a", "J"])
@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_non_finite_rejected(name, bad):
    with pytest.raises(ValueError, match=f"{name} must be finite"):
        PAPER.replace(**{name: bad})


@pytest.mark.parametrize("name", ["c", "k", "x0"])
def test_vector_length_and_finiteness(name):
    with pytest.raises(ValueError, match=f"{name} must have length 3"):
        PAPER.replace(**{name: (1.0, 2.0)})
    with pytest.raises(ValueError, match=f"{name} must be finite"):
        PAPER.replace(**{name: (1.0, math.nan, 2.0)})


def test_wrong_types():
    with pytest.raises(TypeError, match="tau must be a real number"):
        PAPER.replace(tau="0.1")
    with pytest.raises(TypeError, match="q must be a real number"):
        PAPER.replace(q=True)


def test_cb_must_be_positive():
    with pytest.raises(ValueError, match=r"c·b_n > 0"):
        PAPER.replace(c=(2.0, 1.0, 0.0))
    with pytest.raises(ValueError, match=r"c·b_n > 0"):
        PAPER.replace(c=(2.0, 1.0, -1.0))


def test_conventions_cover_the_paper_gaps():
    keys = " ".join(CONVENTIONS)
    for word in ("angle", "load placement", "load sign", "radians" if False else "angles inside"):
        assert word in keys


def test_equality_and_hash_allow_caching():
    assert PaperParams() == PAPER and hash(PaperParams()) == hash(PAPER)
    assert PAPER.replace(tau=0.02) != PAPER
