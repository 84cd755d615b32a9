"""Tests of ehdob_core.reproduce and of the CLI ``python -m ehdob_core reproduce``.

The CLI runs once (module fixture, t_final = 2 s) in a temporary folder; its
files are checked for existence and content, and its table numbers against
direct :func:`ehdob_core.simulate` calls (one code path for the notebook, the
CLI and the package).
"""
from __future__ import annotations

import math
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
from matplotlib.figure import Figure

import ehdob_core as eh
from ehdob_core import reproduce as rp
from ehdob_core import __main__ as cli

ROOT = Path(__file__).resolve().parents[1]
T_FINAL = 2.0
SCHEMES = rp.PAPER_SCHEMES
FILES = ["figure2_tracking.png", "figure2_tracking.svg", "figure3_errors.png", "figure3_errors.svg",
         "figure4_controller_output.png", "figure4_controller_output.svg", "table.csv", "table.md"]


def run_cli(*args, timeout=300):
    env = dict(os.environ, MPLBACKEND="Agg", PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return subprocess.run([sys.executable, "-m", "ehdob_core", *args], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=timeout)


@pytest.fixture(scope="module")
def cli_out(tmp_path_factory):
    out = tmp_path_factory.mktemp("reproduce")
    proc = run_cli("reproduce", "--out", str(out), "--t-final", str(T_FINAL))
    assert proc.returncode == 0, proc.stderr
    return out, proc


@pytest.fixture(scope="module")
def direct():
    """Direct simulate calls, not through reproduce."""
    return {s: eh.simulate(s, T_FINAL) for s in SCHEMES}


# --- the CLI -----------------------------------------------------------------
def test_cli_writes_every_file(cli_out):
    out, _ = cli_out
    for name in FILES:
        p = out / name
        assert p.is_file(), f"{name} missing"
        assert p.stat().st_size > 0, f"{name} is empty"
    assert (out / "figure2_tracking.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert b"<svg" in (out / "figure3_errors.svg").read_bytes()[:2000]


def test_cli_prints_a_progress_line_per_step(cli_out):
    _, proc = cli_out
    lines = [ln for ln in proc.stderr.splitlines() if ln.startswith("[reproduce")]
    for sc in SCHEMES:
        assert any(f"simulated {rp.LABELS[sc]} " in ln for ln in lines), sc
    assert any("chattering" in ln for ln in lines)
    for stem in ("figure2_tracking", "figure3_errors", "figure4_controller_output", "table.csv"):
        assert any(stem in ln for ln in lines), stem


def test_cli_csv_parses_and_equals_direct_simulation(cli_out, direct):
    out, _ = cli_out
    rows = rp.read_table_csv(out / "table.csv")
    windows = rp.default_windows(T_FINAL)
    assert len(rows) == len(SCHEMES) * len(windows)
    assert {(r["scheme"], (r["t0"], r["t1"])) for r in rows} == {(s, w) for s in SCHEMES for w in windows}
    for r in rows:
        res = direct[r["scheme"]]
        t0, t1 = r["t0"], r["t1"]
        assert math.isclose(r["rms_e"], res.rms(t0, t1), rel_tol=1e-12, abs_tol=1e-15)
        assert math.isclose(r["max_e"], res.max_abs(t0, t1), rel_tol=1e-12, abs_tol=1e-15)
        assert math.isclose(r["peak_v"], res.max_abs(t0, t1, signal="v"), rel_tol=1e-12)
        assert math.isclose(r["tv_v"], res.total_variation(t0, t1), rel_tol=1e-12)
        assert math.isclose(r["switching_rate"], res.switching_rate(t0, t1), rel_tol=1e-12, abs_tol=1e-12)


def test_cli_markdown_has_a_row_per_scheme_and_window(cli_out):
    out, _ = cli_out
    text = (out / "table.md").read_text(encoding="utf-8")
    table = [ln for ln in text.splitlines() if ln.startswith("|")]
    header, rule, body = table[0], table[1], table[2:]
    assert "RMS e [deg]" in header and r"max \|e\| [deg]" in header
    assert set(rule) <= set("|:-")
    windows = rp.default_windows(T_FINAL)
    assert len(body) == len(SCHEMES) * len(windows)
    for sc in SCHEMES:
        for t0, t1 in windows:
            w = f"{t0:g}-{t1:g}"
            assert sum(1 for ln in body if ln.split("|")[1].strip() == rp.LABELS[sc]
                       and ln.split("|")[2].strip() == w) == 1, (sc, w)


def test_cli_help_mentions_every_option():
    proc = run_cli("reproduce", "--help", timeout=120)
    assert proc.returncode == 0, proc.stderr
    for opt in ("--out", "--schemes", "--t0", "--t1", "--t-final", "--Ts", "--switch", "--phi",
                "--fig4", "--fig4-Ts"):
        assert opt in proc.stdout, opt
    for word in ("sgn", "sat", "eq", "PNG", "SVG", "CSV", "Markdown"):
        assert word.lower() in proc.stdout.lower(), word


@pytest.mark.parametrize("args, name", [
    (["--schemes", "pid,foo"], "--schemes"),
    (["--schemes", ""], "--schemes"),
    (["--t-final", "-1"], "--t-final"),
    (["--t0", "1.5", "--t1", "0.5"], "--t0"),
    (["--t1", "5", "--t-final", "2"], "--t1"),
    (["--Ts", "0"], "--Ts"),
    (["--Ts", "1e-4", "--switch", "eq"], "--switch"),
    (["--switch", "relay"], "--switch"),
    (["--phi", "nan"], "--phi"),
    (["--fig4-Ts", "abc"], "--fig4-Ts"),
])
def test_cli_bad_arguments_exit_nonzero_naming_the_argument(tmp_path, capsys, args, name):
    """In-process (same parser as the subprocess runs; spawning ten interpreters is slow)."""
    with pytest.raises(SystemExit) as exc:
        cli.main(["reproduce", "--out", str(tmp_path / "out"), *args])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert name in err, err
    assert not (tmp_path / "out").exists(), "nothing may be written on a bad argument"


def test_cli_unknown_scheme_exits_nonzero_naming_argument_and_value(tmp_path):
    proc = run_cli("reproduce", "--out", str(tmp_path), "--schemes", "pid,pid+dbo", timeout=120)
    assert proc.returncode == 2
    assert "--schemes" in proc.stderr and "pid+dbo" in proc.stderr
    assert not any(tmp_path.iterdir())


def test_cli_too_long_Ts_is_refused_with_the_critical_sample_time(tmp_path, capsys):
    code = cli.main(["reproduce", "--out", str(tmp_path / "out"), "--schemes", "dob+gsmc", "--Ts", "1e-3",
                     "--t-final", "0.5"])
    assert code == 2
    err = capsys.readouterr().err
    assert "--Ts" in err and "stable for Ts <" in err
    assert not (tmp_path / "out").exists()


# --- the library -------------------------------------------------------------
def test_error_table_is_simresult_rms_and_max(direct):
    results = rp.run_paper_scenario(T_FINAL)
    rows = rp.error_table(results, ((0.0, 2.0), (1.0, 2.0), (0.25, 0.75)))
    assert len(rows) == 9
    for r in rows:
        res = direct[r["scheme"]]
        assert r["rms_e"] == pytest.approx(res.rms(r["t0"], r["t1"]), rel=1e-12)
        assert r["max_e"] == pytest.approx(res.max_abs(r["t0"], r["t1"]), rel=1e-12)


def test_memo_returns_the_same_run_and_respects_options():
    a = rp.simulate("pid", 0.5)
    assert rp.simulate("pid", 0.5) is a
    b = rp.simulate("pid", 0.5, x0=(0.0, 0.0, 0.0))
    assert b is not a and b.params.x0 == (0.0, 0.0, 0.0)
    c = rp.simulate("pid", 0.5, x0=np.array([0.0, 0.0, 0.0]))
    assert c is b


def test_windows_are_validated():
    res = {"pid": rp.simulate("pid", 0.5)}
    with pytest.raises(ValueError, match="after the simulated span"):
        rp.error_table(res, ((0.0, 2.0),))
    with pytest.raises(ValueError, match="t0 < t1"):
        rp.error_table(res, ((0.3, 0.1),))
    with pytest.raises(ValueError, match="schemes"):
        rp.run_paper_scenario(0.5, ("pid", "nope"))
    assert rp.default_windows(10.0) == rp.PAPER_WINDOWS
    assert rp.default_windows(2.0) == ((0.0, 2.0), (1.0, 2.0))


def test_table_markdown_and_csv_round_trip(tmp_path, direct):
    rows = rp.error_table(direct)
    md = rp.table_markdown(rows)
    assert md.count("\n") == len(rows) + 2
    back = rp.read_table_csv(rp.table_csv(rows, tmp_path / "t.csv"))
    assert [r["rms_e"] for r in back] == [r["rms_e"] for r in rows]   # exact: repr round-trips


def test_verdict_booleans_follow_the_numbers(direct):
    v = rp.verdict(direct)
    for w in v["windows"]:
        r = w["rms"]
        assert w["rms_holds"] == (r["pid"] > r["pid+dob"] > r["dob+gsmc"])
        m = w["max"]
        assert w["max_holds"] == (m["pid"] > m["pid+dob"] > m["dob+gsmc"])
        assert w["holds"] == (w["rms_holds"] and w["max_holds"])
        assert r["pid"] == direct["pid"].rms(*w["window"])
    assert v["holds_everywhere"] == (not v["fails_in"])
    assert rp.ranking_holds({"pid": 3, "pid+dob": 2, "dob+gsmc": 1})
    assert not rp.ranking_holds({"pid": 3, "pid+dob": 2, "dob+gsmc": 2})


def test_paper_transient_is_the_sliding_motion_of_eq_18(direct):
    """Theory: on the surface x_e follows Eq. (18) from x_e(0); the slow poles set the 0-2 s error."""
    r = direct["dob+gsmc"]
    pred = rp.sliding_prediction(r.t)
    rms_pred = float(np.sqrt(np.trapezoid(pred**2, r.t) / (r.t[-1] - r.t[0])))
    assert r.rms(0, 2) == pytest.approx(rms_pred, rel=0.02)
    facts = rp.scenario_facts()
    assert facts["x_e0"][1] == pytest.approx(2 * np.pi * eh.PAPER.amplitude * eh.PAPER.frequency)
    assert facts["slow_time_constant"] > 0.5          # poles near −1.4 ± 1.1j: seconds, not ms


def test_sampled_poles_match_the_package_radius():
    for Ts in (5e-5, 1e-4):
        assert rp.sampled_spectral_radius("dob+gsmc", Ts) == pytest.approx(
            eh.sampled_spectral_radius("dob+gsmc", Ts), rel=1e-9)
    crit = rp.critical_sample_time("dob+gsmc")
    assert rp.sampled_spectral_radius("dob+gsmc", 0.98 * crit) < 1 < rp.sampled_spectral_radius("dob+gsmc", 1.02 * crit)
    assert rp.DEFAULT_TS < crit


def test_deadbeat_phi():
    p = eh.PAPER
    assert rp.deadbeat_phi(1e-4) == pytest.approx(p.c[2] * p.K_an * p.omega_hn**2 * p.q * 1e-4)
    with pytest.raises(ValueError, match="Ts"):
        rp.deadbeat_phi(0.0)


def test_figures_are_figures_with_labelled_axes(direct):
    for fig in (rp.figure2(direct), rp.figure3(direct), rp.figure4(direct)):
        assert isinstance(fig, Figure)
        for ax in fig.axes:
            assert ax.get_xlabel() == "t [s]" or ax.get_ylabel(), "unlabelled axes"
            assert "[" in ax.get_ylabel() or ax.get_ylabel() == ""
    with pytest.raises(ValueError, match="dob\\+gsmc"):
        rp.figure4({"pid": direct["pid"]})


def test_theorem1_margin_uses_d_minus_d_hat(direct):
    r = direct["dob+gsmc"]
    m = rp.theorem1_margin(r, 1.0, 2.0)
    sel = (r.t >= 1.0) & (r.t <= 2.0)
    assert m["sup_d_tilde"] == pytest.approx(np.max(np.abs(r.d[sel] - r.d_hat[sel])))
    assert m["holds"] == (m["q"] > m["sup_d_tilde"])


def test_table_display_has_markdown_and_html(direct):
    md = rp.table_markdown(rp.error_table(direct))
    t = rp.Table(md)
    assert t._repr_markdown_() == md == str(t)
    html = t._repr_html_()
    assert html.count("<tr>") == md.count("\n") - 1          # header + one row per table row
    assert "max |e| [deg]" in html and "\\|" not in html


def test_cli_rejects_an_out_path_that_is_a_file(tmp_path):
    f = tmp_path / "not_a_dir"
    f.write_text("x")
    proc = subprocess.run([sys.executable, "-m", "ehdob_core", "reproduce", "--out", str(f / "sub"), "--t-final", "1"],
                          capture_output=True, text=True, timeout=300)
    assert proc.returncode == 2 and "--out" in proc.stderr and "not a directory" in proc.stderr
