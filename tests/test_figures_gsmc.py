"""The figures of Chapter 4 (ehdob_core.figures.gsmc) draw exactly the runs and predictions they are given."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

from ehdob_core.figures import gsmc as figs

from figure_support import legend_texts

T = np.linspace(0, 2, 201)


def _run(k):
    """A stand-in for a SimResult: the attributes the figures read."""
    v = k * np.sin(9 * T)
    v[0] = 100 * k                      # the kick at t = 0
    return SimpleNamespace(t=T, e=k * np.exp(-T), v=v)


def test_sliding_error_four_curves_in_order():
    rp, ri, rpid = _run(1.0), _run(2.0), _run(3.0)
    tp = T[::10]
    fig = figs.sliding_error(rp, ri, tp, -tp, rpid)
    (ax,) = fig.axes
    np.testing.assert_array_equal(ax.lines[0].get_xydata(), np.column_stack([T, rp.e]))
    np.testing.assert_array_equal(ax.lines[1].get_ydata(), ri.e)
    np.testing.assert_array_equal(ax.lines[2].get_xydata(), np.column_stack([tp, -tp]))
    np.testing.assert_array_equal(ax.lines[3].get_ydata(), rpid.e)
    assert ax.lines[2].get_linestyle() == "--" and ax.get_ylabel() == "tracking error $e = y_d - y$ [deg]"
    labels = legend_texts(ax)
    assert labels[2] == "prediction of Eq. (18)" and labels[3] == "PID, paper scenario" and ax.get_xlabel() == "t [s]"


def test_lqr_weights_prediction_simulation_and_off_scale_kick():
    q1s = (0.1, 10.0, 1000.0)
    runs = {q1: _run(i + 1.0) for i, q1 in enumerate(q1s)}
    e_pred = {q1: -(i + 1.0) * T for i, q1 in enumerate(q1s)}
    slow = {q1: complex(-0.5 * (i + 1), 0.25) for i, q1 in enumerate(q1s)}
    fig = figs.lqr_weights(T, e_pred, runs, slow, q=0.5)
    a0, a1 = fig.axes
    np.testing.assert_array_equal(a0.lines[2].get_xydata(), np.column_stack([T, e_pred[10.0]]))   # dashed
    np.testing.assert_array_equal(a0.lines[3].get_ydata(), runs[10.0].e)                           # solid
    np.testing.assert_array_equal(a1.lines[2].get_ydata(), runs[1000.0].v)
    assert [l.get_color() for l in a1.lines] == list(figs.VARIANT_COLORS)
    v_late = np.concatenate([r.v[T > 0.02] for r in runs.values()])
    assert a1.get_ylim() == pytest.approx((1.2 * v_late.min(), 1.2 * v_late.max()))
    assert "v(0) = 100 / 200 / 300 V" in a1.get_title() and "$q$ = 0.5 V" in a1.get_title()
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert labels[0] == r"$q_1$ = 0.1: slow poles -0.50 ± 0.25j" and labels[-2:] == ["dashed: Eq. (18)", "solid: simulation"]
    assert a1.get_ylabel() == "controller output $v$ [V]" and a0.get_ylabel() == "tracking error [deg]"


def test_schemes_in_their_registry_colours_and_weights_in_colours_of_no_scheme():
    from ehdob_core import plotting, schemes

    fig = figs.sliding_error(_run(1.0), _run(0.5), T, np.exp(-T), _run(2.0))
    by_label = {l.get_label(): l.get_color() for l in fig.axes[0].lines}
    assert by_label["DOB+GSMC, $G_p = G_n$, no loads, ideal sliding"] == plotting.color("dob+gsmc")
    assert by_label["PID, paper scenario"] == plotting.color("pid")
    assert not set(figs.VARIANT_COLORS) & {s.color for s in schemes.REGISTRY.values()}
