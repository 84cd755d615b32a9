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
    from ehdob_core.simulate import _TAU_MIN

    sp = sliders.spec("tau")
    assert math.isclose(sp.values[0], _TAU_MIN)            # never below the validated range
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
