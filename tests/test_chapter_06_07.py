"""What chapters 06 and 07 add to ehdob_core.montecarlo: draws with friction down to zero (issue 14 §3)."""
import numpy as np
import pytest

import ehdob_core as eh
from ehdob_core import montecarlo as mc
from ehdob_core.params import PAPER


def test_friction_can_be_drawn_down_to_zero_but_the_plant_cannot():
    plants = mc.draw_plants(400, seed=11, spread=mc.FRICTION_TO_ZERO_SPREAD)
    fac = mc.plant_factors(plants)
    f = fac["M_f0"]
    assert np.all((f >= 0) & (f <= 2))
    assert f.min() < 0.05 and f.max() > 1.95            # the whole interval [0, 2] is filled ...
    assert abs(f.mean() - 1) < 0.1                      # ... around the paper's friction
    for name in ("K_a", "omega_h", "xi_h"):             # the plant keeps the default spread
        assert np.all(np.abs(fac[name] - 1) <= mc.DEFAULT_SPREAD[name])
    # the uniform numbers are those of the default draw: only the friction's half-width differs
    f_default = mc.plant_factors(mc.draw_plants(400, seed=11))["M_f0"]
    assert np.allclose((f - 1) * mc.DEFAULT_SPREAD["M_f0"], f_default - 1, rtol=0, atol=1e-12)
    for load in mc.LOADS:                               # any load may vanish ...
        assert min(p.M_f0 for p in mc.draw_plants(50, seed=1, spread={load: 1.0})) >= 0
    with pytest.raises(ValueError, match="may not change sign"):
        mc.draw_plants(3, spread={"M_f0": 1.01})        # ... but not turn into a driving torque
    with pytest.raises(ValueError, match="stays positive"):
        mc.draw_plants(3, spread={"omega_h": 1.0})      # a plant parameter cannot reach zero
    with pytest.raises(ValueError, match="half-width"):
        mc.draw_plants(3, spread={"M_f0": np.nan})


def test_without_friction_the_dob_helps_the_pid_only_where_the_plant_gain_is_below_the_nominal():
    # Without friction the DOB makes the loop behave like the nominal model: PID+DOB on G_p tracks like
    # the PID alone on G_n (an independent run), so it helps exactly where K_a < K_an (lower loop gain).
    p0 = PAPER.replace(M_f0=0.0)
    on_gn = p0.replace(K_a=PAPER.K_an, omega_h=PAPER.omega_hn, xi_h=PAPER.xi_hn)
    assert np.isclose(eh.simulate("pid+dob", params=p0).rms(1, 2), eh.simulate("pid", params=on_gn).rms(1, 2),
                      rtol=2e-3)
    plants = [p0.replace(K_a=f * PAPER.K_an) for f in (0.9, 0.97, 1.03, 1.1)]
    res = mc.run_monte_carlo(["pid", "pid+dob"], plants, progress=False)
    helps = res.rms[1] < res.rms[0]
    assert helps.tolist() == [p.K_a < PAPER.K_an for p in plants]
    # with the paper's friction the DOB helps on every one of these plants
    res_f = mc.run_monte_carlo(["pid", "pid+dob"], [p.replace(M_f0=PAPER.M_f0) for p in plants], progress=False)
    assert np.all(res_f.rms[1] < res_f.rms[0])
