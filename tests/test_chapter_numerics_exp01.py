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
    assert np.isclose(r["v_p"][-1], PAPER.K_a, rtol=1e-2) and np.isclose(r["v_n"][-1], PAPER.K_an, rtol=1e-2)
    assert np.isclose(np.gradient(r["y_n"], t)[-1], PAPER.K_an, rtol=1e-2)          # a ramp of slope K_an
    xi = PAPER.xi_h                                                                  # second-order overshoot
    assert np.isclose(r["v_p"].max() / PAPER.K_a - 1, np.exp(-np.pi * xi / np.sqrt(1 - xi**2)), atol=2e-3)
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
