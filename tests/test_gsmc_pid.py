"""GSMC (Eqs. (8)-(18)) and PID building blocks — issue #2."""
import numpy as np
import pytest
import scipy.linalg

from ehdob_core import gsmc, pid
from ehdob_core.params import PAPER


def test_A_n_b_n_f_identity():
    A, b = gsmc.nominal_state_matrices()
    f = gsmc.feedforward_gain()
    rng = np.random.default_rng(0)
    for _ in range(5):
        yd = rng.normal(size=4)                # y_d and three derivatives at some instant
        x_d, xd_dot = yd[:3], yd[1:]
        np.testing.assert_allclose(b * (f @ xd_dot), xd_dot - A @ x_d, rtol=1e-12, atol=1e-9)


def test_eigenvalues_of_paper_k():
    K, w, xi = PAPER.nominal
    k1, k2, k3 = PAPER.k
    # closed form det(sI − (A_n − b_n k)) = s³ + (2ξω + Kω²k3)s² + (ω² + Kω²k2)s + Kω²k1
    poly = [1, 2 * xi * w + K * w**2 * k3, w**2 + K * w**2 * k2, K * w**2 * k1]
    eig = np.sort_complex(np.linalg.eigvals(gsmc.closed_loop_matrix()))
    np.testing.assert_allclose(eig, np.sort_complex(np.roots(poly)), rtol=1e-9)
    fast = eig[np.argmin(eig.real)]
    assert fast.real == pytest.approx(-18003, rel=1e-3)
    slow = eig[np.abs(eig.imag) > 0]
    np.testing.assert_allclose(sorted(slow.real), [-1.38, -1.38], atol=0.01)
    assert abs(slow[0].imag) == pytest.approx(1.12, abs=0.01)


def test_switching_function_zero_at_start_for_random_states():
    rng = np.random.default_rng(1)
    t = np.linspace(0, 1, 101)
    for _ in range(20):
        x_e = rng.normal(scale=10, size=(3, t.size)).cumsum(axis=1)
        s = gsmc.switching_function(t, x_e, PAPER.replace(c=tuple(rng.uniform(0.1, 5, 3))))
        assert s[0] == 0.0
        assert np.any(s[1:] != 0)


def test_switching_function_on_sliding_motion_stays_zero():
    # along x_e(t) = expm((A_n − b_n k)t) x_e(0) (Eq. (18)), ṡ = 0 (Eq. (12)), so s ≡ 0
    # (a grid fine enough for the fast pole ≈ −18000 rad/s and its trapezoid integral)
    t = np.linspace(0, 0.02, 8001)
    x_e = gsmc.sliding_error_response(t, [-0.5, 62.8, 0.0])
    s = gsmc.switching_function(t, x_e)
    assert np.max(np.abs(s)) < 1e-3 * np.max(np.abs(x_e))
    assert np.max(np.abs(gsmc.switching_function(t, np.ones((3, t.size)) * [[1], [0], [0]]) )) > 0.1


def test_switching_function_shape_error():
    with pytest.raises(ValueError, match="x_e must have shape"):
        gsmc.switching_function(np.arange(3.0), np.zeros((2, 3)))


def test_control_law_eq10():
    x_e, xd_dot = np.array([1.0, 2.0, 3.0]), np.array([4.0, 5.0, 6.0])
    u = gsmc.control_law(x_e, 0.7, xd_dot)
    assert u == pytest.approx(np.dot(PAPER.k, x_e) + PAPER.q + gsmc.feedforward_gain() @ xd_dot)
    u_sat = gsmc.control_law(x_e, 0.7, xd_dot, switch="sat", phi=2.0)
    assert u_sat == pytest.approx(u - PAPER.q + PAPER.q * 0.35)
    with pytest.raises(ValueError, match="phi"):
        gsmc.control_law(x_e, 0.7, xd_dot, switch="sat")
    with pytest.raises(ValueError, match="switch must be"):
        gsmc.switch_value(0.1, "tanh")


def test_theorem1_check_explains_failures():
    ok = gsmc.check_theorem1()
    assert ok.ok and ok.hurwitz and ok.cb == pytest.approx(18 * 100**2) and not ok.messages
    bad = gsmc.check_theorem1(PAPER.replace(k=(-0.1, 0.2, 0.1)))
    assert not bad.ok and not bad.hurwitz and "condition (1)" in bad.messages[0]
    q_bad = gsmc.check_theorem1(PAPER, d_tilde_bound=0.8)
    assert not q_bad.ok and "condition (2)" in q_bad.messages[0] and q_bad.q_margin == pytest.approx(-0.3)
    with pytest.raises(ValueError, match="k / c violate Theorem 1.*eigenvalue"):
        gsmc.require_theorem1(PAPER.replace(k=(0.3, -0.06, 0.0)))


def test_lqr_and_place_gains():
    k = gsmc.lqr_gain(Q=(0.1, 0.0, 0.0), R=1.0)
    assert k[0] == pytest.approx(np.sqrt(0.1), rel=1e-6)     # k1 = √(q1/R) for this structure
    assert np.all(np.linalg.eigvals(gsmc.closed_loop_matrix(k=k)).real < 0)
    poles = [-20.0, -30.0, -40.0]
    kp = gsmc.place_gain(poles=poles)
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(gsmc.closed_loop_matrix(k=kp)).real), sorted(poles), rtol=1e-8)
    with pytest.raises(ValueError, match="open left half plane"):
        gsmc.place_gain(poles=[-1, -2, 3])
    with pytest.raises(ValueError, match="R must be"):
        gsmc.lqr_gain(R=0.0)
    with pytest.raises(ValueError, match="positive semidefinite"):
        gsmc.lqr_gain(Q=(-1.0, 0.0, 0.0))


def test_sliding_error_response_is_expm():
    t = np.array([0.0, 0.3, 1.7])
    x0 = np.array([-0.5, 62.8, 0.0])
    X = gsmc.sliding_error_response(t, x0)
    for i, ti in enumerate(t):
        np.testing.assert_allclose(X[:, i], scipy.linalg.expm(gsmc.closed_loop_matrix() * ti) @ x0)


def test_gsmc_block_matches_eqs_9_10():
    G = gsmc.gsmc_ss()
    meas, ref, w, s0 = np.array([1.0, 2.0, 3.0]), np.array([1.5, 2.5, 2.0, -4.0]), 0.4, 0.25
    inp = np.concatenate([meas, ref, [w, s0]])
    sigma = np.array([0.7])
    u, s = G.C @ sigma + G.D @ inp
    x_e = ref[:3] - meas
    assert u == pytest.approx(gsmc.control_law(x_e, 1.0, ref[1:]) - PAPER.q + PAPER.q * w)
    assert s == pytest.approx(np.dot(PAPER.c, x_e) - 0.7 - s0)
    assert (G.B @ inp)[0] == pytest.approx(np.asarray(PAPER.c) @ gsmc.closed_loop_matrix() @ x_e)


def test_pid_block():
    P = pid.pid_ss()
    inp = np.array([1.0, 2.0, 3.0, 1.5, 2.5, 0, 0, 0, 0])   # y, ẏ, ÿ, yd, ẏd, ...
    u = (P.C @ [0.4] + P.D @ inp)[0]
    assert u == pytest.approx(PAPER.k_p * 0.5 + PAPER.k_i * 0.4 + PAPER.k_d * 0.5)
    Pf = pid.pid_ss(derivative="filtered", N=500.0)
    # filtered derivative: kd·N s/(s+N) on e; at low frequency ≈ kd·s
    e_to_u = Pf[0, 3]
    w = 1.0
    assert np.squeeze(e_to_u(1j * w)) == pytest.approx(PAPER.k_p + PAPER.k_i / (1j * w) + PAPER.k_d * 1j * w * 500 / (1j * w + 500))
    with pytest.raises(ValueError, match="derivative must be one of"):
        pid.pid_ss(derivative="numeric")
    with pytest.raises(ValueError, match="N"):
        pid.pid_ss(derivative="filtered", N=-1.0)


def test_default_lqr_weights_reproduce_the_paper_k():
    np.testing.assert_allclose(gsmc.lqr_gain(), PAPER.k, atol=5e-5)
    with pytest.raises(ValueError, match="Hurwitz"):
        gsmc.lqr_gain(Q=(0.0, 0.0, 0.0))
    with pytest.raises(ValueError, match="finite"):
        gsmc.lqr_gain(Q=(np.nan, 0.0, 0.0))
    with pytest.raises(ValueError, match="R must be"):
        gsmc.lqr_gain(R=[1.0, 2.0])
    with pytest.raises(ValueError, match="shape"):
        gsmc.lqr_gain(Q=np.eye(2))
    with pytest.raises(ValueError, match="3 finite numbers"):
        gsmc.place_gain(poles=(-1.0, -2.0))
