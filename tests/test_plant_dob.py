"""Plant (Eq. (1)), loads (Eq. (2)) and the DOB (Eqs. (3)-(7)) — issue #2."""
import numpy as np
import pytest
import control as ct

from ehdob_core import dob, plant
from ehdob_core.params import PAPER

W = np.logspace(-1, 4, 200)


def freq(sys, w=W):
    return np.squeeze(sys(1j * w))


def test_plant_tf_matches_eq1_and_state_space():
    K, wh, xi = PAPER.plant
    G = plant.actual_plant_tf()
    s = 1j * W
    expected = K / (s * (s**2 / wh**2 + 2 * xi * s / wh + 1))
    np.testing.assert_allclose(freq(G), expected, rtol=1e-10)
    P = plant.plant_ss(PAPER, load="none")
    np.testing.assert_allclose(freq(P[0, 0]), expected, rtol=1e-9)
    # outputs are the states [y, ẏ, ÿ]: ẏ = s·y, ÿ = s²·y
    np.testing.assert_allclose(freq(P[1, 0]), s * expected, rtol=1e-9)
    np.testing.assert_allclose(freq(P[2, 0]), s**2 * expected, rtol=1e-9)


def test_load_torques_units_and_sign():
    T = plant.load_torques(10.0, 57.29577951308232, 0.0)   # 1 rad/s
    assert T["T_f"] == PAPER.M_f0
    np.testing.assert_allclose(T["T_d"], PAPER.K_d, rtol=1e-12)
    np.testing.assert_allclose(T["T_p"], PAPER.K_p * np.deg2rad(10.0), rtol=1e-12)
    d = plant.equivalent_disturbance(10.0, 57.29577951308232, 0.0)
    np.testing.assert_allclose(d, -T["T_L"] / PAPER.K_t)          # opposes motion
    assert plant.equivalent_disturbance(1.0, 1.0, 1.0, load="none") == 0.0
    assert plant.load_torques(0, 0, 0)["T_f"] == 0.0             # sgn(0) = 0


def test_plant_ss_disturbance_output_equals_equivalent_disturbance():
    P = plant.plant_ss(PAPER)
    x = np.array([3.0, -20.0, 150.0])
    d_out = P.C[3] @ x + P.D[3, 1] * np.sign(x[1])
    assert d_out == pytest.approx(plant.equivalent_disturbance(*x))


def test_unknown_load_model():
    with pytest.raises(ValueError, match="load must be one of"):
        plant.plant_ss(PAPER, load="heavy")


def test_q_filter_is_eq7():
    tau = PAPER.tau
    Q = dob.q_filter(tau)
    s = 1j * W
    np.testing.assert_allclose(freq(Q), (4 * tau * s + 1) / (tau * s + 1) ** 4, rtol=1e-12)
    assert abs(Q(0) - 1.0) < 1e-15                                  # Q(0) = 1
    assert dob.relative_degree(Q) == 3


def test_one_minus_q_has_double_zero_at_origin():
    Q = dob.q_filter(0.015)
    eps = np.array([1e-3, 1e-4])
    one_minus = np.abs(1 - np.squeeze(Q(1j * eps)))
    # |1 − Q(jε)| ∝ ε²: ratio 100 for a decade
    assert one_minus[0] / one_minus[1] == pytest.approx(100.0, rel=1e-3)
    # steps and ramps rejected: the final value of (1 − Q)/s and (1 − Q)/s² is 0
    num = np.polysub(Q.den[0][0], np.pad(Q.num[0][0], (len(Q.den[0][0]) - len(Q.num[0][0]), 0)))
    assert np.allclose(num[-2:], 0.0) and abs(num[-3]) > 0


@pytest.mark.parametrize("order,rel", [(4, 3), (3, 3), (5, 3), (2, 1)])
def test_binomial_family(order, rel):
    Q = dob.binomial_q_filter(0.01, order, rel)
    assert dob.relative_degree(Q) == rel
    assert abs(Q(0) - 1) < 1e-14
    zeros_at_origin = order - rel + 1
    num = np.polysub(Q.den[0][0], np.pad(Q.num[0][0], (order + 1 - len(Q.num[0][0]), 0)))
    assert np.allclose(num[len(num) - zeros_at_origin:], 0) and abs(num[len(num) - zeros_at_origin - 1]) > 0


def test_q_gn_inverse_proper_with_closed_form_hf_gain():
    Q, Gn = dob.q_filter(PAPER.tau), plant.nominal_plant_tf()
    QG = dob.q_gn_inverse(Q, Gn)
    assert dob.is_proper(QG) and dob.relative_degree(QG) == 0
    expected = 4.0 / (PAPER.K_an * PAPER.omega_hn**2 * PAPER.tau**3)
    assert dob.high_frequency_gain(QG) == pytest.approx(expected, rel=1e-12)
    assert abs(np.squeeze(QG(1j * 1e9)) - expected) / expected < 1e-5
    dob.check_q_properness(Q, Gn)   # does not raise


def test_improper_q_is_rejected():
    Q2 = dob.binomial_q_filter(0.015, 2, 2)   # relative degree 2 < 3
    assert not dob.is_proper(dob.q_gn_inverse(Q2, plant.nominal_plant_tf()))
    with pytest.raises(ValueError, match="improper.*relative degree of Q \\(2\\).*G_n \\(3\\)"):
        dob.check_q_properness(Q2, plant.nominal_plant_tf())
    with pytest.raises(ValueError, match="infinite"):
        dob.high_frequency_gain(dob.q_gn_inverse(Q2, plant.nominal_plant_tf()))


@pytest.mark.parametrize("bad", [0.0, -0.01, np.nan, np.inf])
def test_bad_tau(bad):
    with pytest.raises(ValueError, match="tau must be a finite number > 0"):
        dob.q_filter(bad)


def test_bad_order_rel_degree():
    with pytest.raises(ValueError, match="rel_degree"):
        dob.binomial_q_filter(0.01, 3, 4)
    with pytest.raises(ValueError, match="order"):
        dob.binomial_q_filter(0.01, 0, 1)


def test_G_UY_G_DY_match_eqs_4_5():
    Gp, Gn, Q = (freq(g) for g in (plant.actual_plant_tf(), plant.nominal_plant_tf(), dob.q_filter()))
    guy, gdy = dob.loop_transfer_functions()
    den = Gn + (Gp - Gn) * Q
    np.testing.assert_allclose(freq(guy), Gp * Gn / den, rtol=1e-8)
    np.testing.assert_allclose(freq(gdy), Gp * Gn * (1 - Q) / den, rtol=1e-6, atol=1e-14)


def test_G_UY_equals_G_n_when_plant_is_nominal():
    p = PAPER.nominal_as_actual()
    guy, gdy = dob.loop_transfer_functions(params=p)
    Gn = freq(plant.nominal_plant_tf(p))
    np.testing.assert_allclose(freq(guy), Gn, rtol=1e-9)
    guy_tf, _ = dob.loop_transfer_functions(params=p, as_tf=True)
    np.testing.assert_allclose(freq(guy_tf), Gn, rtol=1e-6)


def test_low_frequency_band_as_tau_shrinks():
    w = np.logspace(-1, 1, 30)     # well below ω_h and 1/τ
    Gn = freq(plant.nominal_plant_tf(), w)
    errs_uy, errs_dy = [], []
    for tau in (0.03, 0.01, 0.003):
        guy, gdy = dob.loop_transfer_functions(params=PAPER.replace(tau=tau))
        errs_uy.append(np.max(np.abs(freq(guy, w) / Gn - 1)))
        errs_dy.append(np.max(np.abs(freq(gdy, w) / Gn)))
    # 1 − Q ≈ 6τ²s² at low frequency: each τ step (×1/3) cuts the deviation by ≈ 9
    for errs in (errs_uy, errs_dy):
        assert errs[0] / errs[1] > 5 and errs[1] / errs[2] > 5 and errs[2] < 1e-2


def test_dob_ss_realises_Q_Gn_inverse_and_minus_Q():
    D = dob.dob_ss()
    assert D.nstates == 4
    np.testing.assert_allclose(freq(D[0, 0]), freq(dob.q_gn_inverse(dob.q_filter(), plant.nominal_plant_tf())), rtol=1e-8)
    np.testing.assert_allclose(freq(D[0, 1]), -freq(dob.q_filter()), rtol=1e-8)


def test_dob_rest_state_gives_no_initial_kick():
    D = dob.dob_ss()
    x = dob.dob_rest_state(D, 0.5)
    np.testing.assert_allclose(D.A @ x + D.B @ [0.5, 0.0], 0.0, atol=1e-6 * np.abs(D.B).max())
    assert abs(D.C @ x + D.D @ [0.5, 0.0])[0] < 1e-9
    # starting at zero instead would kick d̂ by the high-frequency gain times y(0)
    assert abs((D.D @ [0.5, 0.0])[0]) > 1.0


def test_small_gain_margin():
    m = dob.small_gain_margin()
    assert 0 < m < 1      # the paper's τ is robustly stable against the model error
    taus, margins = dob.tau_robust_range(taus=[1e-4, 0.015, 0.1])
    assert margins[0] > margins[1] > margins[2]   # a faster Q sees more of Δ


def test_dob_steady_motion_state():
    D = dob.dob_ss()
    y0, yd0 = 0.3, 62.8
    x = dob.dob_steady_motion_state(D, y0, yd0, PAPER.K_an)
    v0 = yd0 / PAPER.K_an
    assert abs((D.C @ x + D.D @ [y0, v0])[0]) < 1e-9            # d̂(0) = 0
    # the state keeps d̂ = 0 along y = y0 + ẏ0 t, v = v0 (steady motion of the nominal plant)
    t = np.linspace(0, 0.2, 2001)
    resp = ct.forced_response(D, t, np.vstack([y0 + yd0 * t, np.full(t.size, v0)]), X0=x)
    assert np.max(np.abs(resp.outputs)) < 1e-6
    np.testing.assert_allclose(dob.dob_steady_motion_state(D, y0, 0.0, PAPER.K_an), dob.dob_rest_state(D, y0))
