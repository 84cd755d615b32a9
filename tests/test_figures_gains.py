"""The chapter 8 figures (ehdob_core.figures.gains)."""
import numpy as np
import pytest

import ehdob_core as eh
from ehdob_core import plotting
from ehdob_core.figures import gains as figs

from figure_support import legend_texts


def test_errors_with_k_star():
    runs = {s: eh.simulate(s, 0.1) for s in ("pid", "dob+gsmc")}
    star = {s: eh.simulate(s, 0.1, k=(100.0, 20.0, 0.1)) for s in runs}
    fig = figs.errors_with_k_star(runs, star, 124.4, 40.0, 10.0)
    a0, a1, a2 = fig.axes
    assert np.array_equal(a0.lines[0].get_xydata(), np.column_stack([runs["pid"].t, runs["pid"].e]))
    assert np.array_equal(a1.lines[1].get_ydata(), star["dob+gsmc"].e)
    assert a1.get_title() == "k* (three poles at −124 rad/s)" and a1.get_ylim() == (-1.2, 2.2)
    assert a2.lines[1].get_color() == plotting.color("dob+gsmc")
    assert legend_texts(a2) == ["PID", "DOB+GSMC (k*)", "limit V", "$\\pm v_{max}$"]
    assert a2.get_ylabel() == "v [V]" and a0.get_ylabel() == "tracking error e [deg]"
    with pytest.raises(ValueError):
        figs.errors_with_k_star(runs, {"pid": star["pid"]}, 1.0, 1.0, 1.0)


def test_gain_tradeoff():
    pt = lambda x: dict(slowest=x, peak_v=2 * x, Tc=1e-3 / x, rms=1 / x)
    fam = {"a": [pt(10.0), pt(100.0)], "b": [pt(20.0)]}
    fig = figs.gain_tradeoff(fam, pt(1.0), pt(50.0), 40.0, 0.5)
    a0, a1, a2 = fig.axes
    assert all(a.get_xscale() == a.get_yscale() == "log" for a in fig.axes)
    assert np.allclose(a1.lines[0].get_xydata(), [[10.0, 0.1], [100.0, 0.01]])     # T_c in ms
    assert a2.lines[-1].get_ydata()[0] == 0.5 and a2.lines[-1].get_color() == plotting.color("pid+dob")
    assert "limit V" in legend_texts(a0)
    assert a2.get_xlabel() == "slowest sliding pole |Re λ| [rad/s]"
    with pytest.raises(ValueError):
        figs.gain_tradeoff({}, pt(1.0), pt(2.0), 1.0, 1.0)
