"""The chapter 5 figure (ehdob_core.figures.tuning) on synthetic data."""
import numpy as np
import pytest

from ehdob_core.figures import tuning as figs

from figure_support import legend_texts


def test_small_gain_vs_tau():
    taus = np.geomspace(1e-3, 1e-1, 5)
    a, b = np.linspace(0.1, 0.2, 5), np.linspace(2.0, 0.5, 5)
    fig = figs.small_gain_vs_tau(taus, a, b, 95.0, 50.0, 0.02)
    ax, = fig.axes
    assert ax.get_xscale() == "log"
    assert np.array_equal(ax.lines[0].get_xydata(), np.column_stack([taus, a]))
    assert np.array_equal(ax.lines[1].get_ydata(), b)
    assert ax.lines[2].get_ydata()[0] == 1.0 and ax.lines[3].get_xdata()[0] == 0.02
    assert legend_texts(ax) == [
        "paper's plant (ω_h = 95 rad/s)", "model error: ω_h = 50 rad/s", "paper's τ"]
    assert ax.get_xlabel() == "Q-filter time constant τ (s)"
    with pytest.raises(ValueError, match="one length"):
        figs.small_gain_vs_tau(taus, a[:-1], b, 95.0, 50.0, 0.02)
