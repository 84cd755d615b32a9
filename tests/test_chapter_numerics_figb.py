"""Numerics moved out of chapters 4, 5, 7 and 8 (helper figb): anchored on hand values and invariants."""
from types import SimpleNamespace

import numpy as np
import pytest

import ehdob_core as eh
from ehdob_core import analysis, gsmc, montecarlo as mc, reproduce as rp
from ehdob_core.params import PAPER


# --- reproduce: the chapter-4 words and page tables --------------------------------------------------------
def test_window_words():
    assert rp.window_span((0.0, 2.0)) == "0-2 s" and rp.window_span((8, 10)) == "8-10 s"
    assert (rp.holds_word(True), rp.holds_word(False)) == ("holds", "fails")


def test_holds_where():
    v = lambda every, holds_in, n: SimpleNamespace(verdict=dict(holds_everywhere=every, holds_in=holds_in),
                                                   windows=[None] * n)
    assert rp.holds_where(v(True, [(0, 2), (1, 2)], 2)) == "every window"
    assert rp.holds_where(v(True, [(8.0, 10.0)], 1)) == "8-10 s"          # one window: named, not "every"
    assert rp.holds_where(v(False, [(0, 2), (8, 10)], 3)) == "0-2 s, 8-10 s"
    assert rp.holds_where(v(False, [], 3)) == "no window"


def test_error_table_page_formats():
    row = dict(label="PID", window="0-2", rms_e=1.23456, max_e=2.0, peak_v=1234.567, tv_v=98765.4, switching_rate=0.0)
    md = rp.error_table_page([row])._repr_markdown_()
    assert "| PID | 0-2 | 1.2346 | 2.0000 | 1,234.57 | 98,765 | 0 |" in md


def test_lqr_and_chattering_page_tables():
    e = dict(Q11=12345.0, k=(2e-4, 0.5, 1500.0), poles=np.array([-10.0, -3 + 4j, -3 - 4j]), peak_v=12.34,
             rms={(0.0, 2.0): 0.5})
    md = rp.lqr_table_page([e])._repr_markdown_()
    assert "12,345" in md and "2.000 × 10⁻⁴" in md and "1,500" in md and "\u00a0±\u00a0" in md
    rows = [dict(key=k, rms_e=0.1, peak_v=1.0, tv_v=10.0, switching_rate=5.0, hf_rms=0.0, hf_peak=0.0)
            for k in ("relay", "digital@0.0001")]
    md = rp.chattering_table_page(rows, 1e-5, 5e-5)._repr_markdown_()
    assert "relay, held per step h = 10 µs" in md and "sampled sgn, Ts = 100 µs" in md


# --- gsmc ----------------------------------------------------------------------------------------------------
def test_as_gain_and_uses_k():
    assert gsmc.as_gain(np.array([1, 2, 3])) == (1.0, 2.0, 3.0)
    with pytest.raises(ValueError, match="three"):
        gsmc.as_gain([1.0, 2.0])
    assert [gsmc.uses_k(s) for s in ("pid", "pid+dob", "gsmc", "dob+gsmc")] == [False, False, True, True]


def test_equal_pole_kick_is_linear_in_k():
    # u(0) = k·x_e(0) + f·ẋ_d(0): the feedforward part does not depend on k
    x_e0 = rp.initial_error(PAPER)
    ff = gsmc.initial_control(PAPER) - np.dot(PAPER.k, x_e0)
    for w0 in (50.0, 124.0):
        k = gsmc.equal_pole_gain(PAPER, w0)
        assert np.isclose(gsmc.equal_pole_kick(PAPER, w0), np.dot(k, x_e0) + ff, rtol=1e-12)


# --- analysis --------------------------------------------------------------------------------------------------
def test_tracking_measures_by_hand():
    r = eh.simulate("pid", 0.3)
    m = analysis.tracking_measures(r, window=(0.0, 0.3), after=0.1)
    assert list(m) == list(analysis.TRACKING_MEASURES)
    assert m["max error"] == np.max(np.abs(r.e)) and m["max error, t ≥ 0.1 s"] == np.max(np.abs(r.e[r.t >= 0.1]))
    with pytest.raises(ValueError, match="after"):
        analysis.tracking_measures(r, window=(0.0, 0.3), after=0.5)


def _fake(rms, mx, late):
    return SimpleNamespace(rms=lambda t0, t1: rms, max_abs=lambda t0, t1: mx if t0 == 0.0 else late)


def test_ranking_by_measure():
    runs = {"pid": _fake(3, 3, 3), "pid+dob": _fake(2, 2, 1), "dob+gsmc": _fake(1, 2.5, 0.5)}
    assert analysis.ranking_by_measure(runs) == {"RMS error": True, "max error": False, "max error, t ≥ 0.1 s": True}


def test_gain_comparison_table_lists_pids_once():
    runs = {s: _fake(1.0, 2.0, 0.5) for s in ("pid", "dob+gsmc")}
    for r in runs.values():
        r.max_abs = lambda t0, t1, signal="e": 7.0 if signal == "v" else 2.0
    md = analysis.gain_comparison_table({"a": runs, "b": runs}, ("pid", "dob+gsmc"))._repr_markdown_()
    lines = md.strip().splitlines()
    assert len(lines) == 2 + 1 + 2 and lines[2].startswith("| any (k unused) | PID |")
    assert lines[3] == "| a | DOB+GSMC | 1.000 | 2.000 | 2.000 | 7.00 |"


def test_equal_poles_gap_and_root():
    kw = dict(t_final=0.3)
    w = analysis.equal_poles_beating(20.0, 300.0, xtol=0.5, **kw)
    assert analysis.equal_poles_rms_gap(0.9 * w, **kw) > 0 > analysis.equal_poles_rms_gap(1.1 * w, **kw)
    with pytest.raises(ValueError, match="omega0"):
        analysis.equal_poles_rms_gap(-1.0)


def test_lqr_weight_for_peak_v_hits_the_limit():
    q1 = analysis.lqr_weight_for_peak_v(40.0, 10.0, 1e5, window=(0.0, 0.2))
    k = gsmc.as_gain(gsmc.lqr_gain(PAPER, Q=(q1, 0.0, 0.0)))
    assert np.isclose(eh.simulate("dob+gsmc", 0.2, k=k).max_abs(0, 0.2, signal="v"), 40.0, rtol=1e-4)


def test_friction_break_even_equalises():
    m = analysis.friction_break_even(0.0, PAPER.M_f0, window=(0.0, 0.5))
    rms = [eh.simulate(s, 0.5, params=PAPER.replace(M_f0=m)).rms(0, 0.5) for s in ("pid", "pid+dob")]
    assert 0 < m < PAPER.M_f0 and np.isclose(rms[0], rms[1], rtol=1e-6)


# --- montecarlo ------------------------------------------------------------------------------------------------
def test_relative_spread_by_hand():
    assert mc.relative_spread(np.arange(101.0)) == pytest.approx((95 - 5) / 50)
    with pytest.raises(ValueError):
        mc.relative_spread([])


def test_bootstrap_se():
    assert mc.bootstrap_se(np.full(10, 3.0), (5,), rng=np.random.default_rng(0)) == {5: (0.0, 0.0)}
    x = np.random.default_rng(1).normal(size=200)
    se = mc.bootstrap_se(x, (25, 400), n_boot=1000, rng=np.random.default_rng(2))
    # the SE of the median of n normal samples is ≈ 1.2533/√n: the ratio of n = 25 to n = 400 is ≈ 4
    assert 3 < se[25][0] / se[400][0] < 5.5


def _result():
    status = np.zeros((2, 4), int)
    status[0, [0, 1]] = mc.UNSTABLE
    return mc.MonteCarloResult(schemes=("pid+dob", "pid"), plants=[None] * 4, window=(0.0, 2.0),
                               rms=np.array([[np.nan, np.nan, 1.0, 2.0], [1.0, 2.0, 3.0, 4.0]]),
                               max_abs=np.ones((2, 4)), max_v=np.ones((2, 4)), status=status,
                               small_gain=np.array([2.0, 0.5, 1.5, 0.1]),
                               small_gain_outer=np.array([[1.5, 1.2, 0.5, 0.1], [np.nan] * 4]))


def test_small_gain_counts_by_hand():
    assert mc.small_gain_counts(_result(), "pid+dob") == dict(sg=2, sgo=2, fail=2, fail_without_sg=1, refused=2)
    with pytest.raises(ValueError, match="DOB"):
        mc.small_gain_counts(_result(), "pid")


def test_summary_table():
    md = mc.summary_table(_result())._repr_markdown_()
    assert md.startswith("RMS tracking error over 0-2 s [deg]")
    assert "| PID | 4 | 1.1500 | 2.5000 | 3.8500 | 4.0000 |" in md


def test_parameter_sweeps_at_factor_one_is_the_paper():
    sw = mc.parameter_sweeps((1.0, 2.0), ("K_a",), ("pid",), t_final=0.05, window=(0.0, 0.05))
    assert sw["K_a"].plants[1].K_a == 2 * PAPER.K_a
    assert sw["K_a"].rms[0, 0] == pytest.approx(eh.simulate("pid", 0.05).rms(0, 0.05), rel=1e-12)
    with pytest.raises(ValueError, match="names"):
        mc.parameter_sweeps((1.0,), ("bogus",))
