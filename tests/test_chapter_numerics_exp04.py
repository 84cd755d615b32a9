"""Experiments moved from chapters 4, 8 and 7 into the package, anchored on independent values.

Short horizons and hand-made inputs: each new function is checked against a
direct :func:`ehdob_core.simulate` run, an analytic value or a hand computation.
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest
import scipy.linalg

import ehdob_core as eh
from ehdob_core import gsmc
from ehdob_core import reproduce as rp
from ehdob_core.params import PAPER


# --------------------------------------------------------------------------- chapter 4
def test_actuator_peaks_gsmc_kick_is_eq10_at_t0():
    r = eh.simulate("dob+gsmc", 0.05)
    a = rp.actuator_peaks({"dob+gsmc": r}, (0.02, 0.05))["dob+gsmc"]
    assert np.isclose(a["peak"], gsmc.initial_control(PAPER), rtol=1e-9) and a["t_peak"] == 0.0
    m = (r.t >= 0.02) & (r.t <= 0.05)
    assert np.isclose(a["steady"], np.max(np.abs(r.v[m])), rtol=1e-12)
    with pytest.raises(ValueError, match="window"):
        rp.actuator_peaks({"dob+gsmc": r}, (0.05, 0.02))


def test_verdict_lines_write_the_numbers_given():
    w = dict(window=(0.0, 2.0), rms={"pid": 0.5, "pid+dob": 0.25, "dob+gsmc": 1.0}, holds=False,
             rms_holds=False, max_holds=True)
    line, = rp.verdict_lines({"windows": [w]})
    assert line == ("0-2 s: RMS PID 0.5, PID+DOB 0.25, DOB+GSMC 1 deg -> ranking fails "
                    "(by RMS: no, by max: yes)")


def test_dob_help_rms_are_direct_runs():
    out = rp.dob_help_rms(0.4, (0.2, 0.4))
    assert np.isclose(out["none"]["pid+dob"], eh.simulate("pid+dob", 0.4, load="none").rms(0.2, 0.4), rtol=1e-9)
    assert np.isclose(out["friction"]["pid"], eh.simulate("pid", 0.4, load="friction").rms(0.2, 0.4), rtol=1e-9)
    on_model = eh.simulate("pid", 0.4, load="none", params=PAPER.nominal_as_actual()).rms(0.2, 0.4)
    assert np.isclose(out["pid on G_n"], on_model, rtol=1e-9)
    with pytest.raises(ValueError, match="t_final"):
        rp.dob_help_rms(-1.0)


def test_surface_facts_by_hand_on_a_short_run():
    r = eh.simulate("dob+gsmc", 0.3)
    f = rp.surface_facts(r, ((0.0, 0.3),), early=0.3, saturated=0.05)
    _, b_n = gsmc.nominal_state_matrices(PAPER)
    band = 2 * float(np.asarray(PAPER.c) @ b_n) * PAPER.q * r.h                 # 2·c·b_n·q·h
    assert np.isclose(f["band"], band, rtol=1e-12)
    assert np.isclose(f["fraction"][(0.0, 0.3)], np.mean(np.abs(r.s) <= band))
    assert f["s_max"] == np.max(np.abs(r.s)) and f["w_plus"] == np.mean(r.w[r.t <= 0.05] == 1.0)
    with pytest.raises(ValueError, match="switching function"):
        rp.surface_facts(eh.simulate("pid", 0.01))
    with pytest.raises(ValueError, match="early"):
        rp.surface_facts(r, early=0.0)


def test_decomposition_sizes_on_hand_made_arrays():
    t = np.arange(5) * 0.5                                            # 0 .. 2 s, h = 0.5
    res = SimpleNamespace(t=t, h=0.5, e=np.array([1.0, 2.0, 3.0, 4.0, 5.0]))
    dec = dict(e_free=np.array([1.0, 1.5, 3.0, 3.0, 1.0]), e_forced=np.array([0.0, 0.5, -0.1, 1.0, 0.0]),
               forcing=np.array([1.0, -3.0, 1.0, 0.0, 9.0]))
    s = rp.decomposition_sizes(res, dec, t1=1.5, t_area=1.0)
    assert s["resid"] == 4.0 and s["forced_max"] == 1.0 and s["free_max"] == 3.0 and s["input_max"] == 3.0
    assert s["integral_max"] == 1.0                      # |cumsum([1, -3, 1]) · 0.5| = [0.5, 1, 0.5]
    with pytest.raises(ValueError, match="t_area"):
        rp.decomposition_sizes(res, dec, t_area=-1.0)


def test_ideal_case_is_theorem1_on_a_short_run():
    out = rp.ideal_case(0.5, (0.25, 0.5), early=0.25)
    # G_p = G_n, no load, x(0) = x_d(0): x_e ≡ 0 and the GSMC stays on s = 0
    assert out["gsmc_max_e"] < 1e-3 and out["gsmc_sliding"] == 1.0
    direct = eh.simulate("dob+gsmc", 0.5, params=PAPER.nominal_as_actual(), load="none", x0=rp.matched_x0())
    assert np.isclose(out["dob_late"], direct.max_abs(0.25, 0.5), rtol=1e-9)
    assert out["dev18"] < 1e-3
    with pytest.raises(ValueError, match="early"):
        rp.ideal_case(0.5, (0.25, 0.5), early=np.nan)


def test_max_reading_change_by_hand():
    rows = [dict(reading="book (opposing, per rad)", window=(0.0, 2.0), rms={"pid": 1.0, "pid+dob": 2.0}),
            dict(reading="per degree", window=(0.0, 2.0), rms={"pid": 1.1, "pid+dob": 1.0}),
            dict(reading="book (opposing, per rad)", window=(8.0, 10.0), rms={"pid": 4.0, "pid+dob": 4.0}),
            dict(reading="per degree", window=(8.0, 10.0), rms={"pid": 4.0, "pid+dob": 3.0})]
    assert np.isclose(rp.max_reading_change(rows, "per degree"), 0.5)          # 1.0 / 2.0 - 1
    with pytest.raises(ValueError, match="sign reversed"):
        rp.max_reading_change(rows, "sign reversed")


def test_initial_error_parts_add_up_to_eq18():
    out = rp.initial_error_parts(2.0, 401)
    t = np.linspace(0, 2, 401)
    Acl = gsmc.closed_loop_matrix(PAPER)
    e_off = np.array([(scipy.linalg.expm(Acl * ti) @ [-PAPER.x0[0], 0, 0])[0] for ti in t[::10]])
    assert np.isclose(out["peak_offset"], abs(PAPER.x0[0]))       # the offset decays from its initial value
    assert np.max(np.abs(e_off)) <= out["peak_offset"] + 1e-12
    # linear: the velocity part is the full response of Eq. (18) minus the offset's
    full = rp.sliding_prediction(t)
    e_off_all = gsmc.sliding_error_response(t, [-PAPER.x0[0], 0, 0])[0]
    assert np.isclose(out["peak_velocity"], np.max(np.abs(full - e_off_all)), rtol=1e-6)
    with pytest.raises(ValueError, match="n must be"):
        rp.initial_error_parts(2.0, 1)


def test_step_halving_rows_are_direct_runs():
    rows = rp.step_halving(0.1, (0.05, 0.1))
    assert set(rows) == {"eq", "h", "h/2"}
    h = eh.simulate("dob+gsmc", 0.1).h
    direct = eh.simulate("dob+gsmc", 0.1, h=h / 2)
    assert np.isclose(rows["h/2"]["rms_e"], direct.rms(0.05, 0.1), rtol=1e-9)
    assert np.isclose(rows["h/2"]["switching_rate"], direct.switching_rate(0.05, 0.1))
    assert rows["eq"]["hf_rms"] == 0.0


# --------------------------------------------------------------------------- chapter 8
from ehdob_core import analysis, montecarlo as mc          # noqa: E402


def test_command_kicks_closed_forms_against_short_runs():
    runs = {s: eh.simulate(s, 0.05) for s in ("pid", "dob+gsmc")}
    out = analysis.command_kicks(runs, window=(0.0, 0.05))
    e0, de0 = -PAPER.x0[0], 2 * np.pi * PAPER.amplitude * PAPER.frequency - PAPER.x0[1]   # x_d(0) − x(0)
    assert np.isclose(out["pid_v0"], PAPER.k_p * e0 + PAPER.k_d * de0, rtol=1e-12)
    assert np.isclose(out["pid_v0_sim"], out["pid_v0"], rtol=1e-12)
    assert np.isclose(out["gsmc_v0_sim"], gsmc.initial_control(PAPER), rtol=1e-12)
    assert out["V"] == np.max(np.abs(runs["pid"].v)) and out["gsmc_peak"] == np.max(np.abs(runs["dob+gsmc"].v))
    with pytest.raises(ValueError, match="dob\\+gsmc"):
        analysis.command_kicks({"pid": runs["pid"]})


def test_budget_equal_poles_meets_the_limit_in_closed_form_and_simulated():
    v_limit = 11.0
    lo = PAPER.omega_hn / np.sqrt(3)
    hi = 2 * (2 * np.pi * PAPER.amplitude * PAPER.frequency - PAPER.x0[1]) / PAPER.x0[0]   # where v(0) turns
    d = analysis.budget_equal_poles(v_limit, lo, hi)
    assert np.isclose(gsmc.initial_control(PAPER, gsmc.equal_pole_gain(PAPER, d["w0_bar"])), v_limit, rtol=1e-9)
    peak = eh.simulate("dob+gsmc", 2.0, params=d["params"]).max_abs(0, 2, signal="v")
    assert np.isclose(peak, v_limit, rtol=1e-4) and d["w0"] < d["w0_bar"]
    np.testing.assert_allclose(np.poly(gsmc.closed_loop_matrix(d["params"])), np.poly([-d["w0"]] * 3), rtol=1e-9)
    with pytest.raises(ValueError, match="v_limit"):
        analysis.budget_equal_poles(-1.0, lo, hi)


def test_gain_families_on_one_design_each():
    fam = analysis.gain_families([150.0], [0.1], [100.0])
    (eq,), (paper,), (free,) = fam["three equal poles"], fam["LQR diag(q1, .01, .01)"], fam["LQR diag(q1, 0, 0)"]
    assert np.isclose(eq["slowest"], 150.0, rtol=1e-3)            # (s + 150)^3
    assert np.isclose(paper["k3"], PAPER.k[2], atol=5e-5)         # the paper's k is this LQR gain
    assert np.isclose(free["rms"], eh.simulate("dob+gsmc", 2.0, k=gsmc.as_gain(gsmc.lqr_gain(PAPER, Q=(100.0, 0, 0))))
                      .rms(0, 2), rtol=1e-9)
    with pytest.raises(ValueError, match="q_free"):
        analysis.gain_families([150.0], [0.1], [])


def test_equal_pole_peaks_fast_poles_peak_at_the_kick():
    out = analysis.equal_pole_peaks([240.0], after=0.05, t_final=0.2)
    assert out["t_peak"][0] < 1e-3
    direct = eh.simulate("dob+gsmc", 0.2, k=gsmc.as_gain(gsmc.equal_pole_gain(PAPER, 240.0)))
    assert np.isclose(out["late_e"][0], direct.max_abs(0.05, 0.2), rtol=1e-12)
    with pytest.raises(ValueError, match="after"):
        analysis.equal_pole_peaks([240.0], after=1.0, t_final=0.2)


def test_ranking_per_plant_by_hand():
    order = ("pid", "pid+dob", "dob+gsmc")
    res = SimpleNamespace(rms=np.array([[3.0, 3.0, 1.0, 3.0], [2.0, 4.0, 2.0, np.nan], [1.0, 1.0, 3.0, 1.0]]),
                          index=order.index)
    np.testing.assert_array_equal(mc.ranking_per_plant(res, order), [True, False, False, False])
    np.testing.assert_array_equal(mc.ranking_per_plant(res, order[1:]), [True, True, False, False])
    with pytest.raises(ValueError, match="at least two"):
        mc.ranking_per_plant(res, ("pid",))


# --------------------------------------------------------------------------- chapter 7
def test_without_friction_are_direct_runs():
    out = mc.without_friction(2, seed=3)
    p0 = PAPER.replace(M_f0=0.0)
    assert np.isclose(out["rms"]["pid+dob"], eh.simulate("pid+dob", params=p0).rms(0, 2), rtol=1e-9)
    assert np.isclose(out["pid_on_G_n"], eh.simulate("pid", params=p0.nominal_as_actual()).rms(0, 2), rtol=1e-9)
    plant0 = out["result"].plants[0]
    assert plant0.M_f0 == 0.0 and np.all(np.abs(out["K_a"] / PAPER.K_a - 1) <= 0.2)
    direct = eh.simulate("pid+dob", params=plant0).rms(0, 2) / eh.simulate("pid", params=plant0).rms(0, 2)
    assert np.isclose(out["ratio"][0], direct, rtol=1e-9)
    with pytest.raises(ValueError, match="xi_h"):
        mc.without_friction(2, seed=3, spread={"K_a": 0.2, "omega_h": 0.2})


def test_pid_dob_characteristic_vanishes_at_the_unstable_eigenvalue():
    p = PAPER.replace(omega_h=0.5 * PAPER.omega_h)                 # the chapter's unstable PID+DOB loop
    out = mc.pid_dob_characteristic(p)
    lam = out["eigenvalue"]
    assert lam.real > 0 and np.isclose(lam.real, np.max(np.linalg.eigvals(eh.closed_loop_system("pid+dob", p).A).real))
    terms = out["terms"]
    assert terms[0] == 1.0 and abs(sum(terms)) < 1e-8 * sum(abs(t) for t in terms)     # χ(λ) = 0
    C = p.k_p + p.k_i / lam + p.k_d * lam
    assert np.isclose(terms[1] / C, complex(np.squeeze(eh.plant.plant_ss(p)[0, 0](complex(lam)))), rtol=1e-9)
    assert mc.pid_dob_characteristic(PAPER)["eigenvalue"].real < 0      # the paper's plant: stable


def test_small_gain_peaks_q_filter_closed_form_and_no_model_error():
    out = mc.small_gain_peaks(PAPER)
    assert np.isclose(out["q_max"], 16 * np.sqrt(5) / 25, rtol=1e-8) and abs(out["x_q_max"] - 0.5) < 1e-3
    assert mc.small_gain_peaks(PAPER.nominal_as_actual())["delta_max"] < 1e-12      # G_p = G_n: Δ = 0
    gain_only = mc.small_gain_peaks(PAPER.nominal_as_actual().replace(K_a=1.3 * PAPER.K_an))
    assert np.isclose(gain_only["delta_max"], 0.3, rtol=1e-9)                       # Δ = K_a/K_an − 1, flat


def test_tau_certification_on_one_stable_and_one_unstable_plant():
    bad = PAPER.replace(omega_h=0.5 * PAPER.omega_h)
    out = mc.tau_certification([PAPER.tau], [PAPER, bad])
    assert np.isclose(out["paper"][0], mc.outer_small_gain(PAPER, "pid+dob"), rtol=1e-12)
    assert out["worst"][0] >= out["paper"][0]
    assert out["n_unstable"][0] == 1                    # ω_h halved: the chapter's unstable PID+DOB loop
    with pytest.raises(ValueError, match="taus"):
        mc.tau_certification([], [PAPER])
    with pytest.raises(ValueError, match="plants"):
        mc.tau_certification([PAPER.tau], [])


def _hand_result(status, small_gain_outer, rms=None):
    """A MonteCarloResult made by hand (three plants; only the fields the counts read are meaningful)."""
    status = np.array(status)
    nan = np.full(status.shape, np.nan)
    return mc.MonteCarloResult(schemes=("pid", "pid+dob"), plants=[PAPER] * status.shape[1], window=(0.0, 0.2),
                               rms=np.array(rms if rms is not None else np.ones_like(status), float),
                               max_abs=nan, max_v=nan, status=status, small_gain=nan[0],
                               small_gain_outer=np.array(small_gain_outer, float))


def test_failure_counts_and_theorem_exceptions_by_hand():
    a = _hand_result([[mc.OK, mc.OK, mc.UNSTABLE], [mc.UNSTABLE, mc.DIVERGED, mc.OK]],
                     [[np.nan] * 3, [1.5, 0.5, 0.2]])
    b = _hand_result([[mc.OK, mc.OK, mc.OK], [mc.OK, mc.UNSTABLE, mc.OK]], [[np.nan] * 3, [0.1, 0.9, 0.2]])
    assert mc.failure_counts([a, b], ("pid", "pid+dob")) == {"pid": 1, "pid+dob": 3}
    assert mc.theorem_exceptions(a, "pid+dob", "pid") == 1          # plant 1: failed with the test passed, PID ok
    assert mc.theorem_exceptions(b, "pid+dob", "pid") == 1
    with pytest.raises(ValueError, match="must have a DOB"):
        mc.theorem_exceptions(a, "pid", "pid+dob")


def test_blowup_counts_against_the_nominal_runs():
    nominal = {s: eh.simulate(s, 0.2).rms(0, 0.2) for s in ("pid", "pid+dob")}
    res = _hand_result([[mc.OK] * 3] * 2, [[np.nan] * 3, [0.1] * 3],
                       rms=[[1.0 * nominal["pid"], 5.5 * nominal["pid"], 6 * nominal["pid"]],
                            [0.5 * nominal["pid+dob"], np.nan, 4.9 * nominal["pid+dob"]]])
    assert mc.blowup_counts(res, 5) == {"pid": 2, "pid+dob": 0}
    with pytest.raises(ValueError, match="factor"):
        mc.blowup_counts(res, 0.0)


def test_lqr_budget_design_meets_the_budget():
    d = analysis.lqr_budget_design(11.0, 10.0, 1e5)
    k = gsmc.lqr_gain(PAPER, Q=(d["q1"], 0.0, 0.0))
    peak = eh.simulate("dob+gsmc", 2.0, k=gsmc.as_gain(k)).max_abs(0, 2, signal="v")
    assert np.isclose(peak, 11.0, rtol=1e-3) and np.allclose(d["k"], k)
    assert np.isclose(d["metrics"]["slowest"], np.min(np.abs(d["poles"].real)), rtol=1e-12)
    np.testing.assert_allclose(np.sort_complex(d["poles"]),
                               np.sort_complex(np.roots(np.poly(gsmc.closed_loop_matrix(PAPER, k)))), rtol=1e-6)
    with pytest.raises(ValueError, match="v_limit"):
        analysis.lqr_budget_design(np.inf)


def test_sampling_facts_faster_sampling_moves_the_fast_pole_towards_the_origin():
    f = rp.sampling_facts(5e-5, 1e-4)
    assert 1e-4 < f["Ts_crit"] and all(r < 1 for r in f["rho"])
    z_fast = f["z_fast"]
    assert -1 < z_fast[1].real < z_fast[0].real               # nearer −1 at the slower rate (the near-critical pole)
    assert np.isclose(f["rho"][0], eh.sampled_spectral_radius("dob+gsmc", 5e-5), rtol=1e-9)
    with pytest.raises(ValueError, match="sample times"):
        rp.sampling_facts()


def test_t_final_accepts_numpy_numbers_and_refuses_text():
    assert rp.initial_error_parts(np.int64(2), 3)["peak_offset"] == abs(PAPER.x0[0])
    for bad in (None, np.nan, 0.0):
        with pytest.raises(ValueError, match="t_final"):
            rp.initial_error_parts(bad)


def test_tau_certification_leaves_the_switching_integral_out_of_the_stability_count():
    """A GSMC loop has σ's integrator (an eigenvalue at 0): the stable paper plant must count as stable."""
    from ehdob_core import montecarlo as mc

    cert = mc.tau_certification([0.01, 0.015], [PAPER], scheme="dob+gsmc")
    assert eh.closed_loop_poles("dob+gsmc", PAPER.replace(tau=0.015)).real.max() < 0
    assert list(cert["n_unstable"]) == [0, 0]
