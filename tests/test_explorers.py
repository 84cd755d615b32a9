"""ehdob_core.sliders (one spec per slider) and ehdob_core.explorers (fast live explorers).

Sliders: the defaults are the paper's (read from the dataclass, not from the
module under test), the LQR default reproduces the paper's k, the ranges
respect the simulator's limits and the theory (q can exceed the friction
jump), the live readout and the kernel-free labels agree.

Explorers: each headless ``update`` draws what an independent computation
says (python-control frequency responses, a direct ``simulate`` call), the
figure is created once, the axis follows the Q-filter at small τ, and the
kernel-free HTML has one frame per grid point of the same slider spec.
"""
from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

import ehdob_core as eh
from ehdob_core import gsmc, sliders
from ehdob_core.params import PaperParams

FIELD_DEFAULTS = {f.name: f.default for f in dataclasses.fields(PaperParams)}


# =========================================================================== sliders
@pytest.mark.parametrize("name", ["tau", "q", "amplitude", "frequency", "K_a", "omega_h", "xi_h"])
def test_defaults_are_the_papers(name):
    assert sliders.spec(name).default == FIELD_DEFAULTS[name]


def test_lqr_default_reproduces_the_papers_k():
    q = (sliders.spec("lqr_q1").default, sliders.spec("lqr_q2").default, sliders.spec("lqr_q3").default)
    k = gsmc.lqr_gain(eh.PAPER, Q=q, R=sliders.spec("lqr_r").default)
    assert np.max(np.abs(np.asarray(k) - np.asarray(FIELD_DEFAULTS["k"]))) < 5e-5   # the printed digits


def test_tau_range_is_what_the_simulator_accepts_and_reads_in_ms():
    from ehdob_core.checks import TAU_MIN

    sp = sliders.spec("tau")
    assert math.isclose(sp.values[0], TAU_MIN)            # never below the validated range
    assert sp.values[-1] >= 10 * FIELD_DEFAULTS["tau"]
    assert sliders.format_value("tau", sp.values[0]) == "0.1 ms"     # not "0.0001" (issue 17)
    assert sliders.format_value("tau", FIELD_DEFAULTS["tau"]) == "15 ms"
    # log-spaced: neighbouring positions never more than a factor 2 apart
    assert np.all(np.diff(np.log(sp.values)) <= np.log(2) + 1e-12)


def test_q_range_lets_q_exceed_the_friction_jump():
    jump = 2 * FIELD_DEFAULTS["M_f0"] / FIELD_DEFAULTS["K_t"]      # max |d̃| (chapter 02)
    assert sliders.spec("q").hi > jump and sliders.spec("q").lo == 0


@pytest.mark.parametrize("name", sorted(set(sliders.SLIDERS) | {"k_preset"}))
def test_every_spec_is_consistent(name):
    sp = sliders.spec(name)
    pos = sp.positions()
    assert sp.snap(sp.default) == sp.default
    assert sp.position_in(sliders.frame_values(name), sp.default) is not None
    labels = [sp.format(v, unit=False) for v in pos]
    assert len(set(labels)) == len(labels), "two positions read the same"
    if sp.kind == "series":
        assert list(pos) == sorted(pos)
    if sp.kind == "linear":
        # the live readout (d3 format "<.p>" = python "<.p>g") equals the kernel-free label
        for v in pos:
            assert format(v, sp.readout_format + "g") == sp.format(v, unit=False), v
        assert pos[0] == sp.lo and math.isclose(pos[-1], sp.hi)
    ax = sliders.frame_axis(name)
    assert ax.values == sliders.frame_values(name)
    assert ax.labels == tuple(sp.format(v, unit=False) for v in ax.values) and ax.unit == sp.unit


@pytest.mark.parametrize("name", ["tau", "q", "Ts", "k_preset", "lqr_q1"])
def test_widget_value_is_si_and_readout_is_the_spec(name):
    sp = sliders.spec(name)
    w = sliders.widget(name)
    assert w.value == sp.default
    assert w.description == sp.description and w.style.description_width == "initial"
    if sp.kind == "linear":
        assert (w.min, w.max, w.step, w.continuous_update) == (sp.lo, sp.hi, sp.step, False)
    else:
        assert [lab for lab, _ in w.options] == list(sp.labels)
        assert [v for _, v in w.options] == list(sp.values)
        w.index = len(w.options) - 1
        assert w.value == sp.values[-1]


def test_widget_off_grid_value_becomes_a_position():
    w = sliders.widget("tau", 0.012)
    assert w.value == 0.012 and w.label == "12"
    with pytest.raises(ValueError, match="must be one of"):
        sliders.widget("Ts", 0.7)


def test_frame_values_subsets_keep_the_default():
    for n in range(1, 8):
        vals = sliders.frame_values("tau", n)
        assert len(vals) == min(n, len(sliders.spec("tau").frames))
        assert FIELD_DEFAULTS["tau"] in vals and set(vals) <= set(sliders.spec("tau").frames)
        assert list(vals) == sorted(vals)
    with pytest.raises(ValueError, match="positive integer"):
        sliders.frame_values("tau", 0)


def test_unknown_slider_suggests_the_name():
    with pytest.raises(ValueError, match="did you mean 'tau'"):
        sliders.spec("taus")
    with pytest.raises(TypeError):
        sliders.spec(3)


# =========================================================================== explorers
from ehdob_core import dob, explorers  # noqa: E402


@pytest.fixture(scope="module")
def dob_explorer():
    return explorers.DobTauExplorer()


@pytest.fixture(scope="module")
def gsmc_explorer():
    return explorers.GsmcExplorer()


@pytest.mark.parametrize("tau", [1e-4, 0.003, 0.015, 0.3])
def test_dob_explorer_matches_the_interconnected_loop(dob_explorer, tau):
    out = dob_explorer.update(tau=tau)
    w = dob_explorer.w
    sel = slice(None, None, 50)
    if tau >= 1e-3:
        _, g_dy = dob.loop_transfer_functions(params=eh.PAPER.replace(tau=tau))     # control.interconnect
        ref = np.squeeze(g_dy(1j * w[sel]))
        assert np.allclose(out["g_dy"][sel], ref, rtol=1e-6, atol=0)
    if tau <= 0.015:
        # low-frequency asymptote G_DY ≈ 6 K_an τ² s (chapter 02).  At τ = 0.1 ms the interconnected
        # state-space loop (terms in 1/τ⁴) is off by a few % there; Eq. (5) on Q(jω) is not.
        # (next terms: -(10/3)τs from 1 - Q, 2ξs/ω from G_p)
        w_lo = w[0]
        assert out["g_dy"][0] / (6 * eh.PAPER.K_an * tau**2 * 1j * w_lo) == pytest.approx(1, abs=1e-3 + 4 * tau * w_lo)
    assert np.allclose(out["Q"][sel], np.squeeze(dob.q_filter(tau)(1j * w[sel])), rtol=1e-12)
    assert out["small_gain"] == dob.small_gain_margin(eh.PAPER.replace(tau=tau))
    # the noise gain of Q G_n^-1 is C(4,3)/(K_an ω_hn² τ³) (chapter 02, exercise 1)
    p = eh.PAPER
    assert math.isclose(out["noise_gain"], 4 / (p.K_an * p.omega_hn**2 * tau**3), rel_tol=1e-9)
    # what is drawn is what was computed
    assert np.array_equal(dob_explorer.l_q.get_ydata(), np.abs(out["Q"]))
    assert sliders.format_value("tau", tau) in out["text"]
    # the numbers are the HTML readout above the image, not glyphs drawn into every PNG
    assert out["text"] not in [t.get_text() for t in dob_explorer.fig.texts]


@pytest.mark.parametrize("tau", [1e-4, 3e-4, 1e-3, 0.015])
def test_dob_explorer_keeps_the_roll_off_in_view(dob_explorer, tau):
    out = dob_explorer.update(tau=tau)
    lo, hi = dob_explorer.axes[0].get_xlim()
    assert hi == out["w_max"] >= 1e4 and hi >= 100 / tau
    in_view = dob_explorer.w <= hi
    # |Q| has fallen below 1e-5 inside the plotted range: the roll-off is visible
    assert np.min(np.abs(out["Q"][in_view])) < 1e-5


def test_explorer_figure_is_created_once_and_backgrounds_are_reused(dob_explorer):
    fig, lines = dob_explorer.fig, [len(a.lines) for a in dob_explorer.axes]
    dob_explorer.update(tau=0.015)
    n = dob_explorer.full_redraws
    for tau in (0.02, 0.03, 0.015, 0.05):          # same axis limits: blits only
        dob_explorer.update(tau=tau)
    assert dob_explorer.full_redraws == n
    assert dob_explorer.fig is fig and [len(a.lines) for a in dob_explorer.axes] == lines
    png = dob_explorer.update(tau=0.1)["png"]
    assert png.startswith(b"\x89PNG") and png != dob_explorer.update(tau=0.2)["png"]


def test_gsmc_explorer_matches_a_direct_simulation(gsmc_explorer):
    out = gsmc_explorer.update(lqr_q1=0.1, q=0.5)
    assert np.max(np.abs(np.asarray(out["k"]) - np.asarray(FIELD_DEFAULTS["k"]))) < 5e-5
    direct = eh.simulate("dob+gsmc", t_final=2.0, params=eh.PAPER.replace(k=out["k"], q=0.5))
    assert out["rms_late"] == pytest.approx(direct.rms(1.0, 2.0), rel=1e-12)
    # min/max decimation keeps the extremes of the simulated error
    assert gsmc_explorer.l_e.get_ydata().max() == pytest.approx(direct.e.max(), rel=1e-12)
    assert gsmc_explorer.l_e.get_ydata().min() == pytest.approx(direct.e.min(), rel=1e-12)
    assert np.allclose(out["poles"], np.linalg.eigvals(gsmc.closed_loop_matrix(eh.PAPER.replace(k=out["k"]))))


def test_gsmc_explorer_faster_poles_track_better_and_q_reuses_the_prediction(gsmc_explorer):
    slow = gsmc_explorer.update(lqr_q1=0.1, q=0.5)
    fast = gsmc_explorer.update(lqr_q1=1000.0)
    assert fast["rms_late"] < slow["rms_late"]                 # chapter 03's conclusion
    other_q = gsmc_explorer.update(q=2.0)
    assert other_q["e_pred"] is fast["e_pred"]                 # the prediction depends on k only
    assert other_q["rms_late"] != fast["rms_late"]


def test_gsmc_explorer_shows_a_failed_run_instead_of_raising(monkeypatch):
    ex = explorers.GsmcExplorer()

    def boom(*args, **kwargs):
        raise eh.SimulationDiverged("test divergence")

    monkeypatch.setattr(explorers, "simulate", boom)
    out = ex.update(q=3.0)
    assert out["ok"] is False and "diverged" in out["text"] and "test divergence" in ex.msg.get_text()
    assert len(ex.l_e.get_xdata()) == 0


def test_unknown_setting_is_a_type_error_with_a_suggestion(dob_explorer):
    with pytest.raises(TypeError, match="did you mean 'tau'"):
        dob_explorer.update(taus=0.01)
    with pytest.raises(ValueError, match="tau"):
        dob_explorer.update(tau=-1.0)


def test_widgets_drive_the_explorer(dob_explorer):
    ui = dob_explorer.ui
    slider = dob_explorer._controls["tau"]
    assert slider.value == dob_explorer.values["tau"] and slider.continuous_update is False
    before = dob_explorer._image.value
    slider.value = sliders.spec("tau").values[0]
    assert dob_explorer.values["tau"] == sliders.spec("tau").values[0]
    assert dob_explorer._image.value != before and "0.1 ms" in dob_explorer._readout.value
    # the readout, then the figure: the numbers sit above the image, where its title would be
    assert ui.children[-2] is dob_explorer._readout and ui.children[-1] is dob_explorer._image


def test_kernel_free_frames_follow_the_slider_specs(gsmc_explorer):
    from ehdob_core import kernel_free as kf

    grid = {"lqr_q1": (0.1, 10.0), "q": (0.0, 0.5)}
    saved = dict(gsmc_explorer.values)
    block = gsmc_explorer.kernel_free(grid)
    assert gsmc_explorer.values == saved
    assert len(block.frames) == 4 and [a.name for a in block.axes] == ["lqr_q1", "q"]
    assert block.axes[1].labels == ("0", "0.5") and block.axes[1].unit == "V"
    for point, frame in zip(kf.grid_points(block.axes), block.frames):
        assert f"q₁ = {sliders.format_value('lqr_q1', point['lqr_q1'])}" in frame.alt
        assert f"q = {sliders.format_value('q', point['q'])}" in frame.alt
    # one y-range per q₁: the two q frames of a gain share their axes, and so their pixel size
    assert 'data-ehdob-frames="4"' in block.html
    assert block.nbytes < kf.DEFAULT_BUDGET_BYTES


def test_dob_kernel_free_default_grid(dob_explorer):
    block = dob_explorer.kernel_free()
    assert block.axes[0].values == sliders.frame_values("tau")
    assert len({f.image for f in block.frames}) == len(block.frames)
    assert 'aria-valuetext="15 ms"' in block.html                  # starts at the paper's τ


def _pixels(png: bytes) -> np.ndarray:
    import io

    import PIL.Image

    return np.asarray(PIL.Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


@pytest.mark.parametrize("make, far, near", [
    (explorers.dob_tau_explorer, dict(tau=1e-4), dict(tau=0.05)),
    (explorers.gsmc_explorer, dict(lqr_q1=100.0, q=0.5), dict(lqr_q1=0.01, q=4.0)),
])
def test_a_redrawn_background_looks_like_a_first_draw(make, far, near):
    # a jump to new axis limits redraws the background with the titles and legends stamped from
    # their kept pixels (plotting.TextStamps): the picture must be the one a fresh figure draws
    ex = make()
    ex.update(**far)
    n = ex.full_redraws
    jumped = _pixels(ex.update(**near)["png"])
    assert ex.full_redraws == n + 1                        # the jump did redraw the background
    fresh = _pixels(make(**near).update()["png"])           # first draw of a new explorer: no stamps
    assert jumped.shape == fresh.shape
    differ = np.any(jumped != fresh, axis=2)
    assert not differ.any(), f"{differ.sum()} pixels differ (rows {np.unique(np.nonzero(differ)[0])[:10]})"


def test_the_dob_explorer_draws_every_frequency_axis_before_the_first_move():
    # a τ move to a new frequency decade would wait for a full draw; the live view draws all three first
    ex = explorers.dob_tau_explorer()
    ex.ui
    n = ex.full_redraws
    assert n == len({ex._w_max(t) for t in sliders.spec("tau").values})
    for tau in (sliders.spec("tau").values[0], 0.003, sliders.spec("tau").values[-1], eh.PAPER.tau):
        ex.update(tau=tau)
    assert ex.full_redraws == n                     # every move a blit
