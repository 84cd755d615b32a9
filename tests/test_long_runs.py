"""Long horizons and the actuator (issue 17, items 7 and 4, package side)."""
import tracemalloc

import numpy as np
import pytest

import ehdob_core as eh
from ehdob_core import engines, gsmc
from ehdob_core.params import PAPER


@pytest.mark.parametrize("scheme,kw,step", [
    ("dob+gsmc", {}, 1e-3), ("dob+gsmc", dict(switch="eq"), 5e-4), ("pid+dob", dict(noise_std=1e-3, seed=2), 1e-3),
    ("pid+dob", dict(Ts=1e-3), 2e-3), ("dob+gsmc", dict(Ts=5e-5, switch="sat", phi=5.0), 2e-4),
])
def test_output_step_stores_every_nth_sample_of_the_same_run(scheme, kw, step):
    full = eh.simulate(scheme, 1.0, **kw)
    part = eh.simulate(scheme, 1.0, output_step=step, **kw)
    n = int(round(step / full.h))
    assert part.output_step == pytest.approx(step) and part.h == full.h
    np.testing.assert_array_equal(part.t, full.t[::n])
    for name in ("y", "v", "u", "d", "d_hat", "s", "w"):
        if getattr(full, name) is not None:
            np.testing.assert_array_equal(getattr(part, name), getattr(full, name)[::n], err_msg=name)


def test_chunks_do_not_change_a_run(monkeypatch):
    # the engines compute the reference and the noise per chunk of steps; tiny chunks must give the same run
    runs = [("dob+gsmc", dict(noise_std=1e-3, seed=4)), ("dob+gsmc", dict(switch="eq")),
            ("gsmc", dict(switch="sat", phi=2.0)), ("pid+dob", dict(Ts=5e-4, noise_std=1e-3, quantization=1e-3))]
    ref = [eh.simulate(s, 0.5, **kw) for s, kw in runs]
    monkeypatch.setattr(engines, "CHUNK", 777)
    for (s, kw), r in zip(runs, ref):
        np.testing.assert_array_equal(eh.simulate(s, 0.5, **kw).y, r.y)


def test_a_long_run_needs_little_memory():
    tracemalloc.start()
    try:
        r = eh.simulate("pid+dob", 30.0, output_step=0.01)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert r.t.size == 3001 and r.t[-1] == pytest.approx(30.0)
    assert peak < 25e6, f"{peak / 1e6:.1f} MB for 300 000 steps"         # every step stored: about 40 MB
    assert abs(r.rms(28, 30) - eh.simulate("pid+dob", 10.0).rms(8, 10)) < 1e-4   # the periodic steady state


def test_a_run_too_large_for_the_budget_is_refused_before_it_allocates():
    tracemalloc.start()
    try:
        with pytest.raises(eh.SimulationRefused, match=r"would store 1,000,000,001 samples .*MB.*output_step") as ei:
            eh.simulate("pid", 1e5)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert peak < 50e6 and ei.value.report.errors[0].topic == "memory"
    # the suggested output_step fits; so does a larger budget
    small = dict(max_bytes=10e6)
    with pytest.raises(eh.SimulationRefused, match="max_bytes") as ei:
        eh.simulate("dob+gsmc", 10.0, **small)
    step = float(str(ei.value).split("output_step=")[1].split(" s")[0])
    assert eh.simulate("dob+gsmc", 10.0, output_step=step, **small).t.size * 128 < 10e6
    with pytest.raises(ValueError, match="output_step"):
        eh.simulate("pid", 1.0, output_step=-1.0)


def test_the_actuator_range_is_a_documented_parameter_and_a_warning():
    row = next(r for r in eh.parameter_table() if r["symbol"] == "v_max")
    assert row["unit"] == "V" and "assumption" in row["source"] and PAPER.v_max == 10.0
    with pytest.raises(ValueError, match="v_max"):
        PAPER.replace(v_max=0.0)
    # the check computes v(0) exactly before simulating (the paper's DOB+GSMC kicks at t = 0)
    w = eh.check("dob+gsmc").warnings
    assert [p.topic for p in w] == ["actuator"] and w[0].value == pytest.approx(gsmc.initial_control(), rel=1e-12)
    r = eh.simulate("pid", 2.0)
    (p,) = r.problems
    assert p.topic == "actuator" and p.value == pytest.approx(r.max_abs(signal="v")) and p.value > PAPER.v_max
    # a warning, never a refusal, and the command is not clipped
    wide = eh.simulate("pid", 2.0, v_max=20.0)
    assert not wide.problems and np.array_equal(wide.v, r.v)
    assert not eh.simulate("pid", 2.0, x0=(0.0, 62.83185307179586, 0.0)).problems     # no kick: within range
