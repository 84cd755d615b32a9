"""Experiments of chapters 06 and 09 moved into the package, anchored on independent values."""
from __future__ import annotations

import numpy as np
import pytest

import ehdob_core as eh
from ehdob_core import digital as dg, plant, schemes
from ehdob_core.checks import SimulationRefused
from ehdob_core.params import PAPER


# --------------------------------------------------------------------------- chapter 06
def test_gsmc_estimates_solve_the_scalar_model_and_the_euler_rule():
    est = dg.gsmc_sample_time_estimates()
    a, beta, k3 = 2 * PAPER.xi_h * PAPER.omega_h, PAPER.K_a * PAPER.omega_h**2, PAPER.k[2]
    E = np.exp(-a * est.zoh_scalar)                      # the scalar ZOH model: mu(Tc) = -1
    assert np.isclose(E - (1 - E) * beta * k3 / a, -1.0, rtol=1e-10)
    assert np.isclose(est.rule, 2 / (beta * k3), rtol=1e-15)
    A_n, b_n = plant.companion_matrices(*PAPER.nominal)  # the nominal sliding dynamics A_n - b_n k, by hand
    assert np.isclose(est.euler_nominal, 2 / np.max(np.abs(np.linalg.eigvals(A_n - np.outer(b_n, PAPER.k)))))
    A_p, b_p = plant.companion_matrices(*PAPER.plant)    # the actual loop's fast pole ~ that of A_p - b_p k
    assert np.isclose(est.euler_actual, 2 / np.max(np.abs(np.linalg.eigvals(A_p - np.outer(b_p, PAPER.k)))),
                      rtol=1e-3)
    # the sampled loop's Tc: the spectral radius crosses 1 there
    rho = [eh.sampled_spectral_radius("gsmc", f * est.loop) for f in (0.999, 1.001)]
    assert rho[0] < 1 <= rho[1]
    headers, rows = est.table()
    assert len(headers) == 3 and [r[0] for r in rows][-1] == "sampled loop" and rows[-1][2] == "0.00%"
    assert rows[0][2].startswith("−") and rows[2][1] == f"{est.zoh_scalar * 1e6:.3f}"
    with pytest.raises(ValueError, match="k_3"):
        dg.gsmc_sample_time_estimates(PAPER.replace(k=(PAPER.k[0], PAPER.k[1], 1e-9)))


@pytest.mark.parametrize("scheme", ["pid", "dob+gsmc"])
def test_delay_margin_is_the_phase_at_the_unit_gain_crossover(scheme):
    pm, wgc, dm = dg.delay_margin(scheme)
    jw = 1j * wgc
    G = complex(np.squeeze(plant.actual_plant_tf(PAPER)(jw)))
    if scheme == "pid":
        C = PAPER.k_p + PAPER.k_i / jw + PAPER.k_d * jw
    else:
        C = PAPER.k[0] + PAPER.k[1] * jw + PAPER.k[2] * jw**2
    L = C * G
    assert np.isclose(abs(L), 1.0, rtol=1e-6)
    assert np.isclose(pm, 180 + np.rad2deg(np.angle(L)), atol=1e-6)     # the phase above -180 deg
    assert np.isclose(dm, np.deg2rad(pm) / wgc, rtol=1e-15)
    with pytest.raises(ValueError, match="positive phase margin"):
        dg.delay_margin("pid", PAPER.replace(k_p=1e3))        # an unstable PID


def test_dob_held_vs_emulation_matches_direct_runs():
    out = dg.dob_held_vs_emulation([1e-3], t_final=0.2, window=(0.1, 0.2))
    assert out["continuous"] == eh.simulate("pid+dob", 0.2).rms(0.1, 0.2)
    for m in ("held", "emulation"):
        assert out[m].shape == (1,)
        assert out[m][0] == eh.simulate("pid+dob", 0.2, Ts=1e-3, dob_discretisation=m).rms(0.1, 0.2)
    with pytest.raises(ValueError, match="Ts_grid"):
        dg.dob_held_vs_emulation([])


def test_dob_construction_runs_and_their_table():
    runs = dg.dob_construction_runs()
    assert list(runs.pid_dob) == list(dg.DOB_CASES)
    # DOB+GSMC is unstable at 1 kHz (Tc ~ 0.12 ms): those cases are left out, the table says so
    assert set(runs.dob_gsmc) == {"continuous time", "10 kHz, held command", "10 kHz, emulation"}
    direct = eh.simulate("pid+dob", Ts=1e-3, dob_discretisation="emulation")
    assert runs.pid_dob["1 kHz, emulation"].rms(0, 2) == direct.rms(0, 2)
    assert runs.dob_gsmc["10 kHz, held command"].t[-1] == pytest.approx(10.0)
    headers, rows = runs.table()
    assert headers[0] == "error [deg]" and len(headers) == 5 and len(rows) == len(dg.DOB_CASES)
    row = dict((r[0], r) for r in rows)["1 kHz, emulation"]
    assert row[1] == f"{direct.rms(0, 2):.4f}" and row[3] == f"{direct.max_abs(1, 2):.4f}" and row[4] == "unstable"


def test_refusal_message_above_and_below_the_critical_sample_time():
    Tc = eh.critical_sample_time("gsmc")
    with pytest.raises(SimulationRefused) as exc:
        eh.simulate("gsmc", 0.01, Ts=1.01 * Tc)
    assert dg.refusal_message("gsmc", 1.01 * Tc, t_final=0.01) == str(exc.value)
    assert dg.refusal_message("gsmc", 0.99 * Tc, t_final=0.01) is None


def test_chattering_table_rows_by_hand():
    ch = dict(rate=np.array([5000.0, 2000.0]), tv=np.array([60000.0, 24000.0]), amp=np.array([1.5, 2.25]),
              rms=np.array([0.01, 0.0125]))
    headers, rows = dg.chattering_table([1e-4, 2e-4], ch)
    assert len(headers) == 6
    assert rows[0] == ("100.0", "5000", "0.50", "60000", "1.500", "0.0100")
    assert rows[1][2] == "0.40"                       # rate * Ts
    with pytest.raises(ValueError, match="one value per Ts"):
        dg.chattering_table([1e-4], ch)


def test_critical_sample_times_by_method_cross_one():
    tab = dg.critical_sample_times_by_method(["pid"], ("zoh", "tustin"))
    for m in ("zoh", "tustin"):
        Tc = tab[("pid", m)]
        assert dg.spectral_radius("pid", 0.999 * Tc, m) < 1 <= dg.spectral_radius("pid", 1.001 * Tc, m)
    headers, rows = tab.table()
    assert headers == ["T_c [ms]", "zoh", "tustin"] and rows[0][0] == schemes.label("pid")
    assert rows[0][1] == f"{tab[('pid', 'zoh')] * 1e3:.4f}"
    with pytest.raises(ValueError, match="methods"):
        dg.critical_sample_times_by_method(["pid"], ("zoh", "magic"))


def test_sigma_rules_against_matches_direct_runs():
    out = dg.sigma_rules_against("dob+gsmc", [1e-4], "euler", ("tustin",), t0=0.02, t_final=0.05)
    r = {m: dg.simulate_sampled("dob+gsmc", 1e-4, 0.05, sigma_method=m) for m in ("euler", "tustin")}
    assert out["dy"]["tustin"][0] == np.max(np.abs(r["euler"].y - r["tustin"].y)) > 0
    for m, x in r.items():
        assert out["tv"][m][0] == x.total_variation(0.02, x.t[-1])
    with pytest.raises(ValueError, match="others"):
        dg.sigma_rules_against("dob+gsmc", [1e-4], "euler", ("euler",))


# --------------------------------------------------------------------------- chapter 09
from ehdob_core import analysis  # noqa: E402

SHORT = dict(t_final=0.05, window=(0.01, 0.05))


def test_boundary_layer_references_are_the_three_direct_runs():
    refs = analysis.boundary_layer_references(**SHORT)
    assert list(refs) == ["sgn", "eq", "q = 0"]
    for lab, kw in (("sgn", {}), ("eq", dict(switch="eq")), ("q = 0", dict(q=0.0))):
        r = eh.simulate("dob+gsmc", 0.05, **kw)
        assert refs[lab] == (r.rms(0.01, 0.05), r.total_variation(0.01, 0.05))
    assert refs["q = 0"][1] < refs["sgn"][1]          # no switching term: far less variation of v
    headers, rows = analysis.boundary_layer_table({"A": {"sgn": (0.012345, 678.94)}})
    assert headers[0] == "scenario" and rows == [["A", "sgn", "0.0123", "678.9"]]
    with pytest.raises(ValueError, match="refs must map"):
        analysis.boundary_layer_table({"A": {}})


def test_switching_gain_sweep_against_direct_runs_and_condition_2():
    out = analysis.switching_gain_sweep([2.0], [1e-4, 1e4], **SHORT)
    p = PAPER.replace(q=2.0)
    thin = eh.simulate("dob+gsmc", 0.05, params=p, switch="sat", phi=1e-4).rms(0.01, 0.05)
    thick = eh.simulate("dob+gsmc", 0.05, params=p, switch="sat", phi=1e4).rms(0.01, 0.05)
    relay = eh.simulate("dob+gsmc", 0.05, params=p)
    m = (relay.t >= 0.01) & (relay.t <= 0.05)
    sup = np.max(np.abs(relay.d[m] - relay.d_hat[m]))           # sup |d - d_hat| over the window, by hand
    e = out[2.0]
    assert e["plateau"] == thin and np.isclose(e["sup"], sup, rtol=1e-12) and e["holds"] == (2.0 > sup)
    assert (e["onset"] == 1e4 / 2.0) if thick > 1.05 * thin else np.isnan(e["onset"])
    with pytest.raises(ValueError, match="qs must"):
        analysis.switching_gain_sweep([], [1.0])
    with pytest.raises(ValueError, match="rise"):
        analysis.switching_gain_sweep([2.0], [1.0], rise=1.0)


def test_digital_boundary_layer_threshold_estimate_and_runs():
    d = dg.digital_boundary_layer(1e-4, grid=[1.0], **SHORT)
    A_n, b_n = plant.companion_matrices(*PAPER.nominal)
    assert np.isclose(d["est"], float(np.asarray(PAPER.c) @ b_n) * PAPER.q * 1e-4 / 2, rtol=1e-12)
    assert d["rho"][0] > 1 > d["rho"][1]
    assert np.isclose(d["rho"][0], dg.in_layer_spectral_radius("dob+gsmc", 1e-4, 0.99 * d["phi_c"]), rtol=1e-12)
    assert np.all(np.diff(d["grid"]) > 0) and len(d["grid"]) == 5 and 1.0 in d["tv_at"]
    r = eh.simulate("dob+gsmc", 0.05, Ts=1e-4, switch="sat", phi=float(0.8 * d["phi_c"]))
    assert d["tv_at"][0.8 * d["phi_c"]] == r.total_variation(0.01, 0.05)
    relay = eh.simulate("dob+gsmc", 0.05, Ts=1e-4)
    assert d["sgn"] == (relay.rms(0.01, 0.05), relay.total_variation(0.01, 0.05))
    with pytest.raises(ValueError, match="Ts must"):
        dg.digital_boundary_layer(0.0)
    with pytest.raises(ValueError, match="around"):
        dg.digital_boundary_layer(1e-4, around=())
