"""The figures of Chapter 2 (ehdob_core.figures.observer) draw exactly the data they are given."""
from __future__ import annotations

import matplotlib
import numpy as np

from ehdob_core.figures import observer as figs
from ehdob_core.params import PAPER

from figure_support import legend_texts


def test_loop_diagram_is_one_frameless_axes():
    fig = figs.loop_diagram()
    assert isinstance(fig, matplotlib.figure.Figure) and len(fig.axes) == 1
    assert np.allclose(fig.get_size_inches(), (9, 4.8)) and len(fig.axes[0].patches) > 3


def test_friction_spikes_draws_each_tau_and_rescales_time():
    t = np.linspace(0, 1, 101)
    spikes = {0.01: dict(d=np.sign(t - 0.5), res=t), 0.02: dict(d=np.sign(t - 0.5), res=2 * t),
              0.04: dict(d=np.sign(t - 0.5), res=3 * t)}
    fig = figs.friction_spikes(t, spikes, PAPER)
    a0, a1 = fig.axes
    np.testing.assert_array_equal(a0.lines[0].get_ydata(), np.sign(t - 0.5))
    np.testing.assert_array_equal(a0.lines[2].get_ydata(), 2 * t)
    first = t < 0.25 / PAPER.frequency + 0.5 / PAPER.frequency
    np.testing.assert_allclose(a1.lines[2].get_xydata(),
                               np.column_stack([(t[first] - 0.25 / PAPER.frequency) / 0.04, 3 * t[first]]))
    assert [l.get_color() for l in a0.lines[1:]] == list(figs.SPIKE_COLORS)
    assert a0.get_ylabel() == "disturbance [V]" and a1.get_xlabel() == r"$(t - t_{\rm reversal})/\tau$ [1]"
    labels = [x.get_text() for x in fig.legends[0].get_texts()]
    assert labels == ["$d$ (friction)", r"$\tilde d$, $\tau$ = 10 ms", r"$\tilde d$, $\tau$ = 20 ms",
                      r"$\tilde d$, $\tau$ = 40 ms", "$|\\tilde d| < q$"]
    assert a0.patches[0].get_extents() is not None     # the band |d_tilde| < q


def test_disturbance_bode_log_axes_highlight_and_legend():
    w = np.logspace(-1, 4, 30)
    gains = {tau: dict(Q=np.full(30, 1.0 + i), one_minus_Q=np.full(30, 0.1 + i), G_DY=np.full(30, 0.01 + i))
             for i, tau in enumerate((0.005, PAPER.tau, 0.05))}
    fig = figs.disturbance_bode(w, gains, 1 / w, highlight=PAPER.tau)
    a0, a1 = fig.axes
    assert a0.get_xscale() == a0.get_yscale() == a1.get_xscale() == a1.get_yscale() == "log"
    np.testing.assert_array_equal(a1.lines[0].get_xydata(), np.column_stack([w, 1 / w]))     # |G_p| first
    np.testing.assert_array_equal(a0.lines[3].get_ydata(), np.full(30, 1.1))                  # 1 - Q of tau #2
    np.testing.assert_array_equal(a1.lines[2].get_ydata(), np.full(30, 1.01))                 # G_DY of tau #2
    assert a0.lines[2].get_linewidth() == 2.2 and a0.lines[0].get_linewidth() == 1.2
    assert a0.lines[2].get_color() == "C1"
    assert a1.get_ylabel() == "magnitude [deg/V]" and a0.get_ylabel() == "magnitude [1]"
    labels = [x.get_text() for x in fig.legends[0].get_texts()]
    assert labels[:3] == [r"$\tau$ = 5 ms", r"$\tau$ = 15 ms", r"$\tau$ = 50 ms"] and len(labels) == 7


def test_small_gain_over_tau_lines_and_limits():
    taus = np.logspace(-4, -1, 7)
    sg, slow = np.linspace(0.1, 0.3, 7), -np.linspace(30, 5, 7)
    fig = figs.small_gain_over_tau(taus, sg, 0.4, slow)
    a0, a1 = fig.axes
    np.testing.assert_array_equal(a0.lines[0].get_xydata(), np.column_stack([taus, sg]))
    np.testing.assert_array_equal(a1.lines[0].get_xydata(), np.column_stack([taus, slow]))
    assert a0.get_xscale() == "log" and a0.get_ylim() == (0, 1.1)
    assert a0.lines[2].get_ydata()[0] == 0.4 and a0.lines[3].get_xdata()[0] == PAPER.tau
    assert a1.get_ylabel() == "max Re(pole) [1/s]" and a0.get_xlabel() == r"$\tau$ [s]"
    assert legend_texts(a0)[1] == "small-gain limit"
