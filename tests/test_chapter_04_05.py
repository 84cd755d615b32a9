"""Package functions added for chapters 04 and 05 (checked against independent results).

* ``load="reversed"`` (ehdob_core.plant): the same torques, the opposite sign.
* ehdob_core.reproduce: the sliding band and fraction, the return to the surface,
  the residual d̃ of Eq. (8) and the split of the error into Eq. (18) and its input,
  the readings of the loads.
"""
from __future__ import annotations

import numpy as np
import pytest

import ehdob_core as eh
from ehdob_core import PAPER, gsmc, plant
from ehdob_core import reproduce as rp


# ----------------------------------------------------------------------------- the reversed load
def test_reversed_load_is_the_negated_disturbance():
    rng = np.random.default_rng(1)
    y, yd, ydd = rng.normal(size=(3, 50)) * [[10.0], [60.0], [400.0]]
    d = plant.equivalent_disturbance(y, yd, ydd, PAPER, load="paper")
    d_rev = plant.equivalent_disturbance(y, yd, ydd, PAPER, load="reversed")
    np.testing.assert_allclose(d_rev, -d, rtol=0, atol=0)
    # the book's d opposes the motion: −T_L/K_t from the torques of Eq. (2)
    np.testing.assert_allclose(d, -plant.load_torques(y, yd, ydd, PAPER)["T_L"] / PAPER.K_t, rtol=1e-12)
    # in the plant: ẋ = A x + b (v + d) with the load's linear part folded in with the other sign
    A, b = plant.companion_matrices(*PAPER.plant)
    l, m = plant.load_coefficients(PAPER, "paper")
    np.testing.assert_allclose(plant.plant_ss(PAPER, "reversed").A, A + np.outer(b, l), rtol=1e-12)
    assert plant.load_coefficients(PAPER, "reversed")[1] == -m < 0


def test_reversed_friction_helps_the_pid():
    """Friction that aids motion supplies a term in phase with ẏ_d: it cancels part of the PID's lag."""
    base = eh.simulate("pid", 2.0, load="paper").rms(1, 2)
    none = eh.simulate("pid", 2.0, load="none").rms(1, 2)
    rev = eh.simulate("pid", 2.0, load="reversed").rms(1, 2)
    assert rev < none < base


# ----------------------------------------------------------------------------- Eq. (8) and Eq. (18)
def test_nominal_residual_is_d_minus_dhat_when_the_plant_is_the_model():
    """With G_p = G_n, Eq. (8) is exact and its d̃ is the DOB's residual d − d̂ (Eq. (19): v = u − d̂)."""
    r = eh.simulate("dob+gsmc", 0.5, params=PAPER.nominal_as_actual())
    np.testing.assert_allclose(rp.nominal_residual(r), r.d - r.d_hat, rtol=0, atol=1e-9)
    # and with the paper's model error it is not (the model error is part of d̃, erratum E19)
    r = eh.simulate("dob+gsmc", 0.5)
    assert np.max(np.abs(rp.nominal_residual(r) - (r.d - r.d_hat))) > 0.1


def test_error_is_eq18_plus_the_response_to_its_input():
    r = eh.simulate("dob+gsmc", 1.0)
    dec = rp.error_decomposition(r)
    np.testing.assert_allclose(dec["e_free"], rp.sliding_prediction(r.t), rtol=0, atol=0)
    resid = np.max(np.abs(r.e - dec["e_free"] - dec["e_forced"]))
    assert resid < 0.01 * np.max(np.abs(dec["e_forced"]))         # the split is exact up to the hold
    np.testing.assert_allclose(dec["forcing"], PAPER.q * r.w + dec["d_tilde"], rtol=0, atol=0)
    # ṡ = −c·b_n (q w + d̃): s is the running integral of the input
    _, b_n = gsmc.nominal_state_matrices(PAPER)
    s_int = -float(np.asarray(PAPER.c) @ b_n) * np.concatenate([[0.0], np.cumsum(dec["forcing"][:-1])]) * r.h
    assert np.max(np.abs(s_int - r.s)) < 0.05 * np.max(np.abs(r.s))


def test_ideal_case_slides_from_the_start():
    """G_p = G_n, no load, x(0) = x_d(0): only the relay's own chatter as input, the run stays on the surface."""
    Pn = PAPER.nominal_as_actual()
    r = eh.simulate("gsmc", 1.0, params=Pn, load="none", x0=rp.matched_x0(Pn))
    assert rp.sliding_fraction(r) == 1.0 and rp.surface_return_time(r) == 0.0
    dec = rp.error_decomposition(r)
    assert np.max(np.abs(dec["e_free"])) == 0.0 and np.max(np.abs(dec["e_forced"])) < 1e-3
    assert np.max(np.abs(r.e - dec["e_forced"])) < 1e-6


def test_paper_run_leaves_the_surface_at_once():
    r = eh.simulate("dob+gsmc", 1.0)
    assert rp.sliding_band(r) == pytest.approx(2 * 180000.0 * PAPER.q * r.h)      # c·b_n = c₃·K_an·ω_hn²
    assert rp.sliding_fraction(r, 0, 0.2) < 0.1 and rp.sliding_fraction(r, 0.5, 1.0) > 0.5
    assert 0.05 < rp.surface_return_time(r) < 0.5
    with pytest.raises(ValueError, match="switching function"):
        rp.sliding_band(eh.simulate("pid", 0.1))


# ----------------------------------------------------------------------------- the load readings
def test_load_readings_book_row_is_the_paper_run_and_units_scale_the_coefficients():
    rows = rp.load_readings(2.0, windows=((1.0, 2.0),), readings=["book (opposing, per rad)", "per degree"])
    book, deg = rows
    assert book["rms"]["pid"] == eh.simulate("pid", 2.0).rms(1, 2)
    p = PAPER.replace(J=PAPER.J * 180 / np.pi, K_d=PAPER.K_d * 180 / np.pi, K_p=PAPER.K_p * 180 / np.pi)
    assert deg["rms"]["pid+dob"] == pytest.approx(eh.simulate("pid+dob", 2.0, params=p).rms(1, 2), rel=1e-12)
    assert "| per degree | 1-2 |" in rp.load_readings_markdown(rows)
    with pytest.raises(ValueError, match="unknown load reading"):
        rp.load_readings(2.0, readings=["per furlong"])
