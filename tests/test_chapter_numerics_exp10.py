"""Chapter 10's experiments (notebooks/10-measuring-the-state) in ehdob_core.analysis, anchored on independent facts.

Each function is checked against something it does not compute itself: a
closed form, a direct ``eh.simulate`` / ``eh.closed_loop_poles`` call on one
case, or an invariant (linearity in the noise, |L(jω_c)| = 1, a sign change of
max Re λ at a stability limit).  Short horizons keep the file fast.
"""
from __future__ import annotations

from types import SimpleNamespace

import numpy as np
import pytest

import ehdob_core as eh
from ehdob_core import analysis as an
from ehdob_core.gsmc import closed_loop_matrix
from ehdob_core.measurement import DEFAULT_OBSERVER_POLES
from ehdob_core.params import PAPER

dif, obs = an.differentiator_options, an.observer_options
WIN = (0.05, 0.1)                       # a short window for short runs


def test_simulate_refusal_returns_the_checks_message_or_nothing():
    assert an.simulate_refusal("pid", 0.01) == ""
    msg = an.simulate_refusal("dob+gsmc", 0.01, **dif(3000))      # far below the GSMC's limit
    assert "lag of the differentiator" in msg
    with pytest.raises(eh.SimulationRefused, match="lag of the differentiator"):
        eh.simulate("dob+gsmc", 0.01, **dif(3000))
    with pytest.raises(TypeError, match="bogus"):
        an.simulate_refusal("pid", 0.01, bogus=1)


def test_observer_separation_holds_for_the_nominal_plant_and_not_for_the_paper():
    sep = an.observer_separation(["pid"])
    # with G_p = G_n and no load the poles are exactly the exact-state loop's and the observer's
    lam = eh.closed_loop_poles("pid", PAPER.nominal_as_actual(), "none", **obs())
    expected = np.concatenate([eh.closed_loop_poles("pid", PAPER.nominal_as_actual(), "none"),
                               DEFAULT_OBSERVER_POLES])
    assert all(np.min(np.abs(lam - e)) < 1e-6 * abs(e) for e in expected)
    assert sep["nominal"]["pid"] < 1e-8 and sep["paper"]["pid"] > 0.1
    assert sep["max_re"]["pid"] == pytest.approx(eh.closed_loop_poles("pid", **obs()).real.max(), rel=1e-12)
    headers, rows = sep["table"]
    assert len(headers) == 4 and rows[0][0] == "PID" and rows[0][2] == f"{sep['paper']['pid']:.2f}"
    with pytest.raises(ValueError, match="alpha"):
        an.observer_separation(["pid"], alpha=0.0)


def test_estimator_comparison_runs_what_simulate_runs_and_keeps_the_refusals():
    est = an.estimator_comparison(["pid", "dob+gsmc"], {"exact": {}, "differentiator 3000 rad/s": dif(3000)},
                                  WIN, t_final=0.1)
    direct = eh.simulate("pid", 0.1, **dif(3000))
    assert est["runs"]["pid", "differentiator 3000 rad/s"].rms(*WIN) == direct.rms(*WIN)
    assert set(est["refused"]) == {("dob+gsmc", "differentiator 3000 rad/s")}
    headers, rows, align = est["table"]
    assert len(rows) == 4 and len(align) == len(headers) == 5
    assert rows[1][2] == f"{direct.rms(*WIN):.3f}" and rows[3][2] == "refused: unstable"
    with pytest.raises(ValueError, match="estimators"):
        an.estimator_comparison(["pid"], {})


def test_exact_state_recovery_of_exact_states_is_exact():
    ex = {"pid": eh.simulate("pid", 0.1)}
    rec = an.exact_state_recovery(["pid"], {"exact again": {}, "fast": dif(1e5)}, ex, WIN, t_final=0.1)
    assert rec["deviation"]["pid", "exact again"] == 0.0 and rec["table"][1][0][-1] == "+0.000 %"
    assert abs(rec["deviation"]["pid", "fast"]) < 0.01
    with pytest.raises(ValueError, match="missing"):
        an.exact_state_recovery(["pid+dob"], {"fast": dif(1e5)}, ex)


def test_differentiator_deviation_falls_like_one_over_omega_f():
    ex = eh.simulate("pid", 0.1)
    dev = an.differentiator_deviation("pid", [1e4, 4e4], ex, t_final=0.1)
    assert dev[0] == np.max(np.abs(eh.simulate("pid", 0.1, **dif(1e4)).y - ex.y))
    assert dev[0] / dev[1] == pytest.approx(4.0, rel=0.15)          # the filter's lag 3/ω_f
    with pytest.raises(ValueError, match="omega_fs"):
        an.differentiator_deviation("pid", [-1.0], ex)


def test_friction_sensitivity_crossover_has_unit_loop_gain():
    fr = an.friction_sensitivity("pid", {"exact": {}}, frequency=1e-7)
    wc, pm = fr["crossover"]["exact"], fr["margin"]["exact"]
    L = an.broken_loop("pid")
    Ljw = complex(np.squeeze(L(1j * wc)))
    assert abs(Ljw) == pytest.approx(1.0, rel=1e-6)
    assert pm == pytest.approx(180 + np.degrees(np.angle(Ljw)), abs=1e-6)
    # the PID's integral action rejects a constant friction: at low frequency the gain grows like ω
    twice = an.friction_sensitivity("pid", {"exact": {}}, frequency=2e-7)["friction_gain"]["exact"]
    assert twice / fr["friction_gain"]["exact"] == pytest.approx(2.0, rel=1e-4)
    assert fr["table"][0][0] == "PID, state from" and "1e-07 Hz" in fr["table"][0][3]
    with pytest.raises(ValueError, match="frequency"):
        an.friction_sensitivity("pid", {"exact": {}}, frequency=0.0)


def test_differentiator_limits_and_margins_change_sign_at_the_limit():
    lim = an.differentiator_limits(["pid"])
    wf = lim["omega_f"]["pid"]
    assert eh.closed_loop_poles("pid", **dif(0.999 * wf)).real.max() > 0
    assert eh.closed_loop_poles("pid", **dif(1.001 * wf)).real.max() < 0
    assert lim["below"]["pid"].real > 0 > lim["above"]["pid"].real
    assert lim["table"][1][0][1] == f"{wf:.1f}"
    mar = an.margins_near_limit({"pid": wf})
    (pm_lo, pm_hi), (gm_lo, gm_hi) = mar["phase"]["pid"], mar["gain"]["pid"]
    assert pm_lo < 0 < pm_hi and gm_lo < 1 < gm_hi                  # Nyquist: the loop changes stability
    assert mar["crossover"]["pid"] == pytest.approx(abs(lim["below"]["pid"].imag), rel=0.02)
    with pytest.raises(ValueError, match="step"):
        an.differentiator_limits(["pid"], step=1.5)
    with pytest.raises(ValueError, match="factors"):
        an.margins_near_limit({"pid": wf}, (1.01, 0.99))


def test_ringing_near_limit_rings_at_the_crossing_eigenvalue():
    wf = an.differentiator_limit("pid+dob")
    crossing = an.critical_eigenvalue("pid+dob", **dif(0.999 * wf))
    ex = {"pid+dob": eh.simulate("pid+dob", 0.5)}
    rg = an.ringing_near_limit(ex, {"pid+dob": wf}, {"pid+dob": crossing}, 1.02, (0.1, 0.5), t0=0.1,
                               t_final=0.5)
    lam = eh.closed_loop_poles("pid+dob", **dif(1.02 * wf))
    near = lam[np.argmin(np.abs(lam - crossing))]
    assert rg["eigen_hz"]["pid+dob"] == pytest.approx(abs(near.imag) / (2 * np.pi), rel=1e-12)
    assert 0 < rg["damping"]["pid+dob"] < 0.1                         # barely damped just above the limit
    assert rg["tv"]["pid+dob"][0] > rg["tv"]["pid+dob"][1]            # the ring roughens v
    assert rg["runs"]["pid+dob"].rms() == eh.simulate("pid+dob", 0.5, **dif(1.02 * wf)).rms()
    with pytest.raises(ValueError, match="factor"):
        an.ringing_near_limit(ex, {"pid+dob": wf}, {"pid+dob": crossing}, 0.9)


def test_noise_part_std_is_linear_in_the_noise_of_a_linear_loop():
    one = an.noise_part_std("pid", 1e-3, seed=4, t0=0.05, t_final=0.2, load="linear")
    two = an.noise_part_std("pid", 2e-3, seed=4, t0=0.05, t_final=0.2, load="linear")
    assert two / one == pytest.approx(2.0, rel=1e-8)                 # PID, linear load: a linear loop
    noisy = eh.simulate("pid", 0.2, load="linear", noise_std=1e-3, seed=4)
    clean = eh.simulate("pid", 0.2, load="linear")
    assert one == pytest.approx(np.std((noisy.v - clean.v)[noisy.t >= 0.05]), rel=1e-12)
    with pytest.raises(ValueError, match="sigma"):
        an.noise_part_std("pid", 0.0)
    with pytest.raises(TypeError, match="bogus"):
        an.noise_part_std("pid", 1e-3, t_final=0.01, bogus=1)


def test_noise_gain_table_predicts_the_pids_proportional_gain():
    ng = an.noise_gain_table([("pid", "exact", {})], 1e-3, t0=0.05, t_final=0.2)
    assert ng["predicted"]["pid", "exact"] == pytest.approx(PAPER.k_p, rel=0.03)    # noise passes through k_p
    lin, paper = ng["simulated"]["pid", "exact"]
    assert lin == pytest.approx(an.noise_part_std("pid", 1e-3, seed=2, t0=0.05, t_final=0.2, load="linear") / 1e-3)
    assert paper > 0 and ng["table"][1][0][:2] == ["PID", "exact"] and ng["table"][2] == "llrrr"


def test_differentiator_bandwidth_sweep_against_direct_runs():
    bw = an.differentiator_bandwidth_sweep("pid", [3e3, 3e4], 1e-3, WIN, t_final=0.1)
    assert set(bw) == {"rms", "tv_clean", "tv_noisy", "gain"} and all(v.shape == (2,) for v in bw.values())
    assert bw["rms"][0] == eh.simulate("pid", 0.1, **dif(3e3)).rms(*WIN)
    assert bw["tv_noisy"][1] == eh.simulate("pid", 0.1, noise_std=1e-3, seed=1, **dif(3e4)).total_variation(*WIN)
    assert bw["gain"][1] > bw["gain"][0]                              # a wider filter passes more noise
    with pytest.raises(ValueError, match="omega_fs"):
        an.differentiator_bandwidth_sweep("pid", [], 1e-3)


def test_encoder_runs_and_the_white_noise_of_equal_variance():
    cases = {("pid", "exact"): {}}
    enc = an.encoder_runs(cases, 1e-4, [0.0, 0.1], WIN, t_final=0.1)
    assert enc["rho"]["pid", "exact"] == eh.sampled_spectral_radius("pid", 1e-4, PAPER) < 1
    q = eh.simulate("pid", 0.1, Ts=1e-4, quantization=0.1)
    assert enc["tv"]["pid", "exact"][1] == q.total_variation(*WIN)
    assert enc["rms"]["pid", "exact"][0] == eh.simulate("pid", 0.1, Ts=1e-4).rms(*WIN)
    cols, rows, align = enc["rms_table"]
    assert cols[2:] == ["no encoder", "δy = 0.1 deg"] and align == "llrr" and rows[0][:2] == ["PID", "exact"]
    wn = an.encoder_vs_white_noise(enc, cases, WIN, t_final=0.1)
    white = eh.simulate("pid", 0.1, Ts=1e-4, noise_std=0.1 / np.sqrt(12), seed=1)
    assert wn["steps"] == [0.1] and wn["white"]["pid", "exact"][0] == white.total_variation(*WIN)
    assert [r[2] for r in wn["table"][1]] == ["encoder", "white noise"]
    assert wn["encoder"]["pid", "exact"][0] == q.total_variation(*WIN)
    with pytest.raises(ValueError, match="window"):
        an.encoder_vs_white_noise(enc, cases, (0.0, 0.1), t_final=0.1)
    with pytest.raises(ValueError, match="steps"):
        an.encoder_runs(cases, 1e-4, [-0.1])
    with pytest.raises(ValueError, match="δy > 0"):
        an.encoder_vs_white_noise(an.encoder_runs(cases, 1e-4, [0.0], WIN, t_final=0.1), cases)


def test_noise_seed_check_on_short_runs():
    chk = an.noise_seed_check("pid+dob", 1e-3, (1, 2), t0=0.05, t_final=0.2, load="linear")
    assert chk["repeatable"] and chk["differs"] and 0.5 < chk["ratio"] < 2
    with pytest.raises(ValueError, match="seeds"):
        an.noise_seed_check("pid", 1e-3, (1, 1))


def test_q_filter_noise_gains_follow_the_closed_form():
    taus = np.array([PAPER.tau, PAPER.tau / 2])
    g = an.q_filter_noise_gains(taus)
    closed = 4 / (PAPER.K_an * PAPER.omega_hn ** 2 * taus ** 3)        # lim Q/G_n as s -> inf
    assert np.allclose(g["hf"], closed, rtol=1e-9)
    assert np.all(np.abs(g["noise_gain"] / g["hf"] - 1) < 0.05)
    assert g["small_gain"][0] == pytest.approx(eh.dob.small_gain_margin(PAPER), rel=1e-12)
    with pytest.raises(ValueError, match="taus"):
        an.q_filter_noise_gains([0.0])


def test_q_filter_overshoot_is_19_over_e4():
    # step of (4x' + 1)/(1 + ')^4 in x = t/τ: 1 - e^-x (1 + x + x²/2 - x³/2), largest at x = 4
    assert an.q_filter_overshoot(0.01) == pytest.approx(19 * np.exp(-4.0), rel=1e-6)
    with pytest.raises(ValueError, match="tau"):
        an.q_filter_overshoot(0.0)


def test_friction_reversal_by_hand():
    t = np.linspace(0.0, 1.0, 11)
    run = SimpleNamespace(t=t, d=np.where(t < 0.5, 2.0, -3.0), d_hat=t * 10, ydot=np.array([1, -1, 1, 1, -1, -1, 1,
                                                                                          1, 1, 1, 1.0]))
    rev = an.friction_reversal(run, 0.0, 0.4)                        # t = 0, 0.1, ..., 0.4
    assert rev == dict(d_max=2.0, dhat_max=4.0, n_flip=3)
    with pytest.raises(ValueError, match="t0 < t1"):
        an.friction_reversal(run, 0.5, 0.4)
    with pytest.raises(ValueError, match="no sample"):
        an.friction_reversal(run, 2.0, 3.0)


def test_differentiator_limit_with_a_moved_fast_pole():
    k, wf = an.differentiator_limit_with_fast_pole(-2000.0)
    lam = np.linalg.eigvals(closed_loop_matrix(PAPER.replace(k=tuple(float(x) for x in k))))
    paper = np.linalg.eigvals(closed_loop_matrix(PAPER))
    slow = paper[np.argmax(paper.real)]
    assert np.min(np.abs(lam + 2000.0)) < 1e-6 * 2000 and np.min(np.abs(lam - slow)) < 1e-6 * abs(slow)
    p = PAPER.replace(k=tuple(float(x) for x in k))
    assert eh.closed_loop_poles("gsmc", p, **dif(0.99 * wf)).real.max() > 0
    assert eh.closed_loop_poles("gsmc", p, **dif(1.01 * wf)).real.max() < 0
    with pytest.raises(ValueError, match="fast_pole"):
        an.differentiator_limit_with_fast_pole(10.0)


def test_observer_noise_at_rms_reaches_its_target():
    rms = [eh.simulate("dob+gsmc", 0.1, **obs(a)).rms(*WIN) for a in (1.0, 10.0)]
    target = 0.5 * (rms[0] + rms[1])
    alpha, vn = an.observer_noise_at_rms("dob+gsmc", target, 1e-3, WIN, t0=0.05, t_final=0.1)
    assert 1.0 < alpha < 10.0
    assert eh.simulate("dob+gsmc", 0.1, **obs(alpha)).rms(*WIN) == pytest.approx(target, rel=1e-2)
    assert vn == pytest.approx(an.noise_part_std("dob+gsmc", 1e-3, t0=0.05, t_final=0.1, **obs(alpha)), rel=1e-12)
