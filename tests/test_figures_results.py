"""The chapter 4 figures (ehdob_core.figures.results) on short real runs."""
import numpy as np
import pytest

import ehdob_core as eh
from ehdob_core import plotting, reproduce as rp
from ehdob_core.figures import results as figs

from figure_support import legend_texts


@pytest.fixture(scope="module")
def runs():
    return {s: eh.simulate(s, 0.2) for s in rp.PAPER_SCHEMES}


def test_paper_figure2_and_3_are_retitled(runs):
    f2 = figs.paper_figure2(runs, zoom=(0.0, 0.1))
    assert f2.axes[0].get_title().startswith("paper's Fig. 2 (rebuilt)") and len(f2.axes) == 2
    f3 = figs.paper_figure3(runs)
    assert f3.axes[0].get_title() == "paper's Fig. 3 (rebuilt): tracking errors"
    assert f3.axes[1].get_yscale() == "log"


def test_paper_figure4_common_scale_and_titles(runs):
    r = runs["dob+gsmc"]
    shown = {"relay": (f"relay, h = {r.h:g} s", r), "eq": ("ideal", r)}
    fig = figs.paper_figure4(shown, kick_after=0.05)
    left = fig.axes[::2]
    v_lim = 1.15 * np.max(np.abs(r.v[r.t > 0.05]))
    assert all(np.allclose(ax.get_ylim(), (-v_lim, v_lim)) for ax in left)
    assert "µs" in left[0].get_title(loc="left") and f"v(0) = {r.v[0]:.2f} V, off scale" in left[0].get_title(loc="left")
    assert fig.texts or fig._suptitle.get_text().startswith("paper's Fig. 4")
    with pytest.raises(ValueError, match="shown"):
        figs.paper_figure4({})


def test_sliding_prediction_draws_the_data(runs):
    r, other = runs["dob+gsmc"], runs["pid+dob"]
    pred = 0.5 * r.e
    fig = figs.sliding_prediction(r, pred, other, t_max=0.1)
    ax, = fig.axes
    m = r.t <= 0.1
    assert np.array_equal(ax.lines[0].get_xydata(), np.column_stack([r.t[m], r.e[m]]))
    assert np.array_equal(ax.lines[1].get_ydata(), pred[m]) and np.array_equal(ax.lines[2].get_ydata(), other.e[m])
    assert ax.lines[0].get_color() == plotting.color("dob+gsmc") and ax.lines[2].get_color() == plotting.color("pid+dob")
    assert ax.get_xlabel() == "t [s]" and ax.get_ylabel() == "e [deg]"
    assert legend_texts(ax)[2] == "PID+DOB, simulated"
    with pytest.raises(ValueError, match="time grid"):
        figs.sliding_prediction(r, pred[:-1], other)


def test_switching_function_log_panel_and_band(runs):
    r = runs["dob+gsmc"]
    free, forced = 0.9 * r.e, 0.1 * r.e
    fig = figs.switching_function(r, free, forced, band=20.0, t_max=0.1)
    a0, a1 = fig.axes
    m = r.t <= 0.1
    assert a0.get_yscale() == "log" and a0.get_ylim() == pytest.approx((1e-1, 1e5))
    assert np.allclose(a0.lines[0].get_ydata(), np.abs(r.s[m]) + 1e-3)
    assert a0.lines[1].get_ydata()[0] == 20.0
    assert np.allclose(a1.lines[0].get_ydata(), (r.e - free)[m]) and np.array_equal(a1.lines[1].get_ydata(), forced[m])
    assert a0.get_ylabel() == "|s| [c-weighted deg]" and a1.get_ylabel() == "e [deg]"
    with pytest.raises(ValueError, match="band"):
        figs.switching_function(r, free, forced, band=0.0)
