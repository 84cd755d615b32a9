"""The measuring-the-state chapter's figures (ehdob_core.figures.measuring) on small synthetic data."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.figure import Figure

from ehdob_core import plotting
from ehdob_core.figures import measuring as figs

from figure_support import legend_texts, same_color

T = np.linspace(0.0, 2.0, 2001)


def run(scale=1.0, **extra):
    """What the figures read of a SimResult (t, e, v, d, d_hat, total_variation, rms)."""
    e, v = scale * np.sin(2 * np.pi * T), scale * np.cos(2 * np.pi * T)
    return SimpleNamespace(t=T, e=e, v=v, d=0.5 * v, d_hat=0.4 * v + extra.get("noise", 0.0),
                           total_variation=lambda t0, t1: 10.0 * scale, rms=lambda t0, t1: 0.1 * scale)


def test_line_style_drops_the_marker_and_checks_the_name():
    assert figs.line_style("exact") == dict(color="k", ls="-")
    with pytest.raises(ValueError, match="estimators"):
        figs.line_style("telepathy")


def test_svf_response_gain_and_phase_of_F():
    wf, w = 3000.0, np.logspace(1, 5, 50)
    F = wf**3 / (1j * w + wf) ** 3
    H = np.array([[(1j * w) ** i * F] for i in range(3)])
    fig = figs.svf_response(w, H, 200.0, 17000.0, wf)
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    gain, phase = fig.axes
    for i in range(3):
        np.testing.assert_allclose(gain.lines[i].get_ydata(), 20 * np.log10(np.abs(F)), atol=1e-9)
        np.testing.assert_allclose(phase.lines[i].get_ydata(), np.degrees(np.unwrap(np.angle(F))), atol=1e-7)
    assert gain.get_xscale() == "log" and gain.get_ylabel().endswith("[dB]") and phase.get_ylabel().endswith("[deg]")
    assert [ln.get_xdata()[0] for ln in gain.lines[3:]] == [200.0, 17000.0]
    assert gain.get_xlabel() == "$\\omega$ [rad/s]" and len(legend_texts(gain.get_legend())) == 3


def test_estimator_errors_one_panel_per_scheme_in_the_estimators_styles():
    runs = {("pid+dob", "exact"): run(1.0), ("pid+dob", "observer (default poles)"): run(2.0),
            ("dob+gsmc", "exact"): run(3.0)}
    fig = figs.estimator_errors(runs, {"pid+dob": ("exact", "observer (default poles)"), "dob+gsmc": ("exact",)})
    left, right = fig.axes
    np.testing.assert_allclose(left.lines[1].get_xydata(), np.column_stack([T, 2.0 * np.sin(2 * np.pi * T)]))
    assert same_color(left.lines[1].get_color(), figs.ESTIMATOR_STYLE["observer (default poles)"]["color"])
    assert left.get_title() == "PID+DOB" and right.get_title() == "DOB+GSMC"
    assert legend_texts(left.get_legend()) == ["exact", "observer (default poles)"] and "[deg]" in left.get_ylabel()


def test_stability_scan_symlog_and_scheme_colours():
    wf = np.logspace(0, 5, 6)
    max_re = {s: np.linspace(1.0, -1e-3, 6) * (i + 1) for i, s in enumerate(("pid", "pid+dob", "gsmc", "dob+gsmc"))}
    fig = figs.stability_scan(wf, max_re)
    ax = fig.axes[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "symlog"
    for ln, (s, y) in zip(ax.lines, max_re.items()):
        np.testing.assert_allclose(ln.get_xydata(), np.column_stack([wf, y]))
        assert same_color(ln.get_color(), plotting.color(s))
    assert [ln.get_linestyle() for ln in ax.lines[:4]] == ["-", "--", "-", ":"]
    assert legend_texts(ax.get_legend()) == [plotting.label(s) for s in max_re] and "[rad/s]" in ax.get_xlabel()


def test_ringing_windows_and_a_figure_legend():
    ring, exact = {s: run(5.0) for s in ("pid+dob", "dob+gsmc")}, {s: run(1.0) for s in ("pid+dob", "dob+gsmc")}
    fig = figs.ringing(ring, exact)
    left, right = fig.axes
    m = (T >= 1.0) & (T <= 1.25)
    np.testing.assert_allclose(left.lines[0].get_xydata(), np.column_stack([T[m], 5.0 * np.cos(2 * np.pi * T[m])]))
    assert right.lines[0].get_xdata().max() <= 1.010 and right.get_title() == "DOB+GSMC"
    assert legend_texts(fig.legends[0]) == ["$\\omega_f$ = 1.02 $\\omega_f^*$", "exact states"]
    assert left.get_ylabel() == "controller output $v$ [V]"


def test_noise_sweep_left_tv_of_pid_dob_right_noise_of_the_others():
    sig = np.array([1e-4, 1e-3, 1e-2])
    res = {("pid+dob", "exact"): dict(tv=sig * 1e4, vn=sig, clean=run(1.0)),
           ("dob+gsmc", "observer (10x faster)"): dict(tv=sig, vn=sig * 1e3, clean=run(1.0))}
    fig = figs.noise_sweep(sig, res, (1.0, 2.0))
    left, right = fig.axes
    np.testing.assert_allclose(left.lines[0].get_xydata(), np.column_stack([sig, sig * 1e4]))
    assert left.lines[1].get_ydata()[0] == 10.0                   # the clean TV, dotted
    np.testing.assert_allclose(right.lines[0].get_ydata(), sig * 1e3)
    assert right.lines[0].get_marker() == "x" and all(a.get_yscale() == "log" for a in (left, right))
    assert "[deg]" in left.get_xlabel() and "[V]" in right.get_ylabel()


def test_bandwidth_twin_axes_and_merged_legends():
    facs, alphas = np.array([1.02, 2.0, 10.0]), np.array([0.5, 1.0, 10.0])
    bw = dict(tv_clean=np.array([30.0, 20.0, 10.0]), tv_noisy=np.array([40.0, 35.0, 60.0]), rms=np.array([1, 2, 3.0]))
    ob = dict(vn=np.array([0.1, 0.5, 20.0]), rms=np.array([9.0, 3.0, 2.0]))
    fig = figs.bandwidth(facs, bw, alphas, ob, 1e-3, 1800.0, 12.0, 2.1)
    assert len(fig.axes) == 4                                      # two panels, each with a right axis
    left, right = fig.axes[:2]
    np.testing.assert_allclose(left.lines[1].get_ydata(), bw["tv_noisy"])
    np.testing.assert_allclose(fig.axes[3].lines[0].get_ydata(), ob["rms"])
    assert left.get_xscale() == left.get_yscale() == "log" and "1800 rad/s" in left.get_title()
    assert legend_texts(left.get_legend()) == ["TV($v$), no noise", "TV($v$), $\\sigma_n$ = 0.001 deg",
                                               "exact states, no noise", "RMS error (right)"]
    assert "RMS error, exact states" in legend_texts(right.get_legend())


def test_dhat_noise():
    r_c, r_n = run(1.0), run(1.0, noise=0.01)
    fig = figs.dhat_noise(r_c, r_n, 0.02)
    left, right = fig.axes
    m = (T >= 1.2) & (T <= 1.35)
    np.testing.assert_allclose(left.lines[1].get_xydata(), np.column_stack([T[m], r_c.d_hat[m]]))
    np.testing.assert_allclose(right.lines[0].get_ydata(), 0.01)
    assert [ln.get_ydata()[0] for ln in right.lines[1:]] == pytest.approx([0.02, -0.02])
    assert legend_texts(right.get_legend()) == ["$\\hat d$(noisy) $-$ $\\hat d$(clean)", "± predicted std"]
    assert right.get_xlabel() == "t − 1 s [ms]" and "[V]" in left.get_ylabel()
