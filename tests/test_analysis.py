"""The chapters' numerics in the package (issue 15, item 8): each against theory or an independent result."""
import numpy as np
import pytest
import scipy.signal

import ehdob_core as eh
from ehdob_core import analysis as an, dob, gsmc, reproduce as rp
from ehdob_core.params import PAPER
from ehdob_core.results import windowed_rms


def test_noise_gain_predicts_the_simulated_noise():
    # Lyapunov prediction against a seeded simulation (linear load: no friction reversals moved by the noise)
    sig = 1e-3
    clean = eh.simulate("pid+dob", 2.0, load="linear")
    noisy = eh.simulate("pid+dob", 2.0, load="linear", noise_std=sig, seed=3)
    pred = an.noise_gain("pid+dob", "d_hat", load="linear")
    assert abs(an.noise_std(noisy, clean, "d_hat") / sig / pred - 1) < 0.03
    # most of the noise lies above the Q-filter's bandwidth: the gain is the high-frequency gain of Q G_n^-1
    hf = 4 / (PAPER.K_an * PAPER.omega_hn**2 * PAPER.tau**3)
    assert abs(pred / hf - 1) < 0.02
    assert abs(an.noise_gain("pid", "v", load="linear") / PAPER.k_p - 1) < 0.03      # the PID passes k_p n


def test_differentiator_limit_is_the_nine_eighths_rule_for_the_gsmc():
    wc = PAPER.k[2] * PAPER.K_a * PAPER.omega_h**2          # crossover of the acceleration loop, ω_c ≈ k3 K_a ω_h²
    wf = an.differentiator_limit("dob+gsmc")
    assert abs(wf / (9 / 8 * wc) - 1) < 0.02
    assert an.critical_eigenvalue("dob+gsmc", **an.differentiator_options(0.999 * wf)).real > 0
    assert an.critical_eigenvalue("dob+gsmc", **an.differentiator_options(1.001 * wf)).real < 0
    with pytest.raises(ValueError, match="does not change sign"):
        an.differentiator_limit("dob+gsmc", lo=2 * wf, hi=4 * wf)


@pytest.mark.parametrize("n", [2, 3, 4])
def test_binomial_filter_limit_is_the_closed_form(n):
    closed = np.cos(np.pi / (2 * n)) ** n / np.tan(np.pi / (2 * n))
    assert an.binomial_filter_limit(n) == pytest.approx(closed, rel=1e-8)
    assert an.binomial_filter_limit(n, omega_c=50.0) == pytest.approx(50.0 * closed, rel=1e-8)


def test_broken_loop_crosses_over_at_k3_ka_wh2_and_margins_agree_with_the_poles():
    gm, pm, wpc, wgc = an.loop_margins(an.broken_loop("dob+gsmc"))
    assert abs(wgc / (PAPER.k[2] * PAPER.K_a * PAPER.omega_h**2) - 1) < 0.01 and 85 < pm < 95
    # a differentiator just too slow: negative phase margin <=> an unstable eigenvalue
    wf = an.differentiator_limit("pid")
    _, pm_lo, _, _ = an.loop_margins(an.broken_loop("pid", **an.differentiator_options(0.99 * wf)))
    _, pm_hi, _, _ = an.loop_margins(an.broken_loop("pid", **an.differentiator_options(1.01 * wf)))
    assert pm_lo < 0 < pm_hi


def test_separation_principle_and_the_mismatch_measure():
    p = PAPER.nominal_as_actual()
    obs = an.observer_options()
    found = eh.closed_loop_poles("gsmc", p, "none", **obs)
    expected = np.concatenate([eh.closed_loop_poles("gsmc", p, "none"), obs["observer_poles"]])
    assert an.eigenvalue_mismatch(found, expected) < 1e-8
    assert an.eigenvalue_mismatch(eh.closed_loop_poles("pid", **obs),
                                  np.concatenate([eh.closed_loop_poles("pid"), obs["observer_poles"]])) > 0.05
    assert an.observer_options(2.0)["observer_poles"] == (-600.0, -700.0, -800.0)


def test_slowest_observer_scale_meets_its_target():
    target = 1.02 * eh.simulate("dob+gsmc", 2.0).rms(1, 2)
    alpha = an.slowest_observer_scale("dob+gsmc", target)
    rms = eh.simulate("dob+gsmc", 2.0, **an.observer_options(alpha)).rms(1, 2)
    assert 1 < alpha < 10 and abs(rms / target - 1) < 2e-3


def test_fastest_equal_poles_reaches_the_limit_and_equal_pole_gain_places_them():
    for w0 in (50.0, 124.0):
        np.testing.assert_allclose(np.poly(gsmc.closed_loop_matrix(PAPER, gsmc.equal_pole_gain(PAPER, w0))),
                                   np.poly([-w0] * 3), rtol=1e-9)
    v_lim = eh.simulate("pid").max_abs(0, 2, signal="v")
    w_star = an.fastest_equal_poles(v_lim, 60.0, 140.0)
    k = tuple(gsmc.equal_pole_gain(PAPER, w_star))
    assert eh.simulate("dob+gsmc", 2.0, k=k).max_abs(0, 2, signal="v") == pytest.approx(v_lim, rel=1e-3)


def test_initial_control_is_the_simulated_first_command():
    for k in (PAPER.k, tuple(gsmc.equal_pole_gain(PAPER, 100.0))):
        r = eh.simulate("dob+gsmc", 0.01, k=k)
        assert r.v[0] == pytest.approx(gsmc.initial_control(PAPER, k), rel=1e-12)
    assert eh.simulate("dob+gsmc", 2.0).max_abs(signal="v") == pytest.approx(gsmc.initial_control(), rel=1e-9)


def test_inner_loop_poles_are_the_roots_of_one_plus_q_delta():
    rest, roots = dob.inner_loop_poles(PAPER)
    assert len(rest) == 10 and len(roots) == 6 and np.all(rest.real < 0)
    assert all(np.min(np.abs(rest - r)) < 1e-4 * abs(r) for r in roots)
    assert np.sum(np.isclose(rest, -1 / PAPER.tau, rtol=1e-2)) == 4        # the doubly realised Q-filter
    # independent: the closed loop of the simulator's DOB (4 shared states) without load, G_p ≠ G_n
    lam = eh.closed_loop_poles("pid+dob", PAPER.replace(k_p=0.0, k_i=0.0, k_d=0.0), "none")
    assert all(np.min(np.abs(lam - r)) < 1e-4 * abs(r) for r in roots)


def test_friction_residual_passes_each_jump_at_full_height_with_zero_area():
    t = np.arange(0, 0.8, 2e-5)
    jump = 2 * PAPER.M_f0 / PAPER.K_t
    widths = []
    for tau in (0.0075, PAPER.tau):
        d, res = dob.friction_residual(tau, t)
        after = (t > 0.25) & (t < 0.75)
        assert np.max(np.abs(res[after])) == pytest.approx(jump, rel=0.01)
        assert abs(np.trapezoid(res[after], t[after])) < 4e-3 * jump * tau       # the jump falls between samples
        big = np.nonzero(after & (np.abs(res) > PAPER.q))[0]
        widths.append((t[big[-1]] - 0.25) / tau)
        if tau != PAPER.tau:
            continue
        # against an independent discretisation of 1 - Q (scipy.signal.lsim on the transfer function)
        Q = dob.q_filter(tau)
        num, den = np.squeeze(Q.num[0][0]), np.squeeze(Q.den[0][0])
        _, ref, _ = scipy.signal.lsim((np.polysub(den, num), den), d - d[0], t)
        np.testing.assert_allclose(res, ref, atol=1e-6 * jump)
    assert widths[0] == pytest.approx(widths[1], rel=0.01)           # the spike's width scales with τ


def test_windowed_rms_is_simresult_rms_and_the_ranking_helper():
    r = eh.simulate("dob+gsmc", 2.0)
    pred = rp.sliding_prediction(r.t)
    assert windowed_rms(r.t, r.e, 1, 2) == r.rms(1, 2)
    assert windowed_rms(r.t, pred, 0, 2) == pytest.approx(r.rms(0, 2), rel=0.02)      # Eq. (18) predicts 0-2 s
    assert rp.ranking_holds({"pid": 3.0, "pid+dob": 2.0, "dob+gsmc": 1.0})
