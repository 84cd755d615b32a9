"""The chapter 7 figures (ehdob_core.figures.robustness) on synthetic Monte Carlo results."""
import numpy as np
import pytest

from ehdob_core import montecarlo as mc, plotting
from ehdob_core.figures import robustness as figs

from figure_support import legend_texts


def _result(n=5, fail_at=0):
    schemes = ("pid", "pid+dob", "dob+gsmc")
    status = np.zeros((3, n), int)
    status[1, fail_at] = mc.UNSTABLE
    sgo = np.vstack([np.full(n, np.nan), np.linspace(0.5, 2.0, n), np.linspace(0.01, 0.02, n)])
    return mc.MonteCarloResult(schemes=schemes, plants=[None] * n, window=(0.0, 2.0), rms=np.ones((3, n)),
                               max_abs=np.ones((3, n)), max_v=np.ones((3, n)), status=status,
                               small_gain=np.linspace(0.2, 3.0, n), small_gain_outer=sgo)


def test_rms_distribution():
    rng = np.random.default_rng(0)
    R = {s: rng.uniform(1, 2, 8) for s in ("pid", "pid+dob", "gsmc", "dob+gsmc")}
    f = rng.uniform(0, 2, 8)
    fig = figs.rms_distribution(R, f)
    a0, a1, a2 = fig.axes
    assert a0.get_yscale() == "log" and a0.get_title() == "8 plants per scheme (whiskers: min/max)"
    assert [t.get_text() for t in a0.get_xticklabels()] == ["PID", "PID+DOB", "GSMC", "DOB+GSMC"]
    assert np.array_equal(a2.lines[0].get_xydata(), np.column_stack([f, R["pid"]]))
    assert a2.lines[1].get_color() == plotting.color("pid+dob")
    assert a0.get_ylabel() == "RMS tracking error, 0-2 s [deg]"
    with pytest.raises(ValueError):
        figs.rms_distribution(R, f[:-1])


def test_no_friction_ratio():
    Ka, ratio = np.array([15.0, 18.0, 21.0]), np.array([0.9, 1.0, 1.1])
    fig = figs.no_friction_ratio(Ka, ratio, 18.0)
    ax, = fig.axes
    assert np.array_equal(ax.lines[0].get_xydata(), np.column_stack([Ka, ratio]))
    assert ax.lines[0].get_color() == plotting.color("pid+dob") and ax.lines[2].get_xdata()[0] == 18.0
    assert ax.get_xlabel() == "plant gain $K_a$"


def test_small_gain_sweeps_marks_unstable_runs():
    fac = np.geomspace(0.2, 5, 5)
    sweep = {"K_a": _result(), "omega_h": _result(fail_at=1)}
    fig = figs.small_gain_sweeps(fac, sweep)
    a = fig.axes[1]
    assert a.get_xscale() == "log" and a.get_yscale() == "log"
    assert np.array_equal(a.lines[0].get_ydata(), sweep["omega_h"].small_gain)
    red = [l for l in a.lines if l.get_color() == figs.UNSTABLE_COLOR]
    assert np.array_equal(red[0].get_xdata(), fac[[1]])
    legend = legend_texts(fig.axes[3])
    assert "PID+DOB unstable in simulation" in legend and "with the outer loop, DOB+GSMC" in legend
    with pytest.raises(ValueError):
        figs.small_gain_sweeps(fac, {"J": _result()})


def test_wide_small_gain():
    x, sg, sgo = np.array([0.5, 1.0, 1.5]), np.array([3.0, 0.5, 0.4]), np.array([2.0, 0.3, 0.2])
    failed = np.array([True, False, False])
    fig = figs.wide_small_gain(x, sg, sgo, failed)
    a0, a1 = fig.axes
    assert a0.get_yscale() == a1.get_yscale() == "log"
    assert np.array_equal(a0.collections[1].get_offsets(), [[0.5, 3.0]])
    assert np.array_equal(a1.collections[0].get_offsets(), [[1.0, 0.3], [1.5, 0.2]])
    assert legend_texts(a0) == ["PID+DOB stable", "PID+DOB unstable"]
