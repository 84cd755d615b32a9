"""Numerics moved out of chapters 06, 09 and 10 into the package, anchored on independent facts."""
from __future__ import annotations

import numpy as np
import pytest

import ehdob_core as eh
from ehdob_core import digital as dg

TC_PID = eh.critical_sample_time("pid")
TC_GSMC = eh.critical_sample_time("dob+gsmc")


# --------------------------------------------------------------------------- chapter 06: digital.py
def test_chattering_measures_of_a_digital_relay():
    Ts = 2e-5
    r = eh.simulate("dob+gsmc", 0.3, Ts=Ts)
    rate, tv, amp, rms = dg.chattering_measures(r, 0.1)
    assert 0 < rate * Ts <= 1 + 1e-9                       # a sampled relay switches at most once a sample
    w = r.w[r.t >= 0.1]
    assert rate == pytest.approx(np.count_nonzero(np.diff(np.sign(w))) / (r.t[-1] - 0.1), rel=0.05)
    assert tv == pytest.approx(np.sum(np.abs(np.diff(r.v[r.t >= 0.1]))), rel=0.05)
    e = r.e[r.t >= 0.1]
    assert rms == pytest.approx(np.sqrt(np.mean(e ** 2)), rel=0.05)
    assert 0 < amp < np.max(np.abs(r.v))
    with pytest.raises(ValueError, match="t1 > t0"):
        dg.chattering_measures(r, 0.3, 0.2)


def test_sampled_chattering_sweeps_the_sample_time():
    Ts = np.array([1e-5, 4e-5])
    ch = dg.sampled_chattering("dob+gsmc", Ts, t0=0.1, t_final=0.3)
    assert set(ch) == {"rate", "tv", "amp", "rms"} and all(v.shape == (2,) for v in ch.values())
    assert np.all(ch["rate"] * Ts <= 1 + 1e-9)
    assert ch["rms"][1] == pytest.approx(eh.simulate("dob+gsmc", 0.3, Ts=4e-5).rms(0.1, 0.3), rel=1e-12)
    with pytest.raises(ValueError, match="Ts_grid"):
        dg.sampled_chattering("dob+gsmc", [0.0])
    with pytest.raises(TypeError, match="bogus"):
        dg.sampled_chattering("dob+gsmc", [1e-5], bogus=1)


@pytest.mark.parametrize("scheme, Tc, n", [("pid", TC_PID, 6000), ("dob+gsmc", TC_GSMC, 400)])
def test_growth_per_sample_above_tc_is_the_spectral_radius(scheme, Tc, n):
    Ts = 1.01 * Tc
    rho = eh.sampled_spectral_radius(scheme, Ts)           # an eigenvalue: no simulation
    assert abs(dg.growth_per_sample(scheme, Ts, n) - rho) < 1e-3 * (rho - 1) + 1e-6


def test_growth_per_sample_below_tc_decays_and_checks_its_arguments():
    assert dg.growth_per_sample("pid", 0.5 * TC_PID, 2000) < 1
    with pytest.raises(ValueError, match="n_samples"):
        dg.growth_per_sample("pid", 1e-3, 3)
    with pytest.raises(ValueError, match="state"):
        dg.growth_per_sample("pid", 1e-3, 100, state=99)


def test_compare_sigma_rules_zoh_is_euler_and_tustin_differs():
    Ts = [2e-5]
    dy, rms, tv = dg.compare_sigma_rules("dob+gsmc", Ts, ("euler", "zoh"), t0=0.05, t_final=0.1)
    assert dy[0] == 0.0 and rms["euler"][0] == rms["zoh"][0]    # the ZOH of an integrator is forward Euler
    dy, rms, tv = dg.compare_sigma_rules("dob+gsmc", Ts, t0=0.05, t_final=0.1)
    assert 0 < dy[0] < 1e-2 and set(rms) == set(tv) == {"euler", "tustin"}
    r = dg.simulate_sampled("dob+gsmc", 2e-5, 0.1, sigma_method="tustin")
    assert tv["tustin"][0] == r.total_variation(0.05, r.t[-1])
    with pytest.raises(ValueError, match="two different"):
        dg.compare_sigma_rules("dob+gsmc", Ts, ("euler", "euler"))


def test_dob_estimate_gap_held_command_is_the_sampled_dob():
    held = eh.simulate("pid+dob", 1.2, Ts=1e-3)
    emul = eh.simulate("pid+dob", 1.2, Ts=1e-3, dob_discretisation="emulation")
    # the held-command DOB is the ZOH-sampled Eq. (3) (once the independent one's zero start has died out)
    assert dg.dob_estimate_gap(held, 1.0) < 1e-9 < 1e-4 < dg.dob_estimate_gap(held, 0.0)
    assert dg.dob_estimate_gap(emul, 1.0) > 1e-3
    with pytest.raises(ValueError, match="digital run"):
        dg.dob_estimate_gap(eh.simulate("pid+dob", 0.1), 0.0)
    with pytest.raises(ValueError, match="no sample"):
        dg.dob_estimate_gap(held, 5.0)


# --------------------------------------------------------------------------- chapter 09: analysis.py
from ehdob_core import analysis  # noqa: E402


def test_accuracy_and_chattering_by_hand_and_clipped_window():
    r = eh.simulate("dob+gsmc", 0.5)
    m = (r.t >= 0.2) & (r.t <= 0.5)
    rms, tv = analysis.accuracy_and_chattering(r, 0.2, 2.0)          # clipped to the run's end, 0.5 s
    assert rms == pytest.approx(np.sqrt(np.mean(r.e[m] ** 2)), rel=0.02)
    assert tv == pytest.approx(np.sum(np.abs(np.diff(r.v[m]))), rel=0.02)
    with pytest.raises(ValueError, match="t0 < t1"):
        analysis.accuracy_and_chattering(r, 1.0, 2.0)


def test_boundary_layer_sweep_thin_layer_is_the_relay_thick_one_is_smooth():
    out = analysis.boundary_layer_sweep([1e-5, 1e4], t_final=1.2, window=(1.0, 1.2))    # sliding by 1 s
    relay = analysis.accuracy_and_chattering(eh.simulate("dob+gsmc", 1.2), 1.0, 1.2)
    assert out.shape == (2, 2)
    assert out[0, 0] == pytest.approx(relay[0], rel=1e-3) and out[0, 1] == pytest.approx(relay[1], rel=0.01)
    assert out[1, 1] < 0.1 * relay[1]                      # a thick layer: no chattering
    with pytest.raises(ValueError, match="phis"):
        analysis.boundary_layer_sweep([0.0])
    with pytest.raises(TypeError, match="bogus"):
        analysis.boundary_layer_sweep([1.0], bogus=1)


# --------------------------------------------------------------------------- chapter 10: analysis.py
def test_differentiator_max_real_part_scalar_array_and_limit():
    wf_star = analysis.differentiator_limit("pid")          # brentq on the sign change
    lo, hi = analysis.differentiator_max_real_part("pid", np.array([0.99, 1.01]) * wf_star)
    assert lo > 0 > hi
    x = analysis.differentiator_max_real_part("pid", 1e5)
    assert isinstance(x, float)
    # far above the limit the filter is transparent: the exact-state loop's slowest eigenvalue
    assert x == pytest.approx(eh.closed_loop_poles("pid").real.max(), rel=0.01)
    with pytest.raises(ValueError, match="omega_f"):
        analysis.differentiator_max_real_part("pid", 0.0)


def test_noise_sweep_scales_with_sigma_in_a_linear_loop():
    sig = np.array([1e-4, 1e-3])
    d = analysis.noise_sweep("pid", sig, (0.2, 0.4), t0=0.2, seed=1, t_final=0.4, load="linear")
    assert set(d) == {"clean", "rms", "tv", "vn"} and d["vn"].shape == (2,)
    # linear loop, same seed: the noise part of v is proportional to sigma_n
    assert d["vn"][1] / d["vn"][0] == pytest.approx(10.0, rel=1e-6)
    assert d["vn"][0] / sig[0] == pytest.approx(analysis.noise_gain("pid", "v", load="linear"), rel=0.15)
    with pytest.raises(ValueError, match="sigmas"):
        analysis.noise_sweep("pid", [0.0])
