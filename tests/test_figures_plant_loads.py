"""The figures of Chapter 1 (ehdob_core.figures.plant_loads) draw exactly the data they are given."""
from __future__ import annotations

import control as ct
import matplotlib
import numpy as np

from ehdob_core import plant
from ehdob_core.figures import plant_loads as figs
from ehdob_core.params import PAPER

from figure_support import legend_texts


def test_bode_draws_magnitude_in_db_and_unwrapped_phase():
    w = np.logspace(0, 3, 40)
    fr_p, fr_n = (ct.frequency_response(plant.plant_tf(*p), w) for p in (PAPER.plant, PAPER.nominal))
    fig = figs.bode_actual_nominal(w, fr_p, fr_n)
    ax = fig.axes
    assert isinstance(fig, matplotlib.figure.Figure) and len(ax) == 2
    np.testing.assert_allclose(ax[0].lines[0].get_xydata(), np.column_stack([w, 20 * np.log10(fr_p.magnitude)]))
    np.testing.assert_allclose(ax[1].lines[1].get_ydata(), np.degrees(np.unwrap(fr_n.phase)))
    assert ax[0].get_xscale() == "log" and ax[1].get_xlabel() == r"$\omega$ [rad/s]"
    assert ax[0].get_ylabel() == "magnitude [dB, deg/V]" and ax[1].get_ylabel() == "phase [deg]"
    assert legend_texts(ax[0]) == [r"$G_p$ (actual)", r"$G_n$ (nominal)"]
    # the vertical lines sit at omega_h and omega_hn
    assert ax[0].lines[2].get_xdata()[0] == PAPER.omega_h and ax[0].lines[3].get_xdata()[0] == PAPER.omega_hn


def test_step_responses_two_panels_with_units():
    t = np.linspace(0, 1, 11)
    fig = figs.step_responses(t, t, 2 * t, t**2, 3 + t)
    a0, a1 = fig.axes
    np.testing.assert_array_equal(a0.lines[1].get_xydata(), np.column_stack([t, 2 * t]))
    np.testing.assert_array_equal(a1.lines[0].get_ydata(), t**2)
    np.testing.assert_array_equal(a1.lines[1].get_ydata(), 3 + t)
    assert a0.get_ylabel() == "angle $y$ [deg] for $u$ = 1 V" and "[deg/s]" in a1.get_ylabel()
    assert a0.get_xlabel() == a1.get_xlabel() == "t [s]"
    assert legend_texts(a0) == legend_texts(a1) == [r"$G_p$", r"$G_n$"] and a1.lines[1].get_linestyle() == "--"


def test_model_error_draws_the_magnitude_and_marks_the_peak():
    w = np.logspace(0, 3, 50)
    delta = (0.1 + 0.2j) * np.ones(50)
    fig = figs.model_error(w, delta, 95.0, 0.3)
    (ax,) = fig.axes
    np.testing.assert_allclose(ax.lines[0].get_xydata(), np.column_stack([w, np.abs(delta)]))
    assert ax.get_xscale() == "log" and ax.get_ylabel() == r"$|\Delta(j\omega)|$ [1]"
    np.testing.assert_array_equal(ax.lines[3].get_xydata(), [[95.0, 0.3]])
    assert legend_texts(ax) == [r"$\omega_h$", r"$\omega_{hn}$", "peak"]


def test_load_torques_panels_scale_and_legends():
    t = np.linspace(0, 1, 21)
    yd, yd1 = np.sin(t), np.cos(t)
    TQ = plant.load_torques(yd, yd1, -yd, PAPER)
    u_ff = 0.5 * np.cos(t)
    fig = figs.load_torques(t, yd, yd1, TQ, u_ff)
    a0, a1, a2 = fig.axes
    np.testing.assert_allclose(a0.lines[1].get_ydata(), yd1 / (2 * np.pi * PAPER.frequency))
    np.testing.assert_allclose(a1.lines[0].get_ydata(), TQ["T_f"])
    np.testing.assert_allclose(a1.lines[1].get_ydata(), u_ff * PAPER.K_t)
    np.testing.assert_allclose(a2.lines[2].get_ydata(), 1e3 * TQ["T_p"])          # mN·m
    assert a1.get_ylabel() == "torque [N·m]" and a2.get_ylabel() == "torque [mN·m]" and a2.get_xlabel() == "t [s]"
    assert legend_texts(a2) == ["$T_J$", "$T_d$", "$T_p$"] and legend_texts(a1)[0] == r"$T_f$"
