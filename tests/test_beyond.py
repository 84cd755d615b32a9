"""ehdob_core.digital and ehdob_core.montecarlo (issue #8, chapters 06-09)."""
import numpy as np
import pytest

import ehdob_core as eh
from ehdob_core import digital as dg, montecarlo as mc, dob, gsmc
from ehdob_core.params import PAPER

TOL_DEG = 1e-3          # the simulator's accuracy claim (tests/test_simulate.py)


# ---------------------------------------------------------------------------
# montecarlo
# ---------------------------------------------------------------------------
def test_draws_are_reproducible_and_seed_dependent():
    a, b = mc.draw_plants(30, seed=5), mc.draw_plants(30, seed=5)
    assert a == b
    assert mc.draw_plants(30, seed=6) != a
    assert mc.draw_plants(10, seed=5) == a[:10]           # a shorter sweep is a prefix


def test_spreads_are_respected_and_only_the_drawn_fields_change():
    spread = {"K_a": 0.2, "omega_h": 0.2, "xi_h": 0.2, "M_f0": 0.5}
    plants = mc.draw_plants(400, seed=1, spread=spread)
    fac = mc.plant_factors(plants)
    assert set(fac) == set(spread)
    for name, w in spread.items():
        assert np.all(np.abs(fac[name] - 1) <= w)
        assert np.ptp(fac[name]) > 1.9 * w                # uniform: the interval is filled
        assert abs(np.mean(fac[name]) - 1) < 0.1 * w      # and centred
    assert all(p.replace(**{k: getattr(PAPER, k) for k in spread}) == PAPER for p in plants)
    # independent parameters
    assert abs(np.corrcoef(fac["K_a"], fac["omega_h"])[0, 1]) < 0.2


def test_draw_validation():
    with pytest.raises(ValueError, match="spread names"):
        mc.draw_plants(3, spread={"K_an": 0.1})            # the nominal model is not uncertain
    with pytest.raises(ValueError, match="half-width"):
        mc.draw_plants(3, spread={"K_a": 1.0})
    with pytest.raises(ValueError, match="n"):
        mc.draw_plants(0)
    with pytest.raises(TypeError):
        mc.draw_plants(3, seed=1.5)


def test_run_monte_carlo_shapes_statuses_and_reproducibility():
    plants = mc.draw_plants(3, seed=2) + [PAPER.replace(omega_h=0.4 * PAPER.omega_h)]   # last: PID+DOB unstable
    res = mc.run_monte_carlo(["pid", "pid+dob", "dob+gsmc"], plants, progress=False)
    assert res.rms.shape == res.max_abs.shape == res.max_v.shape == res.status.shape == (3, 4)
    assert res.small_gain.shape == (4,) and res.small_gain_outer.shape == (3, 4)
    assert np.all(np.isnan(res.small_gain_outer[0])) and np.all(np.isfinite(res.small_gain_outer[1:]))
    i = res.index("pid+dob")
    assert res.status[i, 3] == mc.UNSTABLE and np.isnan(res.rms[i, 3]) and ("pid+dob", 3) in res.messages
    assert res.small_gain[3] >= 1 and res.small_gain_outer[i, 3] >= 1
    assert np.all(res.status[:, :3] == mc.OK)
    assert res.failed("pid+dob").tolist() == [False, False, False, True]
    # the metrics are those of eh.simulate
    r = eh.simulate("dob+gsmc", params=plants[1])
    assert res.rms[res.index("dob+gsmc"), 1] == r.rms(0, 2)
    again = mc.run_monte_carlo(["pid", "pid+dob", "dob+gsmc"], plants, progress=False)
    assert np.array_equal(again.rms, res.rms, equal_nan=True)
    rows = res.summary()
    assert [r_["scheme"] for r_ in rows] == ["pid", "pid+dob", "dob+gsmc"] and rows[1]["unstable"] == 1


def test_run_monte_carlo_raises_on_bad_options_instead_of_recording_them():
    with pytest.raises(ValueError, match="switch"):
        mc.run_monte_carlo(["dob+gsmc"], mc.draw_plants(2), progress=False, switch="relay")
    with pytest.raises(ValueError, match="scheme"):
        mc.run_monte_carlo(["lqr"], mc.draw_plants(2), progress=False)


def test_outer_small_gain_reduces_to_the_inner_one_and_is_sufficient():
    assert np.isclose(mc.outer_small_gain(PAPER.replace(k=(0.0, 0.0, 0.0)), "dob+gsmc"),
                      dob.small_gain_margin(PAPER), rtol=1e-12)
    # theorem: loop without DOB stable and outer number < 1  =>  loop with DOB stable
    plants = mc.draw_plants(40, seed=3, spread={"K_a": 0.6, "omega_h": 0.6, "xi_h": 0.6})
    res = mc.run_monte_carlo(["pid", "pid+dob"], plants, progress=False)
    ok_pid = res.status[0] == mc.OK
    passes = res.small_gain_outer[1] < 1
    assert np.all(res.status[1][ok_pid & passes] == mc.OK)
    with pytest.raises(ValueError):
        mc.outer_small_gain(PAPER, "pid")


# ---------------------------------------------------------------------------
# digital
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("scheme,Ts", [("pid", 2e-3), ("pid+dob", 1e-3), ("gsmc", 1e-4), ("dob+gsmc", 6e-5)])
def test_zoh_controller_reproduces_the_package(scheme, Ts):
    a = eh.simulate(scheme, Ts=Ts)
    b = dg.simulate_sampled(scheme, Ts)
    assert np.allclose(a.t, b.t)
    assert np.max(np.abs(a.y - b.y)) <= TOL_DEG
    assert np.max(np.abs(a.v - b.v)) <= 1e-3
    assert np.isclose(dg.spectral_radius(scheme, Ts), eh.sampled_spectral_radius(scheme, Ts), rtol=1e-12)


def test_zoh_of_sigma_is_forward_euler_and_tustin_adds_the_direct_term():
    Ts = 1e-4
    z = dg.sampled_controller("dob+gsmc", Ts, "zoh")
    e = dg.sampled_controller("dob+gsmc", Ts, "zoh", sigma_method="euler")
    t = dg.sampled_controller("dob+gsmc", Ts, "zoh", sigma_method="tustin")
    for m1, m2 in ((z.A, e.A), (z.B, e.B), (z.C, e.C), (z.D, e.D)):
        assert np.allclose(m1, m2, rtol=1e-12, atol=1e-12)
    g = np.asarray(PAPER.c) @ gsmc.closed_loop_matrix(PAPER)
    i_s = list(t.output_labels).index("s")
    assert np.allclose(t.D[i_s, :3] - e.D[i_s, :3], Ts / 2 * g)
    assert np.isclose(dg.critical_sample_time("dob+gsmc", "zoh", sigma_method="tustin"),
                      eh.critical_sample_time("dob+gsmc"), rtol=2e-4)       # both bisect to rtol 1e-4


def test_euler_and_tustin_differ_and_converge_as_Ts_shrinks():
    # a smooth switch (wide boundary layer) makes the comparison deterministic in Ts
    diffs = []
    for Ts in (8e-5, 4e-5, 2e-5):
        a = dg.simulate_sampled("dob+gsmc", Ts, switch="sat", phi=50.0, sigma_method="euler")
        b = dg.simulate_sampled("dob+gsmc", Ts, switch="sat", phi=50.0, sigma_method="tustin")
        diffs.append(np.max(np.abs(a.y - b.y)))
    assert all(d > 0 for d in diffs)
    assert diffs[0] > diffs[1] > diffs[2]
    assert diffs[2] < diffs[0] / 2               # Ts / 4 at least halves the difference


def test_pre_check_bypass_and_divergence():
    Tc = eh.critical_sample_time("gsmc")
    with pytest.raises(ValueError, match="check_stability"):
        dg.simulate_sampled("gsmc", 1.02 * Tc)
    with pytest.raises(eh.SimulationDiverged):
        dg.simulate_sampled("gsmc", 1.02 * Tc, check_stability=False)
    r = dg.simulate_sampled("gsmc", 1.02 * Tc, check_stability=False, allow_divergence=True)
    t_div = r.options["diverged_at"]
    assert 0 < t_div < 2.0 and np.all(np.isnan(r.y[r.t > t_div + r.h]))
    assert dg.simulate_sampled("gsmc", 0.98 * Tc).options["diverged_at"] is None


def test_simulated_critical_sample_time_matches_the_eigenvalues():
    Tc = eh.critical_sample_time("gsmc")
    Ts_sim = dg.critical_sample_time_by_simulation("gsmc", 0.9 * Tc, 1.1 * Tc, rtol=1e-3, t_final=2.0,
                                                   load="linear", q=0.0)
    assert -1e-3 <= Ts_sim / Tc - 1 < 0.01


def test_friction_holds_only_a_small_oscillation_above_the_critical_sample_time():
    # Coulomb dissipation ~ amplitude, the instability's gain ~ amplitude^2: a bounded offset is held,
    # and doubling the friction roughly doubles it (the going-digital chapter's exercise 3)
    Ts = 1.03 * eh.critical_sample_time("pid")
    x1 = dg.largest_held_offset("pid", Ts, PAPER.x0[0], 200.0, t_final=20.0, rtol=0.05)
    x2 = dg.largest_held_offset("pid", Ts, PAPER.x0[0], 200.0, t_final=20.0, rtol=0.05,
                                params=PAPER.replace(M_f0=2 * PAPER.M_f0))
    assert PAPER.x0[0] < x1 < x2 < 200.0
    assert 1.4 < x2 / x1 < 2.6
    held = dg.diverges("pid", Ts, 20.0, params=PAPER.replace(x0=(x1, 0.0, 0.0)))
    too_big = dg.diverges("pid", Ts, 20.0, params=PAPER.replace(x0=(1.2 * x1, 0.0, 0.0)))
    assert not held and too_big
    with pytest.raises(ValueError, match="still holds"):
        dg.largest_held_offset("pid", Ts, PAPER.x0[0], 1.01 * PAPER.x0[0], t_final=20.0)
    with pytest.raises(ValueError, match="0 < lo < hi"):
        dg.largest_held_offset("pid", Ts, 2.0, 1.0)


def test_other_discretisations_and_their_validation():
    # the DOB's dynamics feed back: its discretisation moves the limit; sigma's cannot
    assert dg.critical_sample_time("pid+dob", "euler") != dg.critical_sample_time("pid+dob", "zoh")
    assert dg.critical_sample_time("gsmc", "tustin") == dg.critical_sample_time("gsmc", "zoh")
    with pytest.raises(ValueError, match="discretisation must be one of"):
        dg.sampled_controller("gsmc", 1e-4, "impulse")
    with pytest.raises(ValueError, match="Ts"):
        dg.sampled_controller("gsmc", -1e-4)
    with pytest.raises(ValueError, match="switch"):
        dg.simulate_sampled("gsmc", 1e-4, switch="eq")


def test_critical_boundary_layer():
    cb = gsmc.check_theorem1(PAPER).cb
    for Ts in (5e-5, 1e-4):
        phi_c = dg.critical_boundary_layer("dob+gsmc", Ts)
        assert abs(phi_c / (cb * PAPER.q * Ts / 2) - 1) < 0.15
        assert dg.in_layer_spectral_radius("dob+gsmc", Ts, 0.98 * phi_c) > 1
        assert dg.in_layer_spectral_radius("dob+gsmc", Ts, 1.02 * phi_c) < 1
    with pytest.raises(ValueError):
        dg.in_layer_spectral_radius("pid", 1e-4, 1.0)


def test_chattering_amplitude():
    r = eh.simulate("dob+gsmc", Ts=5e-5)
    smooth = eh.simulate("dob+gsmc", switch="eq")
    assert dg.chattering_amplitude(r, 1, r.t[-1]) > 3 * dg.chattering_amplitude(smooth, 1, 2)
    # a known ripple: v = 3 + a (-1)^k on top of a slow sine
    fake = eh.simulate("pid", t_final=0.5)
    k = np.arange(fake.t.size)
    fake.v = 3 + np.sin(2 * np.pi * fake.t) + 0.7 * (-1.0) ** k
    assert abs(dg.chattering_amplitude(fake, 0.1, 0.4) - 0.7) < 0.01
