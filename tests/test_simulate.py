"""Closed-loop simulator (issue #3): independent cross-checks, theory, convergence, errors."""
import numpy as np
import pytest
import control as ct

import ehdob_core as eh
from ehdob_core import gsmc
from ehdob_core.params import PAPER
from ehdob_core.simulate import DEFAULT_H, closed_loop_system, _initial_state

from ivp_reference import ivp_simulate

TOL_DEG = 1e-3


@pytest.mark.parametrize("scheme,kw", [
    ("pid", {}), ("pid+dob", {}),
    ("gsmc", dict(switch="sat", phi=2.0)), ("dob+gsmc", dict(switch="sat", phi=2.0)),
])
def test_against_independent_solve_ivp(scheme, kw):
    r = eh.simulate(scheme, 2.0, **kw)
    t_eval = r.t[::20]
    t_ivp, y_ivp = ivp_simulate(scheme, PAPER, t_eval, phi=kw.get("phi"))
    y = np.interp(t_ivp, r.t, r.y)
    err = np.max(np.abs(y - y_ivp))
    assert err <= TOL_DEG, f"{scheme}: max |Δy| = {err:.2e} deg"
    assert np.ptp(y) > 15    # a real tracking run, not a trivial one


def test_ivp_reference_is_sensitive_to_the_model():
    # the cross-check can fail: a 1 % gain change moves the solution by more than the tolerance
    r = eh.simulate("pid", 2.0, K_a=PAPER.K_a * 1.01)
    t_ivp, y_ivp = ivp_simulate("pid", PAPER, r.t[::50])
    assert np.max(np.abs(np.interp(t_ivp, r.t, r.y) - y_ivp)) > 5 * TOL_DEG


@pytest.mark.parametrize("switch", ["sgn", "eq"])
def test_ideal_sliding_follows_eq18(switch):
    p = PAPER.nominal_as_actual()
    r = eh.simulate("dob+gsmc", 2.0, load="none", switch=switch, params=p)
    x_e0 = np.array([0.0, 2 * np.pi * p.amplitude * p.frequency, 0.0]) - np.array(p.x0)
    e_pred = gsmc.sliding_error_response(r.t, x_e0, p)[0]
    err = np.max(np.abs(r.e - e_pred))
    assert err <= TOL_DEG, f"max |e − e_(18)| = {err:.2e} deg"
    assert np.max(np.abs(r.e)) > 5        # the slow poles really give a large error to follow
    assert np.max(np.abs(r.d_hat)) < 1e-3  # G_p = G_n, no load: nothing to observe


def test_equivalent_control_is_smooth_and_matches_sgn_average():
    # q = 10 > max|d̃| (≈ 6 at the friction reversals), so condition (2) holds and the loop slides
    r_eq = eh.simulate("dob+gsmc", 2.0, switch="eq", q=10.0)
    r_sg = eh.simulate("dob+gsmc", 2.0, switch="sgn", q=10.0)
    assert np.max(np.abs(r_eq.d - r_eq.d_hat)) < 10.0
    assert np.mean(np.abs(r_eq.w) < 1) > 0.999
    assert r_sg.switching_rate(0.5, 2.0) > 1000               # the relay chatters at the step rate
    assert r_eq.total_variation(0.5, 2.0) < 0.05 * r_sg.total_variation(0.5, 2.0)
    # a moving average of the relay's w is the equivalent control
    n = 50
    avg = np.convolve(r_sg.w, np.ones(n) / n, mode="same")
    m = (r_sg.t > 0.1) & (r_sg.t < 1.9)
    dev = np.abs(avg[m] - r_eq.w[m])     # (the average smears the fast jumps at friction reversals)
    assert dev.mean() < 0.02 and np.sqrt(np.mean(dev**2)) < 0.05
    assert np.max(np.abs(r_eq.y - r_sg.y)) < TOL_DEG
    assert np.max(np.abs(r_eq.s)) < 1e-6 < np.max(np.abs(r_sg.s))


def test_paper_q_is_below_the_unobserved_disturbance():
    # Theorem 1's condition (2), q > |d̃|, fails with the paper's q = 0.5: at each friction
    # reversal d̃ = d − d̂ jumps by ≈ 2·M_f0 before the DOB catches up, and sliding is lost.
    r = eh.simulate("dob+gsmc", 2.0, switch="eq")
    d_tilde = r.d - r.d_hat
    assert np.max(np.abs(d_tilde)) > 5 * PAPER.q
    assert np.mean(np.abs(r.w) < 1) < 0.9
    assert np.max(np.abs(r.s)) > 100


@pytest.mark.parametrize("scheme", ["pid", "pid+dob"])
def test_linear_loop_matches_forced_response(scheme):
    r = eh.simulate(scheme, 1.0, load="linear")
    sys = closed_loop_system(scheme, PAPER, "linear")
    R = eh.SineReference()(r.t)
    x0 = np.array(PAPER.x0)
    s0 = float(np.dot(PAPER.c, R[:3, 0] - x0))
    U = np.vstack([R, np.full(r.t.size, s0), np.zeros((3, r.t.size))])   # w, fric, n = 0
    z0 = _initial_state(scheme, PAPER, x0, "velocity", 1000.0, R[:, 0])
    resp = ct.forced_response(sys, r.t, U, X0=z0)
    y_ct = resp.outputs[0]
    assert np.max(np.abs(y_ct - r.y)) < 1e-6
    assert np.max(np.abs(resp.outputs[4] - r.v)) < 1e-6


@pytest.mark.parametrize("scheme,kw", [("pid", {}), ("pid+dob", {}), ("dob+gsmc", {}),
                                       ("dob+gsmc", dict(switch="sat", phi=2.0))])
def test_halving_the_step_changes_less_than_tolerance(scheme, kw):
    r1 = eh.simulate(scheme, 2.0, h=DEFAULT_H, **kw)
    r2 = eh.simulate(scheme, 2.0, h=DEFAULT_H / 2, **kw)
    diff = np.max(np.abs(r1.y - r2.y[::2]))
    assert diff < TOL_DEG / 2, f"{scheme}: halving h changed y by {diff:.2e} deg"


def test_result_records_method_and_step():
    r = eh.simulate("pid")
    assert r.h == DEFAULT_H and "expm" in r.method and r.Ts is None
    rd = eh.simulate("pid+dob", Ts=1e-3)
    assert rd.Ts == 1e-3 and "digital controller (zoh" in rd.method and rd.h <= DEFAULT_H


def test_signals_consistent():
    r = eh.simulate("dob+gsmc", 1.0)
    np.testing.assert_allclose(r.v, r.u - r.d_hat, atol=1e-9)              # Eq. (19)
    np.testing.assert_allclose(r.e, r.yd - r.y)
    assert r.s[0] == pytest.approx(0.0, abs=1e-12)                          # s(0) = 0
    d = eh.plant.equivalent_disturbance(r.y, r.ydot, r.yddot)
    m = r.ydot != 0
    np.testing.assert_allclose(r.d[m], d[m], atol=1e-9)
    assert eh.simulate("pid").d_hat is None and eh.simulate("pid").s is None


def test_windows_metrics():
    r = eh.simulate("pid", 2.0)
    assert r.rms(1, 2) == pytest.approx(np.sqrt(np.trapezoid(r.e[r.t >= 1] ** 2, r.t[r.t >= 1])), rel=1e-9)
    assert r.max_abs(0, 2) >= r.rms(0, 2) > 0
    with pytest.raises(ValueError, match="outside the simulated span"):
        r.rms(0, 3)
    with pytest.raises(ValueError, match="t0 ≤ t1"):
        r.rms(1.5, 1.0)
    with pytest.raises(ValueError, match="contains no sample"):
        r.max_abs(1.00002, 1.00003)


def test_digital_controller_tends_to_continuous():
    rc = eh.simulate("pid+dob", 1.0)
    rd = eh.simulate("pid+dob", 1.0, Ts=1e-4)
    assert np.max(np.abs(rd.y - rc.y)) < 0.01
    rs = eh.simulate("pid+dob", 1.0, Ts=2e-3)
    assert np.max(np.abs(rs.y - rc.y)) > np.max(np.abs(rd.y - rc.y))


def test_sample_time_too_long_is_a_value_error():
    tc = eh.critical_sample_time("dob+gsmc")
    assert 1e-5 < tc < 1e-3
    assert eh.sampled_spectral_radius("dob+gsmc", 0.95 * tc) < 1 < eh.sampled_spectral_radius("dob+gsmc", 1.05 * tc)
    r = eh.simulate("dob+gsmc", 0.5, Ts=0.9 * tc)
    assert np.all(np.isfinite(r.y)) and np.max(np.abs(r.e)) < 50
    with pytest.raises(ValueError, match=r"Ts = .* too long for the dob\+gsmc loop.*stable for Ts <"):
        eh.simulate("dob+gsmc", 0.5, Ts=1.1 * tc)


def test_divergence_is_reported():
    grow = (lambda t: np.exp(8 * t), lambda t: 8 * np.exp(8 * t), lambda t: 64 * np.exp(8 * t),
            lambda t: 512 * np.exp(8 * t))
    with pytest.raises(eh.SimulationDiverged, match="exceeded"):
        eh.simulate("pid", 2.0, reference=grow)


@pytest.mark.parametrize("kwargs,match", [
    (dict(scheme="lqr"), "scheme must be one of"),
    (dict(scheme="pid", taux=1), "unknown parameter name"),
    (dict(scheme="pid", tau=-1.0), "τ > 0"),
    (dict(scheme="gsmc", switch="tanh"), "switch must be one of"),
    (dict(scheme="gsmc", switch="sat"), "phi"),
    (dict(scheme="gsmc", switch="sat", phi=-1.0), "phi"),
    (dict(scheme="pid", Ts=-1e-3), "Ts"),
    (dict(scheme="pid", Ts=float("nan")), "Ts"),
    (dict(scheme="gsmc", Ts=1e-5, switch="eq"), "continuous-time"),
    (dict(scheme="gsmc", k=(-0.1, 0.2, 0.1)), "Theorem 1"),
    (dict(scheme="pid", t_final=float("nan")), "t_final"),
    (dict(scheme="pid", t_final=-1.0), "t_final"),
    (dict(scheme="pid", h=0.0), "h "),
    (dict(scheme="pid", h="fast"), "h must be a real number"),
    (dict(scheme="pid", t_final=None), "t_final must be a real number"),
    (dict(scheme="pid", t_final=1e-5), "at least one integration step"),
    (dict(scheme="pid", Ts="1e-3"), "Ts must be a real number"),
    (dict(scheme="gsmc", switch="sat", phi="wide"), "phi must be a real number"),
    (dict(scheme="pid", noise_std=None), "noise_std must be a real number"),
    (dict(scheme="pid", measurement="differentiator", omega_f="a"), "omega_f must be a real number"),
    (dict(scheme="pid", measurement="observer", observer_poles="abc"), "observer_poles"),
    (dict(scheme="pid+dob", tau=1e-5), "tau = 1e-05 s is below"),
    (dict(scheme="pid", h=1e-4, measurement="differentiator", omega_f=1e6), "too long for this loop's fastest mode"),
    (dict(scheme="pid", amplitude=1e308), "too large"),
    (dict(scheme="pid", load="heavy"), "load must be one of"),
    (dict(scheme="pid", x0=(0.0, float("nan"), 0.0)), "x0 must be finite"),
    (dict(scheme="pid", derivative="numeric"), "derivative must be one of"),
])
def test_bad_input_value_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        eh.simulate(**kwargs)


def test_linear_instability_is_caught_before_simulating():
    # a nominal model far from the plant (ω_hn = 30 rad/s) destabilises the DOB inner loop
    with pytest.raises(ValueError, match="unstable"):
        eh.simulate("pid+dob", 1.0, omega_hn=30.0)


def test_other_references_and_options():
    ref = eh.SineReference(amplitude=5.0, frequency=2.0)
    r = eh.simulate("pid", 1.0, reference=ref)
    assert np.max(np.abs(r.yd)) == pytest.approx(5.0, rel=1e-3)
    rf = eh.simulate("pid", 1.0, derivative="filtered", N=2000.0)
    rv = eh.simulate("pid", 1.0)
    assert np.max(np.abs(rf.y - rv.y)) < 0.1   # a fast filter ≈ the velocity derivative


# ---------------------------------------------------------------------------
# measuring the state (issue #8, item 2)
# ---------------------------------------------------------------------------
def test_fast_estimators_recover_exact_state_results():
    r = eh.simulate("pid+dob", 2.0)
    rd = eh.simulate("pid+dob", 2.0, measurement="differentiator", omega_f=20000.0)
    ro = eh.simulate("dob+gsmc", 2.0, measurement="observer", observer_poles=(-3e4, -3.2e4, -3.4e4))
    assert np.max(np.abs(np.interp(r.t, rd.t, rd.y) - r.y)) < 0.02
    assert abs(ro.rms(1, 2) - eh.simulate("dob+gsmc", 2.0).rms(1, 2)) < 0.05 * ro.rms(1, 2)


def test_differentiator_lag_destabilises_the_gsmc_and_says_why():
    # the paper's k puts a pole near −18000 rad/s: a 3000 rad/s differentiator is far too slow
    with pytest.raises(ValueError, match="lag of the differentiator"):
        eh.simulate("dob+gsmc", 1.0, measurement="differentiator", omega_f=3000.0)


def test_noise_and_quantisation_are_seeded_and_hurt_smoothness():
    a = eh.simulate("pid+dob", 1.0, noise_std=0.01, seed=3)
    b = eh.simulate("pid+dob", 1.0, noise_std=0.01, seed=3)
    c = eh.simulate("pid+dob", 1.0, noise_std=0.01, seed=4)
    clean = eh.simulate("pid+dob", 1.0)
    np.testing.assert_array_equal(a.v, b.v)
    assert np.any(a.v != c.v)
    assert a.total_variation() > 5 * clean.total_variation()
    q = eh.simulate("pid", 1.0, quantization=0.01)
    assert q.total_variation() > clean.total_variation()
    # the DOB passes measurement noise to d̂ with the gain of Q·G_n⁻¹ at high frequency (≈ 6.6)
    assert np.std(a.d_hat - clean.d_hat) > 0.01


@pytest.mark.parametrize("kwargs,match", [
    (dict(measurement="kalman"), "measurement must be one of"),
    (dict(measurement="differentiator", omega_f=-1.0), "omega_f"),
    (dict(measurement="observer", observer_poles=(-1.0, 2.0, -3.0)), "observer_poles"),
    (dict(noise_std=-0.1), "noise_std"),
    (dict(quantization=float("nan")), "quantization"),
])
def test_measurement_option_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        eh.simulate("pid", 0.1, **kwargs)


@pytest.mark.parametrize("scheme", eh.SCHEMES)
@pytest.mark.parametrize("mopts", [{}, dict(measurement="observer", observer_poles=(-300.0, -350.0, -400.0)),
                                   dict(measurement="differentiator", omega_f=3000.0)])
def test_closed_form_loop_equals_control_interconnect(scheme, mopts):
    from ehdob_core.simulate import closed_loop_interconnect
    p = PAPER.replace(K_a=17.0, omega_h=90.0)
    fast = closed_loop_system(scheme, p, "paper", "velocity", 1000.0, **mopts)
    ref = closed_loop_interconnect(scheme, p, "paper", "velocity", 1000.0, **mopts)
    assert fast.state_labels == ref.state_labels and fast.output_labels == ref.output_labels
    for M in ("A", "B", "C", "D"):
        np.testing.assert_allclose(getattr(fast, M), getattr(ref, M), rtol=1e-12, atol=1e-9, err_msg=M)


def test_matched_initial_state_tracks_perfectly_in_the_ideal_case():
    # G_p = G_n, no load, x(0) = x_d(0): x_e ≡ 0 (Eq. (18)) and the DOB starts in steady motion
    p = PAPER.nominal_as_actual()
    x0 = tuple(eh.SineReference()(0.0)[:3])
    for scheme in ("gsmc", "dob+gsmc"):
        r = eh.simulate(scheme, 2.0, load="none", switch="eq", params=p, x0=x0)
        assert r.max_abs() < TOL_DEG, scheme


def test_critical_sample_time_finds_the_first_loss_of_stability():
    # with the default observer the GSMC loop is unstable for some Ts in the ms range and stable
    # again above: the critical Ts must be the first boundary, not the last
    obs = dict(measurement="observer", observer_poles=(-300.0, -350.0, -400.0))
    tc = eh.critical_sample_time("gsmc", **obs)
    assert eh.sampled_spectral_radius("gsmc", 0.99 * tc, **obs) < 1 <= eh.sampled_spectral_radius("gsmc", 1.01 * tc, **obs)
    Ts = np.geomspace(1e-6, 0.99 * tc, 40)
    assert all(eh.sampled_spectral_radius("gsmc", T, **obs) < 1 for T in Ts)


def test_closed_loop_poles_drop_sigma():
    p = eh.closed_loop_poles("dob+gsmc")
    assert p.size == eh.closed_loop_system("dob+gsmc").nstates - 1 and np.all(p.real < 0)


def test_small_tau_against_solve_ivp():
    # the lower end of the validated τ range: the DOB poles at −1/τ = −10⁴ rad/s
    p = PAPER.replace(tau=1e-4)
    r = eh.simulate("pid+dob", 0.1, params=p, load="none")
    t_ivp, y_ivp = ivp_simulate("pid+dob", p, r.t[::10], load="none")
    assert np.max(np.abs(np.interp(t_ivp, r.t, r.y) - y_ivp)) <= TOL_DEG


def test_default_step_refines_itself_for_very_fast_modes():
    r = eh.simulate("pid", 0.2, measurement="differentiator", omega_f=1e6)
    assert r.h < DEFAULT_H and r.t[-1] == pytest.approx(0.2, abs=1e-12)
    fine = eh.simulate("pid", 0.2, measurement="differentiator", omega_f=1e6, h=r.h / 2)
    assert np.max(np.abs(np.interp(fine.t, r.t, r.y) - fine.y)) < TOL_DEG
