"""The going-digital chapter's figures (ehdob_core.figures.digital) on small synthetic data."""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
from matplotlib.figure import Figure

from ehdob_core import plotting
from ehdob_core.figures import digital as figs

from figure_support import legend_texts, same_color

SCHEMES = ("pid", "pid+dob", "gsmc", "dob+gsmc")


def fake_run(t, e, v, Ts=None, h=1e-5):
    """What the figures read of a SimResult: t, e, v, Ts, h."""
    return SimpleNamespace(t=np.asarray(t), e=np.asarray(e), v=np.asarray(v), Ts=Ts, h=h)


def test_spectral_radius_vs_Ts_draws_each_scheme_in_its_colour():
    Ts = np.array([1e-5, 1e-4, 1e-3])
    rho = {s: np.array([1.0, 1.0 + i, 2.0 + i]) for i, s in enumerate(SCHEMES)}
    Tc = {s: 1e-4 * (i + 1) for i, s in enumerate(SCHEMES)}
    fig = figs.spectral_radius_vs_Ts(Ts, rho, Tc)
    assert isinstance(fig, Figure) and len(fig.axes) == 1
    ax = fig.axes[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    assert "[ms]" in ax.get_xlabel() and "spectral radius" in ax.get_ylabel()
    curves = [ln for ln in ax.lines if ln.get_marker() == "o"]
    assert len(curves) == 4
    for ln, s in zip(curves, SCHEMES):
        np.testing.assert_allclose(ln.get_xydata(), np.column_stack([Ts * 1e3, rho[s]]))
        assert same_color(ln.get_color(), plotting.color(s))
    vlines = [ln for ln in ax.lines if ln.get_linestyle() == ":"]
    assert [ln.get_xdata()[0] for ln in vlines] == pytest.approx([Tc[s] * 1e3 for s in SCHEMES])
    gs = curves[SCHEMES.index("gsmc")]
    assert gs.get_linestyle() == "--" and gs.get_markerfacecolor() == "none"     # on top of DOB+GSMC
    assert legend_texts(ax) == [plotting.label(s) for s in SCHEMES]


def test_dob_held_vs_emulation():
    Ts = np.array([1e-4, 1e-3, 2e-3])
    held, emul = np.array([0.30, 0.32, 0.35]), np.array([0.28, 0.25, 0.2])
    fig = figs.dob_held_vs_emulation(Ts, held, emul, 0.29)
    ax = fig.axes[0]
    assert len(fig.axes) == 1 and ax.get_xscale() == "log"
    np.testing.assert_allclose(ax.lines[0].get_xydata(), np.column_stack([Ts * 1e3, held]))
    np.testing.assert_allclose(ax.lines[1].get_xydata(), np.column_stack([Ts * 1e3, emul]))
    assert same_color(ax.lines[0].get_color(), plotting.color("pid+dob"))
    assert ax.lines[2].get_ydata()[0] == 0.29
    assert legend_texts(ax) == ["held command (the plant's $v_k$)", "emulation of the continuous controller",
                                "continuous time"]
    assert ax.get_xlabel() == "sample time $T_s$ [ms]" and "[deg]" in ax.get_ylabel()


def test_critical_runs_four_panels():
    h, Ts = 1e-5, 2e-5
    t = np.arange(0, 0.01, h)
    e_lo, v_lo = 0.1 * np.ones_like(t), np.where(np.arange(t.size) // 2 % 2, 1.0, -1.0)
    e_hi = np.exp(t * 100)
    v_hi = v_lo * np.exp(t * 100)
    e_hi[-10:] = np.nan
    v_hi[-10:] = np.nan
    r_lo, r_hi = fake_run(t, e_lo, v_lo, Ts, h), fake_run(t, e_hi, v_hi, Ts, h)
    t_div = float(t[-11])
    pid = {f"{f} Tc, x": fake_run(t, np.full(t.size, f), v_lo) for f in (0.99, 1.03, 1.05)}
    fig = figs.critical_runs(r_lo, r_hi, t_div, pid, 0.99, 1.01)
    ax = np.array(fig.axes).reshape(2, 2)
    assert isinstance(fig, Figure) and len(fig.axes) == 4
    m = np.isfinite(e_hi)
    np.testing.assert_allclose(ax[0, 0].lines[1].get_xydata(), np.column_stack([t[m], np.abs(e_hi[m]) + 1e-6]))
    tk, vk = t[::2], v_hi[::2]                    # one value per sample
    mk = np.isfinite(vk) & (tk <= t_div)
    np.testing.assert_allclose(ax[0, 1].lines[1].get_xydata(), np.column_stack([tk[mk], np.abs(vk[mk])]))
    assert legend_texts(ax[0, 0]) == ["0.99 $T_c$", "1.01 $T_c$"]
    assert legend_texts(ax[1, 0]) == [f"{f} $T_c$, x" for f in (0.99, 1.03, 1.05)]
    assert ax[1, 0].get_ylim() == pytest.approx((1e-11, 1e6))
    for a in (ax[0, 0], ax[0, 1], ax[1, 0]):
        assert a.get_yscale() == "log" and a.get_xlabel() == "t [s]"
    assert ax[1, 1].get_xlabel() == "time after $t$ = 4 ms [ms]" and ax[1, 1].get_ylabel() == "$v$ [V]"


def test_sampled_relay():
    Ts = np.array([5e-6, 2e-5, 5e-5])
    rate, tv, amp = 0.5 / Ts, np.array([9e4, 3e4, 4e4]), np.array([0.3, 0.4, 1.5])
    t = np.arange(1.19, 1.21, 1e-5)
    traces = {T: fake_run(t, 0 * t, np.sign(np.sin(t / T)), T) for T in Ts}
    fig = figs.sampled_relay(Ts, rate, tv, amp, (1e5, 2e5, 0.1), 1.2e-4, traces)
    ax = fig.axes
    assert len(ax) == 4
    np.testing.assert_allclose(ax[0].lines[0].get_xydata(), np.column_stack([Ts * 1e6, rate]))
    np.testing.assert_allclose(ax[0].lines[1].get_ydata(), 1 / Ts)
    np.testing.assert_allclose(ax[1].lines[0].get_ydata(), tv)
    np.testing.assert_allclose(ax[2].lines[0].get_ydata(), amp)
    assert ax[0].get_yscale() == ax[1].get_yscale() == "log" and ax[2].get_yscale() == "linear"
    assert [a.get_xscale() for a in ax[:3]] == ["log"] * 3 and all(a.get_xlabel() == "$T_s$ [µs]" for a in ax[:3])
    assert "[1/s]" in ax[0].get_ylabel() and "[V]" in ax[1].get_ylabel() and "[V]" in ax[2].get_ylabel()
    assert [ln.get_xdata()[0] for ln in ax[0].lines if ln.get_linestyle() == "--"][-1] == pytest.approx(120.0)
    assert legend_texts(ax[3]) == ["$T_s$ = 5 µs", "$T_s$ = 20 µs", "$T_s$ = 50 µs"]
    m = (t >= 1.2) & (t <= 1.203)
    np.testing.assert_allclose(ax[3].lines[0].get_xdata(), (t[m] - 1.2) * 1e3)
    assert fig._suptitle.get_text().startswith("DOB+GSMC with a sampled relay")


def test_sigma_discretisation():
    Ts = np.array([1e-5, 2e-5, 4e-5])
    dy, ratio = np.array([1e-6, 2.5e-6, 5e-6]), np.array([1.0, 1.1, 2.3])
    fig = figs.sigma_discretisation(Ts, dy, ratio)
    ax = fig.axes
    assert len(ax) == 2
    np.testing.assert_allclose(ax[0].lines[0].get_xydata(), np.column_stack([Ts * 1e6, dy]))
    np.testing.assert_allclose(ax[0].lines[1].get_ydata(), [1e-6, 2e-6, 4e-6])      # slope 1 through the first
    np.testing.assert_allclose(ax[1].lines[0].get_ydata(), ratio)
    assert ax[0].get_xscale() == ax[0].get_yscale() == "log" and ax[1].get_xscale() == "log"
    assert legend_texts(ax[0]) == ["simulated", "slope 1"] and "[deg]" in ax[0].get_ylabel()
