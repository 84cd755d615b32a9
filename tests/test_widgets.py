"""The tuning dashboard (ehdob_core.widgets) driven headless.

The update function must run without a display for valid and unsafe settings,
return a warning status (never raise) when the theory says a setting is
unsafe, and report the same metrics as a direct ``simulate`` call.
"""
from __future__ import annotations

import numpy as np
import pytest

import ehdob_core as eh
from ehdob_core import PAPER, SCHEMES, dob, gsmc
from ehdob_core import widgets as W
from ehdob_core.widgets import DASHBOARD_H, TuningDashboard, decimate_minmax, run_metrics

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
METRIC_KEYS = ("rms_e", "max_e", "rms_e_late", "tv_v", "max_v", "switching_rate", "max_d_tilde")


@pytest.fixture(scope="module")
def dash():
    d = TuningDashboard()
    d.update()            # warm-up (numba, first model assembly)
    return d


def _reset(d, **settings):
    base = dict(W.DEFAULT_SETTINGS)
    base.update(settings)
    return d.update(**base)


# ----------------------------------------------------------------------------- valid settings
def test_update_runs_headless_and_renders_png(dash):
    out = _reset(dash)
    assert out["status"] == "ok", out["message"]
    assert set(out["metrics"]) == set(W.DEFAULT_SETTINGS["schemes"])
    assert not out["problems"]
    assert dash.png.startswith(PNG_SIGNATURE) and len(dash.png) > 5000
    assert set(out["timing"]) == {"simulate", "draw", "total"}
    assert out["k"] == PAPER.k
    # the sliding poles reported are those of A_n − b_n k (Eq. (18))
    np.testing.assert_allclose(np.sort_complex(out["sliding_poles"]),
                               np.sort_complex(np.linalg.eigvals(gsmc.closed_loop_matrix(PAPER))))
    html = dash.status_html(out) + dash.metrics_html(out)
    assert "Unsafe" not in html and "DOB+GSMC" in html


@pytest.mark.parametrize("scheme", SCHEMES)
def test_metrics_equal_direct_simulation(dash, scheme):
    """Dashboard metrics = metrics of simulate() called directly with the same settings."""
    k30 = tuple(gsmc.place_gain(PAPER, (-30.0, -40.0, -50.0)))
    out = _reset(dash, schemes=SCHEMES, tau=0.02, q=1.0, k_preset="poles-30", amplitude=8.0, frequency=1.5)
    assert out["status"] == "ok", out["message"]
    np.testing.assert_allclose(out["k"], k30, rtol=1e-12)
    res = eh.simulate(scheme, 2.0, h=DASHBOARD_H, tau=0.02, q=1.0, k=k30, amplitude=8.0, frequency=1.5)
    got = out["metrics"][scheme]
    assert got["rms_e"] == pytest.approx(res.rms(), rel=1e-9)
    assert got["max_e"] == pytest.approx(res.max_abs(), rel=1e-9)
    assert got["rms_e_late"] == pytest.approx(res.rms(1.0, 2.0), rel=1e-9)
    assert got["tv_v"] == pytest.approx(res.total_variation(signal="v"), rel=1e-9)
    assert got["max_v"] == pytest.approx(res.max_abs(signal="v"), rel=1e-9)
    assert got["switching_rate"] == pytest.approx(res.switching_rate(), rel=1e-9, abs=1e-12)
    if "gsmc" in scheme:
        d_tilde = res.d - res.d_hat if res.d_hat is not None else res.d
        assert got["max_d_tilde"] == pytest.approx(np.max(np.abs(d_tilde)), rel=1e-9)
    else:
        assert got["max_d_tilde"] is None
    # the plotted traces are the decimated simulated arrays
    t_plot, e_plot = dash.lines[scheme]["e"].get_data()
    t_ref, e_ref = decimate_minmax(res.t, res.e, dash.max_points)
    np.testing.assert_allclose(t_plot, t_ref)
    np.testing.assert_allclose(e_plot, e_ref, rtol=1e-9, atol=1e-12)
    assert len(t_plot) <= dash.max_points


def test_simulate_kwargs_reproduce_dashboard(dash):
    out = _reset(dash, tau=0.03, q=0.8, switch="sat", phi=20.0, schemes=("dob+gsmc",))
    kw = dash.simulate_kwargs("dob+gsmc")
    res = eh.simulate("dob+gsmc", **kw)
    assert out["metrics"]["dob+gsmc"] == pytest.approx(run_metrics(res))
    assert kw["switch"] == "sat" and kw["phi"] == 20.0 and kw["params"].tau == 0.03


def test_figure_is_updated_in_place(dash):
    _reset(dash)
    fig, lines = dash.fig, dash.lines["pid+dob"]["e"]
    before = np.array(lines.get_ydata(), copy=True)
    dash.update(tau=0.05)
    assert dash.fig is fig and dash.lines["pid+dob"]["e"] is lines
    after = np.asarray(lines.get_ydata())
    assert before.shape != after.shape or not np.allclose(before, after)
    n = dash.full_redraws
    dash.update(tau=0.05)          # same settings again: cached, blitted, no full redraw
    assert dash.full_redraws == n


def test_tau_move_does_not_resimulate_unaffected_schemes(monkeypatch):
    d = TuningDashboard(schemes=SCHEMES)
    d.update()
    calls = []
    real = W.simulate
    monkeypatch.setattr(W, "simulate", lambda scheme, **kw: calls.append(scheme) or real(scheme, **kw))
    d.update(tau=0.021)
    assert sorted(calls) == ["dob+gsmc", "pid+dob"]
    calls.clear()
    d.update(q=0.9)
    assert sorted(calls) == ["dob+gsmc", "gsmc"]


# ----------------------------------------------------------------------------- unsafe settings
def test_non_hurwitz_k_gives_warning_not_exception(dash):
    k_bad = (-0.3, 0.2207, 0.0997)
    assert not gsmc.check_theorem1(PAPER.replace(k=k_bad)).hurwitz      # the theory says unsafe
    out = _reset(dash, schemes=SCHEMES, k_preset="manual", k1=k_bad[0], k2=k_bad[1], k3=k_bad[2])
    assert out["status"] == "warning"
    for sch in ("gsmc", "dob+gsmc"):
        assert sch not in out["metrics"]
        assert any("Theorem 1" in m for m in out["problems"][sch]), out["problems"]
        assert all(len(line.get_xdata()) == 0 for line in dash.lines[sch].values())   # not plotted
    assert {"pid", "pid+dob"} <= set(out["metrics"])         # the others still are
    assert "Theorem 1" in out["message"]
    assert "Unsafe" in dash.status_html(out)
    # the preset of the same kind
    out = _reset(dash, k_preset="unstable")
    assert out["status"] == "warning" and "dob+gsmc" in out["problems"]


def test_tau_failing_small_gain_gives_warning(dash):
    """With a larger model error some τ fail ‖QΔ‖∞ < 1 (found with tau_robust_range)."""
    mismatch = dict(omega_h=50.0)
    p = PAPER.replace(**mismatch)
    taus, margins = dob.tau_robust_range(p, np.geomspace(1e-3, 1e-1, 25))
    assert np.any(margins >= 1) and np.any(margins < 1)
    tau_bad = float(taus[margins >= 1][0])
    tau_good = float(taus[margins < 0.9][-1])
    out = _reset(dash, schemes=SCHEMES, tau=tau_bad, **mismatch)
    assert out["status"] == "warning"
    for sch in ("pid+dob", "dob+gsmc"):
        assert sch not in out["metrics"]
        assert any("small-gain" in m for m in out["problems"][sch])
        assert out["small_gain"][sch] == pytest.approx(dob.small_gain_margin(p.replace(tau=tau_bad)))
    assert {"pid", "gsmc"} <= set(out["metrics"])
    out = _reset(dash, schemes=SCHEMES, tau=tau_good, **mismatch)
    assert "pid+dob" in out["metrics"] and "dob+gsmc" in out["metrics"], out["message"]
    # force=True skips the sufficient test; whatever happens, nothing raises
    out = _reset(dash, schemes=("pid+dob",), tau=tau_bad, force=True, **mismatch)
    assert ("pid+dob" in out["metrics"] and out["notes"].get("pid+dob")) or out["problems"].get("pid+dob")


def test_sample_time_too_long_gives_warning(dash):
    Ts_bad = next(ts for ts in (2e-3, 5e-3, 1e-2) if eh.sampled_spectral_radius("pid", ts) >= 1)
    out = _reset(dash, schemes=("pid",), Ts=Ts_bad)
    assert out["status"] == "warning"
    assert "sampling too slow" in out["problems"]["pid"][0]
    Ts_ok = 1e-3
    assert eh.sampled_spectral_radius("pid", Ts_ok) < 1
    out = _reset(dash, schemes=("pid",), Ts=Ts_ok)
    assert out["status"] == "ok", out["message"]
    res = eh.simulate("pid", 2.0, Ts=Ts_ok, h=DASHBOARD_H)
    assert out["metrics"]["pid"]["rms_e"] == pytest.approx(res.rms(), rel=1e-9)


def test_divergence_is_reported(dash, monkeypatch):
    def boom(scheme, **kw):
        raise eh.SimulationDiverged(f"{scheme}: |y| exceeded the limit")
    monkeypatch.setattr(W, "simulate", boom)
    out = _reset(dash, amplitude=7.77)            # new settings for every scheme: not in the cache
    assert out["status"] == "warning"
    assert all("diverged" in out["problems"][s][0] for s in W.DEFAULT_SETTINGS["schemes"])
    assert not out["metrics"]


@pytest.mark.parametrize("settings, needle", [
    (dict(tau=-0.01), "invalid settings"),
    (dict(switch="sat", phi=0.0), "phi"),
    (dict(schemes=("nope",)), "unknown scheme"),
    (dict(k_preset="nope"), "unknown k preset"),
    (dict(k_preset="poles", pole_zeta=1.5), "damping ratio"),
    (dict(switch="eq", Ts=1e-4), "continuous-time"),
    (dict(tau="fast"), "setting tau must be a finite real number"),
    (dict(Ts="slow"), "setting Ts must be None"),
    (dict(t_final=-1.0), "t_final"),
    (dict(h=1.0), "integration step"),
])
def test_invalid_values_give_warning(dash, settings, needle):
    out = _reset(dash, **settings)
    assert out["status"] == "warning"
    assert needle in out["message"], out["message"]
    assert dash.status_html(out) and dash.metrics_html(out)      # the HTML views cope too


def test_unknown_setting_name_raises(dash):
    with pytest.raises(ValueError, match="unknown setting"):
        dash.update(bogus=1)
    with pytest.raises(ValueError, match="unknown setting"):
        TuningDashboard(bogus=1)


# ----------------------------------------------------------------------------- widgets
def test_widget_callbacks_never_raise(monkeypatch):
    pytest.importorskip("ipywidgets")
    d = TuningDashboard()
    ui = d.ui                                      # builds the widgets, runs the first update
    assert bytes(d._image.value).startswith(PNG_SIGNATURE)
    assert "ehdob-dash-ok" in d._status.value
    d._w["k_preset"].value = "unstable"            # a user picks an unsafe gain
    assert "Unsafe" in d._status.value and "Theorem 1" in d._status.value
    assert d._pole_box.layout.display == "none"
    d._w["k_preset"].value = "poles"
    assert d._pole_box.layout.display == ""
    d._w["pole_omega"].value = 50.0               # a position of the pole_omega slider (ehdob_core.sliders)
    assert d.last["k_label"].startswith("poles")
    d._scheme_boxes["gsmc"].value = True
    assert "gsmc" in d.last["settings"]["schemes"]

    def broken(settings):
        raise RuntimeError("unexpected bug")
    monkeypatch.setattr(d, "_update", broken)
    d._w["q"].value = 1.5                          # must not raise out of the callback
    assert "The update failed" in d._status.value and "unexpected bug" in d._status.value
    monkeypatch.undo()
    d._reset()
    assert d.last["settings"]["k_preset"] == "paper" and d.last["status"] == "ok"
    assert ui is d.ui


# ----------------------------------------------------------------------------- helpers
def test_decimate_minmax_keeps_extremes():
    t = np.linspace(0, 1, 100_001)
    x = np.sign(np.sin(2 * np.pi * 5000 * t)) + 0.1 * t        # a fast relay
    td, xd = decimate_minmax(t, x, 2000)
    assert len(td) <= 2000
    assert xd.max() == x.max() and xd.min() == x.min()
    assert np.all(np.diff(td) >= 0)
    short = np.arange(10.0)
    assert decimate_minmax(short, short, 2000)[1] is short


def test_k_presets_resolve_as_documented():
    k, _ = W.resolve_k({"k_preset": "paper"})
    assert k == PAPER.k
    k, _ = W.resolve_k({"k_preset": "lqr"})
    np.testing.assert_allclose(k, gsmc.lqr_gain(PAPER, (0.1, 0.0, 0.0), 1.0))
    k, _ = W.resolve_k({"k_preset": "poles-30"})
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(gsmc.closed_loop_matrix(PAPER, k)).real),
                               [-50.0, -40.0, -30.0], rtol=1e-8)
    st = dict(W.DEFAULT_SETTINGS, k_preset="poles", pole_omega=20.0, pole_zeta=0.6, pole_p3=80.0)
    k, label = W.resolve_k(st)
    eig = np.sort_complex(np.linalg.eigvals(gsmc.closed_loop_matrix(PAPER, k)))
    np.testing.assert_allclose(eig, np.sort_complex(W.poles_from_settings(20.0, 0.6, 80.0)), rtol=1e-8)
    assert "poles" in label
    st = dict(W.DEFAULT_SETTINGS, k_preset="lqr-custom", lqr_q1=1.0, lqr_q2=0.1, lqr_q3=1e-4, lqr_r=0.5)
    np.testing.assert_allclose(W.resolve_k(st)[0], gsmc.lqr_gain(PAPER, (1.0, 0.1, 1e-4), 0.5))
    assert not gsmc.check_theorem1(PAPER.replace(k=W.resolve_k({"k_preset": "unstable"})[0])).ok


@pytest.mark.parametrize("name,value", [("schemes", None), ("schemes", 5), ("pole_zeta", "x"), ("tau", None),
                                        ("Ts", "fast"), ("q", float("nan")), ("force", "yes")])
def test_bad_setting_values_warn_and_name_the_setting(dash, name, value):
    before = dict(dash.settings)
    out = dash.update(**{name: value})
    assert out["status"] == "warning" and f"setting {name}" in out["message"]
    assert dash.settings[name] == before[name]          # the previous value is kept


# ----------------------------------------------------------------------------- one source, the book's figure
def test_controls_are_built_from_the_slider_specs():
    """Every dashboard control with a spec in ehdob_core.sliders has exactly the spec's range or positions."""
    pytest.importorskip("ipywidgets")
    from ehdob_core import sliders

    d = TuningDashboard()
    d.ui
    with_spec = [name for name in d._w if name in sliders.SLIDERS or name == "k_preset"]
    assert {"tau", "q", "phi", "pole_omega", "Ts", "k_preset", "amplitude", "omega_h"} <= set(with_spec)
    for name in with_spec:
        sp, w = sliders.spec(name), d._w[name]
        assert w.description == sp.description, name
        if sp.kind == "linear":
            assert (w.min, w.max, w.step) == (sp.lo, sp.hi, sp.step), name
        else:
            assert [v for _, v in w.options] == list(sp.values), name
    # the captions are never cut off: they get the room they need
    assert all(w.style.description_width == "initial" for n, w in d._w.items() if hasattr(w, "style")
               and n not in ("k1", "k2", "k3", "force"))
    assert "simulator default" in d._w["h"].options[0][0] and d._w["h"].layout.width == d._w["tau"].layout.width
    assert "ω_p" in d._w["pole_omega"].description and d.view._YLABELS["s"] == "s (deg)"


def test_actuator_range_is_drawn_and_listed(dash):
    out = _reset(dash)
    assert set(out["warnings"]) == set(W.DEFAULT_SETTINGS["schemes"])       # every paper scheme exceeds ±v_max
    ax_v = dash.view.axes["v"]
    levels = sorted(ln.get_ydata()[0] for ln in ax_v.get_lines() if ln.get_linestyle() == "--")
    assert levels == [-PAPER.v_max, PAPER.v_max]
    text = dash.view._actuator_text.get_text()
    assert text.count("beyond the actuator range") == 3 and f"{out['metrics']['dob+gsmc']['max_v']:.3g} V" in text
    html = dash.status_html(out) + dash.metrics_html(out)
    assert "ehdob-dash-actuator" in html and "#777" not in html and "#666" not in html
    quiet = _reset(dash, amplitude=2.0, schemes=("pid+dob",))               # a small reference stays in range
    assert not quiet["warnings"] and dash.view._actuator_text.get_text() == ""


def test_display_is_live_widgets_in_jupyter_and_a_picture_elsewhere(monkeypatch):
    pytest.importorskip("ipywidgets")
    import IPython.display

    shown = []
    monkeypatch.setattr(IPython.display, "display", lambda *objs, **kw: shown.extend(objs))
    d = TuningDashboard()
    monkeypatch.setenv("EHDOB_KERNEL_FREE", "always")           # the book build: no kernel behind the page
    d._ipython_display_()
    (img,) = shown
    assert isinstance(img, IPython.display.Image) and img.data.startswith(PNG_SIGNATURE)
    assert d._ui is None                                        # no widget state ends up in the book
    shown.clear()
    monkeypatch.setenv("EHDOB_KERNEL_FREE", "never")            # a Jupyter server
    d._ipython_display_()
    assert shown[0] is d.ui and isinstance(shown[1], IPython.display.Javascript)


def _background_vs_plain_draw(d):
    """(background of the dashboard's last update, the same figure drawn the plain matplotlib way)."""
    view, canvas = d.view, d.view.fig.canvas
    canvas.restore_region(view._bg)
    kept = np.array(canvas.buffer_rgba(), copy=True)
    dynamic = [ln for L in view.lines.values() for ln in L.values()] + view._dyn_texts
    for a in dynamic:
        a.set_visible(False)
    canvas.draw()                                   # everything drawn the ordinary way
    for a in dynamic:
        a.set_visible(True)
    return kept, np.asarray(canvas.buffer_rgba())


def test_a_redrawn_background_looks_like_a_plain_draw():
    # new axis limits redraw the background: in full with the titles, axis labels and legend labels
    # stamped from their kept pixels (plotting.TextStamps), or only the axes whose limits changed.
    # Either way the background must be, pixel for pixel, a plain matplotlib draw of the same figure.
    d = TuningDashboard()
    _reset(d, tau=5e-4)
    full, partial = d.full_redraws, d.partial_redraws
    moves = [dict(tau=t) for t in (0.03, 0.002, 0.01, 0.0008, 0.05)]
    moves += [dict(tau=0.01, schemes=("pid", "dob+gsmc")), dict(k_preset="poles-30"), dict(amplitude=20.0)]
    for m in moves:
        _reset(d, **m)
        kept, plain = _background_vs_plain_draw(d)
        differ = np.any(kept != plain, axis=2)
        assert not differ.any(), f"{m}: {differ.sum()} pixels differ"
    assert d.full_redraws > full                    # both kinds of redraw were exercised
    assert d.partial_redraws > partial


def test_kept_status_text_pixels_draw_the_same_picture(monkeypatch):
    """The dashboard's status texts from kept pixels (plotting.TextPixels): the PNG a plain draw of them makes."""
    class Plain:
        def __init__(self, fig):
            self.fig = fig

        def draw(self, artist):
            self.fig.draw_artist(artist)

        def clear(self):
            pass

    kept, plain = TuningDashboard(), TuningDashboard()
    plain.view._text_pixels = Plain(plain.view.fig)
    moves = [{}, dict(tau=0.02), dict(tau=0.03), dict(tau=0.02), dict(q=0.9), dict(q=0.5),
             dict(amplitude=2.0), dict(amplitude=30.0, tau=0.015)]
    for m in moves:
        a, b = kept.update(**m), plain.update(**m)
        assert a["warnings"] == b["warnings"]
        assert np.array_equal(np.asarray(kept.view.fig.canvas.buffer_rgba()),
                              np.asarray(plain.view.fig.canvas.buffer_rgba())), m
    assert kept.view._text_pixels.hits > 0
