"""The figures of Chapter 3 (ehdob_core.figures.primer) draw exactly the runs they are given."""
from __future__ import annotations

import numpy as np

from ehdob_core.figures import primer as figs
from ehdob_core.primer import PrimerResult

from figure_support import legend_texts

T = np.linspace(0, 8, 81)


def _run(k=1.0, t_reach=1.0):
    return PrimerResult(t=T, x1=k * np.cos(T), x2=-k * np.sin(T), s=k * np.exp(-T), u=np.sign(np.sin(7 * T)),
                        d=k * np.sin(T), d_u=np.zeros_like(T), t_reach=t_reach)


def test_phase_plane_line_trajectories_and_markers():
    runs = [_run(1.0, 1.0), _run(2.0, 2.0)]
    fig = figs.phase_plane(runs, c=1.5)
    (ax,) = fig.axes
    np.testing.assert_allclose(ax.lines[0].get_xydata(), [[-3, 4.5], [3, -4.5]])     # x2 = -c x1
    np.testing.assert_array_equal(ax.lines[4].get_xydata(), np.column_stack([runs[1].x1, runs[1].x2]))
    i = np.searchsorted(T, 2.0)
    np.testing.assert_array_equal(ax.lines[6].get_xydata(), [[runs[1].x1[i], runs[1].x2[i]]])   # reached
    assert ax.lines[1].get_color() == figs.TRAJECTORY_COLORS[0] and ax.lines[4].get_color() == figs.TRAJECTORY_COLORS[1]
    assert ax.get_xlabel() == "position $x_1$" and ax.get_ylabel() == "velocity $x_2$" and ax.get_xlim() == (-3, 3)
    assert legend_texts(ax) == [r"switching line $s = c x_1 + x_2 = 0$"]


def test_reaching_draws_s_and_x1_with_reaching_lines():
    runs = {-0.5: _run(1.0, 1.5), 0.5: _run(2.0, 3.0)}
    fig = figs.reaching(runs)
    a1, a2 = fig.axes
    np.testing.assert_array_equal(a1.lines[2].get_xydata(), np.column_stack([T, runs[0.5].s]))
    np.testing.assert_array_equal(a1.lines[3].get_xdata(), [3.0, 3.0])
    np.testing.assert_array_equal(a2.lines[1].get_ydata(), runs[0.5].x1)
    assert legend_texts(a1) == ["d = -0.5", "d = +0.5"] and a1.get_xlabel() == "t [s]" and a2.get_ylabel() == "$x_1$"


def test_equivalent_control_window():
    r = _run()
    fig = figs.equivalent_control(r, 0.5 * T, -T, window=(3, 6))
    (ax,) = fig.axes
    sl = (T > 3) & (T < 6)
    np.testing.assert_array_equal(ax.lines[0].get_xydata(), np.column_stack([T[sl], r.u[sl]]))
    np.testing.assert_array_equal(ax.lines[1].get_ydata(), 0.5 * T[sl])
    np.testing.assert_array_equal(ax.lines[2].get_ydata(), -T[sl])
    assert len(legend_texts(ax)) == 3 and ax.get_xlabel() == "t [s]"


def test_invariance_labels_and_offset():
    matched = {0.0: _run(1.0), (lambda t: 0.5 * np.sin(2 * t)): _run(2.0)}
    fig = figs.invariance(matched, _run(3.0), 0.2, 0.2)
    (ax,) = fig.axes
    np.testing.assert_array_equal(ax.lines[2].get_ydata(), 3 * np.cos(T))
    assert ax.lines[3].get_ydata()[0] == 0.2
    assert legend_texts(ax) == ["matched d = 0", "matched d = 0.5 sin 2t", "unmatched $d_u$ = 0.2"]


def test_chattering_two_sample_times():
    runs = {0.04: _run(1.0), 0.01: _run(0.25)}
    fig = figs.chattering(runs)
    a1, a2 = fig.axes
    sl = (T > 5.5) & (T < 6.0)
    np.testing.assert_array_equal(a1.lines[1].get_xydata(), np.column_stack([T[sl], runs[0.01].s[sl]]))
    assert [l.get_color() for l in a1.lines] == [c for c, _ in figs.CHATTER_STYLES]
    assert a2.lines[0].get_linestyle() == "-" and a2.lines[1].get_linestyle() == "--"
    assert [t.get_text() for t in fig.legends[0].get_texts()] == ["Tₛ = 40 ms", "Tₛ = 10 ms"]


def test_integral_surface_panels():
    lin, gsm, big = _run(1.0), _run(2.0), _run(3.0)
    fig = figs.integral_surface(lin, gsm, big)
    a1, a2 = fig.axes
    np.testing.assert_array_equal(a1.lines[2].get_ydata(), big.x1)
    np.testing.assert_array_equal(a2.lines[1].get_ydata(), gsm.s)
    np.testing.assert_allclose(a2.lines[3].get_ydata(), big.d / 10)
    assert legend_texts(a2) == ["d/10"] and len(legend_texts(a1)) == 3 and a2.get_ylabel() == "s"
