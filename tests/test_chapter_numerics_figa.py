"""Numerics moved from chapters 1, 2, 2b and 3 into the package, anchored on independent values."""
from __future__ import annotations

import control as ct
import numpy as np
import pytest

from ehdob_core import plant
from ehdob_core.params import PAPER


# --------------------------------------------------------------------------- chapter 1
def test_velocity_tf_is_s_times_the_plant_and_settles_at_K():
    V = plant.velocity_tf(*PAPER.plant)
    w = np.logspace(-1, 3, 25)
    np.testing.assert_allclose(np.squeeze(V(1j * w)), 1j * w * np.squeeze(plant.actual_plant_tf(PAPER)(1j * w)),
                               rtol=1e-12)
    assert np.isclose(ct.dcgain(V), PAPER.K_a)
    with pytest.raises(ValueError, match="xi must be"):
        plant.velocity_tf(1.0, 10.0, -0.1)
    with pytest.raises(ValueError, match="omega"):
        plant.velocity_tf(1.0, 0.0, 0.1)


def test_model_error_limits_are_the_gain_ratios():
    lo, hi = plant.model_error([1e-7, 1e7])
    assert np.isclose(lo, PAPER.K_a / PAPER.K_an - 1, rtol=1e-8)
    assert np.isclose(hi, PAPER.K_a * PAPER.omega_h**2 / (PAPER.K_an * PAPER.omega_hn**2) - 1, rtol=1e-5)
    assert np.allclose(plant.model_error(np.logspace(0, 3, 7), PAPER.nominal_as_actual()), 0)
    for bad in ([], [0.0, 1.0], [np.nan]):
        with pytest.raises(ValueError, match="omega must be"):
            plant.model_error(bad)


def test_model_error_by_parameter_a_gain_error_alone_is_flat():
    w = np.logspace(0, 3, 200)
    one = plant.model_error_by_parameter(w, PAPER)
    assert set(one) == {"K_a", "omega_h", "xi_h"}
    np.testing.assert_allclose(one["K_a"], abs(PAPER.K_a / PAPER.K_an - 1), rtol=1e-9)
    # omega_h alone: at high frequency |Delta| -> |omega_h^2/omega_hn^2 - 1| (the s^3 terms' ratio)
    assert np.isclose(plant.model_error_by_parameter([1e6], PAPER, names=("omega_h",))["omega_h"][0],
                      abs(PAPER.omega_h**2 / PAPER.omega_hn**2 - 1), rtol=1e-4)
    with pytest.raises(ValueError, match="names must be"):
        plant.model_error_by_parameter(w, PAPER, names=("tau",))


# --------------------------------------------------------------------------- chapter 2
from ehdob_core import dob  # noqa: E402


def test_friction_spikes_full_jump_height_and_scaling_with_tau():
    t = np.arange(0, 0.75 + 1e-12, 1e-5)
    sp = dob.friction_spikes((0.005, 0.01), t, PAPER)
    jump = 2 * PAPER.M_f0 / PAPER.K_t                      # 1 - Q(inf) = 1: the spike has the jump's height
    for tau, r in sp.items():
        assert abs(r["peak"] / jump - 1) < 0.01
        assert abs(r["area"]) < 5e-3 * jump * tau          # 1 - Q(0) = 0 and its double zero: zero area
        np.testing.assert_array_equal(np.abs(r["d"]), PAPER.M_f0 / PAPER.K_t)
    # the shape is a function of t/tau: the time above q doubles with tau
    assert np.isclose(sp[0.01]["above_q"] / sp[0.005]["above_q"], 2, rtol=0.01)
    with pytest.raises(ValueError, match="taus must be"):
        dob.friction_spikes((0.0,), t)
    with pytest.raises(ValueError, match="first reversal"):
        dob.friction_spikes((0.01,), np.linspace(0, 0.2, 10))


def test_disturbance_gains_limits_of_Q_and_G_DY():
    tau = 0.01
    g = dob.disturbance_gains([tau], [1e-3, 1e5], PAPER)[tau]
    assert np.isclose(g["Q"][0], 1, atol=1e-6) and g["Q"][1] < 1e-6           # Q: low-pass, relative degree 3
    assert np.isclose(g["one_minus_Q"][0], 6 * (tau * 1e-3)**2, rtol=1e-3)   # 1 - Q ~ 6 tau^2 s^2
    # G_DY ~ 6 K_an tau^2 s at low frequency (the chapter's asymptote)
    assert np.isclose(g["G_DY"][0], 6 * PAPER.K_an * tau**2 * 1e-3, rtol=1e-3)


def test_tau_stability_scan_unstable_taus_fail_the_test():
    taus = np.logspace(-4, -1, 9)
    fails, unstable = dob.tau_stability_scan(PAPER, taus)
    assert fails.size == 0 and unstable.size == 0              # the paper's plant: every tau passes
    fails, unstable = dob.tau_stability_scan(PAPER.replace(omega_h=60.0), taus)
    assert unstable.size and set(unstable) <= set(fails)       # sufficient test: unstable => fails
    with pytest.raises(ValueError, match="taus must be"):
        dob.tau_stability_scan(PAPER, [-1.0])


# --------------------------------------------------------------------------- chapter 3 (primer)
from ehdob_core import primer  # noqa: E402


def test_sample_time_sweep_band_is_proportional_to_Ts():
    sweep = primer.sample_time_sweep((0.02, 0.01), c=1.0, q=1.0, d=0.5, t_final=8.0)
    assert list(sweep) == [0.02, 0.01]
    for Ts, r in sweep.items():
        assert r.settings["h"] == pytest.approx(Ts / 4)
        band = np.abs(r.s[r.late(0.3)]).max()
        assert band <= (1.0 + 0.5) * Ts * (1 + Ts)            # (q + D) Ts, by hand
    ratio = np.abs(sweep[0.02].s[sweep[0.02].late(0.3)]).max() / np.abs(sweep[0.01].s[sweep[0.01].late(0.3)]).max()
    assert 1.7 < ratio < 2.3
    with pytest.raises(ValueError, match="substeps"):
        primer.sample_time_sweep((0.01,), substeps=0)
    with pytest.raises(ValueError, match="Ts_list"):
        primer.sample_time_sweep(())


# --------------------------------------------------------------------------- chapter 4 (gsmc)
from ehdob_core import gsmc  # noqa: E402


def test_lqr_variant_k1_is_sqrt_q1_and_the_paper_is_q1_tenth():
    # Riccati (1,1) entry with R = 1: k1^2 = q1 (chapter 4, by hand)
    for q1 in (0.1, 10.0):
        p = gsmc.lqr_variant(PAPER, q1)
        assert np.isclose(p.k[0], np.sqrt(q1), rtol=1e-9) and p.q == PAPER.q
    assert np.allclose(gsmc.lqr_variant(PAPER, 0.1).k, PAPER.k, atol=5e-5)     # the paper's printed digits
    assert gsmc.lqr_variant(PAPER, 1.0, q=2.0).q == 2.0
    with pytest.raises(ValueError, match="q1 must be"):
        gsmc.lqr_variant(PAPER, 0.0)


def test_slow_pole_of_a_placed_gain():
    k = gsmc.place_gain(PAPER, (-20.0, -30.0, -40.0))
    assert np.isclose(gsmc.slow_pole(PAPER, k), -20.0)


def test_fit_lqr_weights_recovers_known_weights():
    k = gsmc.lqr_gain(PAPER, Q=(0.5, 0.02, 0.003))
    q2, q3 = gsmc.fit_lqr_weights(k, PAPER, q1=0.5)
    assert np.isclose(q2, 0.02, rtol=1e-6) and np.isclose(q3, 0.003, rtol=1e-6)
    with pytest.raises(ValueError, match="k must be"):
        gsmc.fit_lqr_weights((1.0, 2.0), PAPER)
