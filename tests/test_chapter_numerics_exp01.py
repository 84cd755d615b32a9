"""Experiments of chapters 1, 2 and 3 moved into the package (second pass), anchored on independent values."""
from __future__ import annotations

import numpy as np
import pytest

from ehdob_core import plant
from ehdob_core.params import PAPER


# --------------------------------------------------------------------------- chapter 1
def test_velocity_resonance_peak_is_the_second_order_formula():
    for xi in (0.2, 0.5):
        p = PAPER.replace(xi_h=xi)
        assert np.isclose(plant.velocity_resonance_peak(p, n=20001), 1 / (2 * xi * np.sqrt(1 - xi**2)), rtol=1e-5)
    with pytest.raises(ValueError, match="n must be"):
        plant.velocity_resonance_peak(PAPER, n=1)


def test_step_responses_settle_at_the_velocity_gains():
    t = np.linspace(0, 0.3, 601)
    r = plant.step_responses(t, PAPER)
    assert np.isclose(r.v_p[-1], PAPER.K_a, rtol=1e-2) and np.isclose(r.v_n[-1], PAPER.K_an, rtol=1e-2)
    assert np.isclose(np.gradient(r.y_n, t)[-1], PAPER.K_an, rtol=1e-2)             # a ramp of slope K_an
    xi = PAPER.xi_h                                                                  # second-order overshoot
    assert np.isclose(r.v_p.max() / PAPER.K_a - 1, np.exp(-np.pi * xi / np.sqrt(1 - xi**2)), atol=2e-3)
    with pytest.raises(ValueError, match="t must be"):
        plant.step_responses([0.0, 0.0, 1.0])


def test_model_error_peak_of_a_gain_error_alone_is_the_gain_ratio():
    w = np.logspace(0, 3, 301)
    p = PAPER.nominal_as_actual().replace(K_a=PAPER.K_a)
    Delta, w_pk, peak = plant.model_error_peak(w, p)
    assert Delta.shape == w.shape and w_pk in w
    assert np.isclose(peak, abs(PAPER.K_a / PAPER.K_an - 1), rtol=1e-9)
    _, _, zero = plant.model_error_peak(w, PAPER.nominal_as_actual())
    assert zero < 1e-12


def test_loads_along_reference_by_hand_on_another_sine():
    p = PAPER.replace(amplitude=5.0, frequency=2.0)
    r = plant.loads_along_reference(p, n=2001)
    W, A = 2 * np.pi * 2.0, np.radians(5.0)
    hand = dict(T_J=p.J * A * W**2, T_f=p.M_f0, T_d=p.K_d * A * W, T_p=p.K_p * A)
    for k, v in hand.items():
        assert np.isclose(r.amplitudes[k], v, rtol=1e-5), k
    assert np.isclose(r.t[-1], 0.5) and np.allclose(r.yd, 5.0 * np.sin(W * r.t))
    np.testing.assert_allclose(r.d, -r.torques["T_L"] / p.K_t)
    # u_ff = G_n^{-1} y_d: amplitude A / |G_n(jW)|
    Gn = p.K_an / (1j * W * (1 - W**2 / p.omega_hn**2 + 2j * p.xi_hn * W / p.omega_hn))
    assert np.isclose(r.u_ff_amp, 5.0 / abs(Gn), rtol=1e-5)
    assert np.isclose(r.others, max(hand["T_J"], hand["T_d"], hand["T_p"]), rtol=1e-5)
    assert len(r.lines) == 5 and r.lines[1].startswith("max |T_f| = 3.000e+00 N·m")
    with pytest.raises(ValueError, match="n must be"):
        plant.loads_along_reference(p, n=1)


def test_inertia_double_count_vanishes_without_J_and_raises_xi_by_J_over_J_t():
    none = plant.inertia_double_count(PAPER.replace(J=0.0))
    assert none.J_ratio == 0 and none.omega_shift == 0
    assert np.isclose(none.zeta_book, PAPER.xi_h) and np.isclose(none.omega_book, PAPER.omega_h)
    J_t = 2 * PAPER.xi_h * PAPER.K_t / (PAPER.K_a * np.pi / 180 * PAPER.omega_h)   # torque balance, by hand
    big = plant.inertia_double_count(PAPER.replace(J=0.5 * J_t))
    assert np.isclose(big.J_t, J_t) and np.isclose(big.J_ratio, 0.5)
    assert np.isclose(big.omega_shift, 1 - 1 / np.sqrt(1.5))                      # omega_h / sqrt(1 + J/J_t)
    assert np.isclose(big.zeta_book, 1.5 * PAPER.xi_h)                            # xi_h (1 + J/J_t)
    assert len(big.lines) == 3 and "J/J_t = 5.00e-01" in big.lines[0]


def test_block_disturbance_is_minus_T_L_over_K_t():
    x = np.array([[2.0, -30.0, 100.0], [-1.0, 5.0, 0.0]])
    T = plant.load_torques(*x.T, PAPER)
    np.testing.assert_allclose(plant.block_disturbance(x, PAPER), -T["T_L"] / PAPER.K_t, rtol=1e-12)
    assert np.isclose(plant.block_disturbance([0.0, 1.0, 0.0], PAPER, load="friction"), -PAPER.M_f0 / PAPER.K_t)
    with pytest.raises(ValueError, match="x must be"):
        plant.block_disturbance([1.0, 2.0])


# --------------------------------------------------------------------------- chapter 2
import scipy.optimize  # noqa: E402

from ehdob_core import dob  # noqa: E402


def test_power_residuals_final_values_are_those_of_the_final_value_theorem():
    tau = 0.02
    t = np.linspace(0, 0.6, 6001)
    r = dob.power_residuals(tau, t, (0, 1, 2))
    assert abs(r[0][-1]) < 1e-8 and abs(r[1][-1]) < 1e-8          # 1 - Q(0) = 0, double zero at s = 0
    assert np.isclose(r[2][-1], 12 * tau**2, rtol=1e-4)           # lim s (1 - Q) 2/s^3 = 12 tau^2
    assert np.isclose(r[0][1], 1.0, atol=0.05)                    # a unit step passes at first (1 - Q(inf) = 1)
    with pytest.raises(ValueError, match="powers must be"):
        dob.power_residuals(tau, t, (-1,))
    with pytest.raises(ValueError, match="tau must be"):
        dob.power_residuals(0.0, t)


def test_q_peak_is_the_maximum_of_the_closed_form_magnitude():
    mag = lambda x: np.sqrt(1 + 16 * x**2) / (1 + x**2)**2        # |Q(jx)| of Eq. (7) at tau = 1
    opt = scipy.optimize.minimize_scalar(lambda x: -mag(x), bounds=(0.01, 2), method="bounded",
                                         options=dict(xatol=1e-10))
    Q_inf, x_pk = dob.q_peak()
    assert np.isclose(Q_inf, mag(opt.x), rtol=1e-9) and np.isclose(x_pk, opt.x, rtol=1e-3)
    assert dob.q_peak(1, 1) == pytest.approx((1.0, 1e-3), rel=1e-6)   # 1/(s + 1): peak 1 at the lowest x
    with pytest.raises(ValueError, match="x must be"):
        dob.q_peak(x=[0.0, 1.0])


def test_inner_loop_scan_without_model_error_and_against_one_direct_call():
    p = PAPER.nominal_as_actual()                     # Delta = 0: poles of Q (-1/tau) and of the plant's quadratic
    for tau in (0.002, 0.01):
        assert np.isclose(dob.inner_loop_scan(p, [tau]).slowest[0], max(-1 / tau, -p.xi_h * p.omega_h), rtol=1e-6)
    scan = dob.inner_loop_scan(PAPER, [PAPER.tau, 0.03])
    rest, _ = dob.inner_loop_poles(PAPER)
    assert scan.slowest[0] == rest.real.max() and np.all(scan.root_gap < 1e-4)
    with pytest.raises(ValueError, match="taus must be"):
        dob.inner_loop_scan(PAPER, [])


def test_disturbance_amplification_is_one_minus_Q_for_a_perfect_model():
    w = np.logspace(-1, 4, 40)
    a = dob.disturbance_amplification(w, PAPER.nominal_as_actual())      # G_DY = G_p (1 - Q)
    np.testing.assert_allclose(a["ratio"], a["one_minus_Q"], rtol=1e-6)
    tau = PAPER.tau
    np.testing.assert_allclose(a["one_minus_Q"], np.abs(1 - (4j * tau * w + 1) / (1j * tau * w + 1)**4), rtol=1e-9)
    assert np.isclose(dob.disturbance_amplification([1e5], PAPER)["ratio"][0], 1, atol=1e-3)   # Q -> 0
    with pytest.raises(ValueError, match="omega must be"):
        dob.disturbance_amplification([-1.0])


def test_omega_h_stability_scan_agrees_with_one_direct_scan():
    taus = np.logspace(-4, -1, 7)
    scan = dob.omega_h_stability_scan((PAPER.omega_h, 60.0), taus, PAPER)
    assert scan[PAPER.omega_h]["fails"].size == 0 and not scan[PAPER.omega_h]["paper_unstable"]
    fails, unstable = dob.tau_stability_scan(PAPER.replace(omega_h=60.0), taus)
    np.testing.assert_array_equal(scan[60.0]["fails"], fails)
    np.testing.assert_array_equal(scan[60.0]["unstable"], unstable)
    assert scan[60.0]["paper_unstable"] == (dob.inner_loop_poles(PAPER.replace(omega_h=60.0))[0].real.max() > 0)
    with pytest.raises(ValueError, match="omegas must be"):
        dob.omega_h_stability_scan((0.0,))


# --------------------------------------------------------------------------- chapter 4 (gsmc)
import scipy.integrate  # noqa: E402

import ehdob_core as eh  # noqa: E402
from ehdob_core import analysis, gsmc  # noqa: E402


def test_ideal_sliding_follows_eq18_integrated_independently():
    pred = analysis.ideal_sliding(PAPER, t_final=0.2, every=100)
    # the sine starts at 0 deg moving at 2 pi f A deg/s, the plant at y(0) = x0[0] at rest
    x_e0 = np.array([-PAPER.x0[0], 2 * np.pi * PAPER.frequency * PAPER.amplitude, 0.0])
    np.testing.assert_allclose(pred.x_e0, x_e0, atol=1e-12)
    assert pred.every == 100 and np.allclose(np.diff(pred.t), 100 * pred.run.h)
    A_cl = gsmc.closed_loop_matrix(PAPER)
    ivp = scipy.integrate.solve_ivp(lambda t, x: A_cl @ x, (0, pred.t[-1]), x_e0, t_eval=pred.t, rtol=1e-10,
                                    atol=1e-12, method="LSODA")
    np.testing.assert_allclose(pred.e, ivp.y[0], atol=1e-6)
    direct = eh.simulate("dob+gsmc", t_final=0.2, load="none", K_a=PAPER.K_an, omega_h=PAPER.omega_hn,
                         xi_h=PAPER.xi_hn, switch="eq")
    np.testing.assert_array_equal(pred.run.e, direct.e)
    assert pred.deviation() < 1e-3 and pred.deviation(direct) == pred.deviation()
    fine = np.linspace(0, 0.1, 2001)                                   # RMS over [0, 0.1] on a fine grid
    rms_fine = np.sqrt(np.trapezoid(gsmc.sliding_error_response(fine, x_e0, PAPER)[0]**2, fine) / 0.1)
    assert np.isclose(pred.rms(0.1), rms_fine, rtol=0.05)
    with pytest.raises(ValueError, match="t1 must"):
        pred.rms(1.0)
    with pytest.raises(ValueError, match="every must be"):
        analysis.ideal_sliding(PAPER, t_final=0.01, every=0)


def test_lqr_weight_study_gains_and_slow_poles():
    st = analysis.lqr_weight_study((0.1, 10.0), PAPER, t_final=0.02, n=11)
    assert np.allclose(st["t"], np.linspace(0, 0.02, 11)) and set(st["runs"]) == {0.1, 10.0}
    for q1 in (0.1, 10.0):
        k = gsmc.lqr_gain(PAPER, Q=(q1, 0.01, 0.01))
        assert np.isclose(k[0], np.sqrt(q1))                                   # Riccati (1,1): k1^2 = q1, R = 1
        eig = np.linalg.eigvals(gsmc.closed_loop_matrix(PAPER, k))
        assert np.isclose(st["slow"][q1], eig[np.argmin(np.abs(eig.real))])
        assert st["e"][q1][0] == pytest.approx(-PAPER.x0[0])                   # x_e(0) = -y(0)
        assert st["runs"][q1].t[-1] == pytest.approx(0.02)
    with pytest.raises(ValueError, match="q1s must"):
        analysis.lqr_weight_study((), PAPER)
    with pytest.raises(ValueError, match="n must be"):
        analysis.lqr_weight_study((0.1,), PAPER, n=1)


# --------------------------------------------------------------------------- chapter 3 (primer)
from ehdob_core import primer  # noqa: E402


def test_averaged_relay_is_minus_the_constant_disturbance_once_sliding():
    r = primer.simulate((2.0, 0.0), c=1.0, q=1.0, d=0.5, Ts=0.01, h=0.002, t_final=8.0)
    avg = primer.averaged_relay(r, 1.0, window=0.2)
    np.testing.assert_allclose(avg["u_eq"], -1.0 * r.x2 - 0.5)          # u_eq = -c x2 - d, by hand
    on = (r.t > r.t_reach + 0.5) & (r.t < 7.5)
    assert np.max(np.abs(avg["u_avg"][on] + r.x2[on] + 0.5)) < 0.05      # the mean relay is u_eq
    assert avg["rms"] < 0.05
    plain = np.convolve(r.u, np.full(100, 0.01))[49:49 + r.t.size]      # 100 steps of h = 2 ms, centred
    np.testing.assert_allclose(avg["u_avg"][on], plain[on], atol=1e-12)
    with pytest.raises(ValueError, match="window must be"):
        primer.averaged_relay(r, 1.0, window=1e-4)
    never = primer.simulate((2.0, 0.0), c=1.0, q=0.4, d=0.5, t_final=1.0)   # q < d pushing away: no reaching
    with pytest.raises(ValueError, match="no sliding part"):
        primer.averaged_relay(never, 1.0)


def test_boundary_layer_runs_are_the_direct_sat_runs():
    runs = primer.boundary_layer_runs((0.05, 0.2), (2.0, 0.0), c=1.0, q=1.0, d=0.5, Ts=0.01, t_final=3.0)
    assert list(runs) == [0.05, 0.2]
    direct = primer.simulate((2.0, 0.0), c=1.0, q=1.0, d=0.5, switch="sat", phi=0.2, Ts=0.01, h=0.0025, t_final=3.0)
    np.testing.assert_array_equal(runs[0.2].x1, direct.x1)
    assert runs[0.2].settings["h"] == pytest.approx(0.0025)
    with pytest.raises(ValueError, match="phis must"):
        primer.boundary_layer_runs(())
    with pytest.raises(ValueError, match="phi must be"):
        primer.boundary_layer_runs((0.0,))
