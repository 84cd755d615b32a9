"""Tests of ehdob_core.symbolic: the derivations agree with the paper's equations."""
import numpy as np
import pytest
import sympy as sp

from ehdob_core import symbolic as S

# Paper's Sec. 4 numbers, typed here on purpose: the test checks the symbolic
# polynomial against an independently built numpy matrix.
K_AN, OMEGA_HN, XI_HN = 18.0, 100.0, 0.30
K_GAIN = (0.3162, 0.2207, 0.0997)


def is_zero(expr) -> bool:
    return sp.simplify(expr) == 0


def is_zero_matrix(m) -> bool:
    return sp.simplify(m) == sp.zeros(*m.shape)


# --- Section 3.1: DOB loop, Eqs. (3)-(5) -------------------------------------
@pytest.fixture(scope="module")
def dob():
    return S.dob_loop_transfer_functions()


def test_derived_transfer_functions_equal_eqs_4_5(dob):
    assert is_zero(dob.G_UY - dob.G_UY_paper)
    assert is_zero(dob.G_DY - dob.G_DY_paper)


def test_sign_flipped_eq_4_is_detected(dob):
    wrong = S.G_p * S.G_n / (S.G_n - (S.G_p - S.G_n) * S.Q)
    assert not is_zero(dob.G_UY - wrong)


def test_limits_inside_and_outside_q_bandwidth(dob):
    assert is_zero(dob.Q_to_1[0] - S.G_n) and is_zero(dob.Q_to_1[1])
    assert is_zero(dob.Q_to_0[0] - S.G_p) and is_zero(dob.Q_to_0[1] - S.G_p)


def test_nominal_plant_gives_estimate_q_times_d(dob):
    nominal = {S.G_p: S.G_n}
    assert is_zero(dob.d_hat.subs(nominal) - S.Q * S.d)
    assert is_zero(dob.G_UY.subs(nominal) - S.G_n)
    assert is_zero(dob.G_DY.subs(nominal) - S.G_n * (1 - S.Q))


# --- Section 3.1: Q-filter, Eq. (7) ------------------------------------------
def test_binomial_filter_is_eq_7():
    assert is_zero(S.binomial_q_filter() - S.q_filter_paper())


def test_eq_7_relative_degree_dc_gain_and_sensitivity_zero():
    Q = S.q_filter_paper()
    assert S.relative_degree(Q) == 3
    assert Q.subs(S.s, 0) == 1
    assert S.order_of_zero_at_origin(1 - Q) == 2
    tau, s = S.tau, S.s
    assert is_zero(1 - Q - tau**2 * s**2 * (tau**2 * s**2 + 4 * tau * s + 6) / (tau * s + 1) ** 4)


@pytest.mark.parametrize("order,rel", [(1, 1), (3, 1), (3, 2), (4, 3), (5, 2), (6, 6)])
def test_binomial_filter_family(order, rel):
    Q = S.binomial_q_filter(order=order, rel_degree=rel)
    assert S.relative_degree(Q) == rel
    assert Q.subs(S.s, 0) == 1
    assert S.order_of_zero_at_origin(1 - Q) == order - rel + 1


def test_binomial_filter_rejects_bad_relative_degree():
    with pytest.raises(ValueError, match="rel_degree"):
        S.binomial_q_filter(order=3, rel_degree=4)


def test_relative_degree_of_model_and_its_inverse():
    assert S.relative_degree(S.nominal_model()) == 3
    assert S.relative_degree(1 / S.nominal_model()) == -3


def test_eq_7_makes_q_gn_inverse_proper_with_high_frequency_gain():
    assert S.q_times_gn_inverse_is_proper()
    Qgi = S.q_filter_paper() / S.nominal_model()
    assert S.relative_degree(Qgi) == 0
    expected = 4 / (S.K_an * S.omega_hn**2 * S.tau**3)
    assert is_zero(S.high_frequency_gain(Qgi) - expected)
    assert is_zero(sp.limit(Qgi, S.s, sp.oo) - expected)


def test_low_order_q_is_not_proper():
    wrong = 1 / (S.tau * S.s + 1) ** 2
    assert not S.q_times_gn_inverse_is_proper(wrong)
    assert S.high_frequency_gain(wrong / S.nominal_model()) == sp.zoo
    assert S.high_frequency_gain(wrong) == 0


def test_steps_and_ramps_rejected_parabola_not():
    Q = S.q_filter_paper()
    assert S.residual_disturbance_final_value(Q, 0) == 0
    assert S.residual_disturbance_final_value(Q, 1) == 0
    assert is_zero(S.residual_disturbance_final_value(Q, 2) - 12 * S.tau**2)


# --- Section 3.2: error system, Eqs. (13)-(14) --------------------------------
def test_error_system_equals_eq_13_14():
    es = S.error_system()
    assert is_zero_matrix(es.residual)
    assert is_zero_matrix(es.feedforward_residual)
    assert es.d_tilde_1 == -S.d_tilde


def test_error_system_fails_without_feedforward():
    es = S.error_system()
    A_n, b_n = S.nominal_state_space()
    no_ff = A_n * S.x_e + b_n * (-S.u + es.d_tilde_1)
    assert not is_zero_matrix(es.x_e_dot - no_ff)


# --- Switching function, Eqs. (9), (12) --------------------------------------
def test_switching_function_vanishes_at_zero():
    assert S.switching_function_at_zero() == 0
    assert S.switching_function() != 0


def test_switching_function_derivative_is_eq_12():
    assert S.switching_function_derivative().residual == 0


# --- Lyapunov step, Eqs. (11)-(15) --------------------------------------------
@pytest.fixture(scope="module")
def lyap():
    return S.lyapunov_step()


def test_s_dot_under_control_law(lyap):
    assert is_zero(lyap.s_dot - lyap.s_dot_claimed)
    assert is_zero(lyap.c_b_n - S.c[2] * S.K_an * S.omega_hn**2)
    assert not lyap.s_dot.has(S.y_d)  # feedforward cancelled the reference


def test_v_dot_equals_claim_and_eq_15(lyap):
    paper = lyap.V_dot_paper.subs(S.d_tilde_1, -S.d_tilde)
    assert is_zero(lyap.V_dot - lyap.V_dot_claimed)
    assert is_zero(lyap.V_dot - paper)
    for sign in (1, -1):  # exhaustive check without the sgn² = 1 reduction
        raw = (sign * S.abs_s * lyap.s_dot).subs(S.sgn_s, sign)
        assert is_zero(raw - lyap.V_dot_claimed.subs(S.sgn_s, sign))


def _v_dot_cases(lyap, c3, q_value):
    """V̇, factored so its sign is decidable, for both signs of s and of d̃ (|d̃| = δ > 0)."""
    delta = sp.Symbol("delta", positive=True)
    return [
        sp.factor(lyap.V_dot.subs({S.sgn_s: sg, S.d_tilde: dsg * delta, S.c[2]: c3, S.q: q_value(delta)}))
        for sg in (1, -1) for dsg in (1, -1)
    ]


def test_v_dot_negative_iff_cb_positive_and_q_exceeds_disturbance(lyap):
    eps = sp.Symbol("epsilon", positive=True)
    gamma = sp.Symbol("gamma", positive=True)
    # c3 > 0 and q > |d̃|: V̇ < 0 in every case
    assert all(v.is_negative for v in _v_dot_cases(lyap, gamma, lambda dl: dl + eps))
    # q < |d̃|: some case has V̇ > 0
    assert any(v.is_positive for v in _v_dot_cases(lyap, gamma, lambda dl: dl / 2))
    # c3 < 0 (c·b_n < 0, the condition Theorem 1 omits): V̇ > 0 although q > |d̃|
    assert all(v.is_positive for v in _v_dot_cases(lyap, -gamma, lambda dl: dl + eps))


def test_reduce_sign():
    assert S.reduce_sign(S.sgn_s**3 + 2 * S.sgn_s**2) == S.sgn_s + 2


# --- Equivalent control and sliding motion, Eqs. (16)-(18) --------------------
def test_equivalent_control_eq_17_and_sliding_motion_eq_18():
    eq = S.equivalent_control()
    assert is_zero(eq.u_1eq - eq.u_1eq_paper)
    assert is_zero_matrix(eq.x_e_dot - eq.x_e_dot_paper)


def test_characteristic_polynomial_closed_form():
    K, w, xi, s = S.K_an, S.omega_hn, S.xi_hn, S.s
    k1, k2, k3 = S.k
    closed = s**3 + (2 * xi * w + K * w**2 * k3) * s**2 + (w**2 + K * w**2 * k2) * s + K * w**2 * k1
    assert is_zero(S.sliding_characteristic_polynomial() - closed)


def test_characteristic_roots_match_numpy_eigenvalues_at_paper_numbers():
    values = {S.K_an: K_AN, S.omega_hn: OMEGA_HN, S.xi_hn: XI_HN, **dict(zip(S.k, K_GAIN))}
    poly = sp.Poly(S.sliding_characteristic_polynomial().subs(values), S.s)
    roots = np.roots([float(a) for a in poly.all_coeffs()])
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [0.0, -OMEGA_HN**2, -2 * XI_HN * OMEGA_HN]])
    b = np.array([[0.0], [0.0], [K_AN * OMEGA_HN**2]])
    eig = np.linalg.eigvals(A - b @ np.array([K_GAIN]))
    np.testing.assert_allclose(np.sort_complex(roots), np.sort_complex(eig), rtol=1e-9)
    assert np.all(eig.real < 0)  # condition (1) of Theorem 1 holds for the paper's k
