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
