"""State estimators of ehdob_core.measurement: the state-variable differentiator and the Luenberger observer."""
import numpy as np
import pytest
import scipy.linalg
import control as ct

from ehdob_core import measurement as me
from ehdob_core.gsmc import nominal_state_matrices
from ehdob_core.params import PAPER

C_POS = np.array([[1.0, 0.0, 0.0]])          # the observer measures the position only


# ---------------------------------------------------------------------------
# differentiator: [y, ẏ, ÿ] estimates = [1, s, s²]·F(s)·y_meas, F = ω_f³/(s + ω_f)³
# ---------------------------------------------------------------------------
@pytest.mark.parametrize("omega_f", [50.0, me.DEFAULT_OMEGA_F, 3000.0, 2e4])
def test_differentiator_channels_are_powers_of_s_times_F(omega_f):
    D = me.differentiator_ss(omega_f)
    assert D.input_labels == ["y_meas"] and D.output_labels == ["y", "ydot", "yddot"]
    w = omega_f * np.array([1e-3, 0.1, 0.5, 1.0, 2.0, 10.0, 100.0])
    H = ct.frequency_response(D, omega=w).complex            # (3 outputs, 1 input, len(w))
    jw = 1j * w
    F = omega_f**3 / (jw + omega_f) ** 3
    for i in range(3):
        np.testing.assert_allclose(H[i, 0], jw**i * F, rtol=1e-9, atol=0)


def test_differentiator_bandwidth_and_lag():
    wf = 500.0
    H = ct.frequency_response(me.differentiator_ss(wf), omega=np.array([wf])).complex
    F = H[0, 0, 0]
    assert abs(F) == pytest.approx(2 ** -1.5, rel=1e-12)     # |F(jω_f)| = (1/√2)³
    assert np.angle(F) == pytest.approx(-3 * np.pi / 4, rel=1e-12)   # 3 × 45° of lag at ω_f
    assert me.differentiator_ss(wf).dcgain()[0] == pytest.approx(1.0)   # unit gain for the position


def test_differentiator_states_are_successive_derivatives():
    # companion form: the states are ŷ, ŷ', ŷ'' themselves (ẋ₀ = x₁, ẋ₁ = x₂), output = state
    D = me.differentiator_ss(1234.0)
    np.testing.assert_array_equal(D.C, np.eye(3))
    np.testing.assert_array_equal(D.D, np.zeros((3, 1)))
    np.testing.assert_array_equal(D.A[:2], [[0.0, 1.0, 0.0], [0.0, 0.0, 1.0]])
    np.testing.assert_allclose(np.linalg.eigvals(D.A), -1234.0, rtol=1e-4)   # triple pole at −ω_f


def test_differentiator_recovers_derivatives_of_a_parabola():
    # y = t²: after the filter transient the estimates lag by 3/ω_f, ÿ is exact (final-value theorem)
    wf = 2000.0
    t = np.linspace(0.0, 0.05, 5001)
    resp = ct.forced_response(me.differentiator_ss(wf), t, t**2)
    y_hat, yd_hat, ydd_hat = resp.outputs
    late = t > 20 / wf
    lag = 3.0 / wf
    np.testing.assert_allclose(ydd_hat[late], 2.0, rtol=1e-6)
    np.testing.assert_allclose(yd_hat[late], 2.0 * (t[late] - lag), rtol=1e-6, atol=1e-9)
    # F(s)·1/s³·2 = 2/s³ − 6/(ω_f s²) + 12/(ω_f² s) + ...: (t − 3/ω_f)² + 3/ω_f²
    np.testing.assert_allclose(y_hat[late], (t[late] - lag) ** 2 + 3.0 / wf**2, rtol=1e-6, atol=1e-10)


@pytest.mark.parametrize("bad", [0.0, -1.0, np.inf, np.nan])
def test_differentiator_rejects_bad_bandwidth(bad):
    with pytest.raises(ValueError, match="omega_f"):
        me.differentiator_ss(bad)


# ---------------------------------------------------------------------------
# observer: x̂' = A_n x̂ + b_n u_c + L (y_meas − x̂₁)
# ---------------------------------------------------------------------------
# control.place (scipy's place_poles) meets poles 100x faster than ω_hn only to ~3e-5 relative
# (L ~ |p|³ ~ 1e13 there); the slower sets are met to ~1e-9.
@pytest.mark.parametrize("poles, rtol", [(me.DEFAULT_OBSERVER_POLES, 1e-8), ((-30.0, -40.0, -50.0), 1e-8),
                                         ((-200.0 + 150.0j, -200.0 - 150.0j, -500.0), 1e-8),
                                         ((-3e4, -3.2e4, -3.4e4), 1e-4)])
def test_observer_poles_are_the_requested_ones(poles, rtol):
    O = me.observer_ss(PAPER, poles)
    A, b = nominal_state_matrices(PAPER)
    L = O.B[:, 0]
    np.testing.assert_allclose(O.B[:, 1], b, rtol=1e-12)                 # input path copies the model
    np.testing.assert_allclose(O.A, A - np.outer(L, C_POS[0]), rtol=1e-9, atol=1e-6 * np.abs(O.A).max())
    eig = np.sort_complex(np.linalg.eigvals(A - np.outer(L, C_POS[0])))
    np.testing.assert_allclose(eig, np.sort_complex(np.asarray(poles, complex)), rtol=rtol)
    # the same by the characteristic polynomial of A_n − L C, written out for the companion A_n:
    # s³ + (a2 + l1) s² + (a1 + a2 l1 + l2) s + (a1 l1 + a2 l2 + l3), a1 = ω_hn², a2 = 2 ξ_hn ω_hn
    a1, a2 = -A[2, 1], -A[2, 2]
    l1, l2, l3 = L
    coef = np.array([1.0, a2 + l1, a1 + a2 * l1 + l2, a1 * l1 + a2 * l2 + l3])
    np.testing.assert_allclose(coef, np.real(np.poly(np.asarray(poles, complex))), rtol=rtol)


def test_observer_labels_and_model_follow_params():
    p = PAPER.replace(K_an=12.0, omega_hn=80.0, xi_hn=0.5)
    O = me.observer_ss(p, control_input="u")
    assert O.input_labels == ["y_meas", "u"] and O.output_labels == ["y", "ydot", "yddot"]
    np.testing.assert_array_equal(O.C, np.eye(3))
    A, b = nominal_state_matrices(p)
    np.testing.assert_allclose(O.B[:, 1], b)
    np.testing.assert_allclose(O.A + np.outer(O.B[:, 0], C_POS[0]), A, atol=1e-6)
    assert me.observer_ss(PAPER).input_labels == ["y_meas", "v"]          # default: driven by v


@pytest.mark.parametrize("poles", [me.DEFAULT_OBSERVER_POLES, (-60.0, -80.0 + 40.0j, -80.0 - 40.0j)])
def test_observer_converges_to_the_nominal_plant_state(poles):
    # open loop: nominal plant and observer driven by the same input; the error obeys
    # ε' = (A_n − L C) ε exactly, whatever the input, so ε(t) = expm((A_n − L C) t) ε(0)
    A, b = nominal_state_matrices(PAPER)
    plant = ct.ss(A, b.reshape(3, 1), np.eye(3), np.zeros((3, 1)), inputs=["u"],
                  outputs=["x0", "x1", "x2"], name="nominal")
    obs = me.observer_ss(PAPER, poles, control_input="u")
    obs = ct.ss(obs.A, obs.B, obs.C, obs.D, inputs=["x0", "u"], outputs=["xh0", "xh1", "xh2"], name="obs")
    both = ct.interconnect([plant, obs], inplist=["u"], outlist=["x0", "x1", "x2", "xh0", "xh1", "xh2"])
    slowest = min(abs(np.real(poles)))
    t = np.linspace(0.0, 30.0 / slowest, 4001)
    u = 0.3 * np.sin(2 * np.pi * 5 * t) + 0.1 * np.sign(np.sin(2 * np.pi * 23 * t))
    x0 = np.array([0.5, 10.0, -200.0])               # plant state (deg, deg/s, deg/s²)
    resp = ct.forced_response(both, t, u, X0=np.concatenate([x0, np.zeros(3)]))
    x, xh = resp.outputs[:3], resp.outputs[3:]
    err = x - xh
    Aerr = A - np.outer(obs.B[:, 0], C_POS[0])
    pred = np.stack([scipy.linalg.expm(Aerr * tk) @ x0 for tk in t[::400]], axis=1)
    scale = np.abs(x0)[:, None] + 1.0
    np.testing.assert_allclose(err[:, ::400] / scale, pred / scale, atol=1e-6)
    late = t > 15.0 / slowest
    assert np.max(np.abs(err[:, late]) / scale) < 1e-3          # converged to the true state
    assert np.max(np.abs(err[:, 0] - x0)) == 0.0                 # and it started wrong


@pytest.mark.parametrize("bad", [(-1.0, 2.0, -3.0), (-1.0, 0.0, -3.0), (-1.0, -2.0), (-1.0, -2.0, -3.0, -4.0),
                                 (-1.0, np.nan, -3.0), (-1.0, -np.inf, -3.0), (1j, -1j, -1.0)])
def test_observer_rejects_bad_poles(bad):
    with pytest.raises(ValueError, match="observer_poles"):
        me.observer_ss(PAPER, bad)


def test_defaults_are_consistent():
    assert me.MEASUREMENTS == ("exact", "differentiator", "observer")
    assert me.DEFAULT_OMEGA_F > 0
    assert all(p < 0 for p in me.DEFAULT_OBSERVER_POLES) and len(me.DEFAULT_OBSERVER_POLES) == 3
