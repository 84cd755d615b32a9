"""Command line of ehdob_core: ``python -m ehdob_core reproduce --out DIR [options]``.

Regenerates the paper's Sec. 4 results without Jupyter: Figures 2-4 (PNG and
SVG) and the error table (CSV and Markdown), through the same functions as
notebook 04 (:mod:`ehdob_core.reproduce`).  Run with ``--help`` for the options.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path
import time

from .checks import check
from .options import SimOptions
from .params import PAPER
from .simulate import SCHEMES, SimulationDiverged
from . import reproduce as rp

PROG = "python -m ehdob_core"


def _schemes(text: str) -> tuple:
    names = tuple(n.strip() for n in text.split(",") if n.strip())
    if not names:
        raise argparse.ArgumentTypeError(f"expected a comma-separated list of schemes from {', '.join(SCHEMES)}")
    bad = [n for n in names if n not in SCHEMES]
    if bad:
        raise argparse.ArgumentTypeError(
            f"unknown scheme(s) {', '.join(repr(b) for b in bad)}; choose from {', '.join(SCHEMES)}")
    if len(set(names)) != len(names):
        raise argparse.ArgumentTypeError(f"scheme listed twice in {text!r}")
    return names


def _finite(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text!r}")
    return x


def _positive(text: str) -> float:
    x = _finite(text)
    if x <= 0:
        raise argparse.ArgumentTypeError(f"expected a number > 0, got {text!r}")
    return x


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog=PROG, description="Tools of the ehdob book (Zheng's DOB + global sliding mode controller).")
    sub = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")
    default_schemes = ",".join(rp.PAPER_SCHEMES)
    r = sub.add_parser(
        "reproduce", formatter_class=argparse.RawDescriptionHelpFormatter,
        help="regenerate the paper's Figures 2-4 and the Sec. 4 error table",
        description=(
            "Simulate the paper's Sec. 4 scenario (its parameters, initial state [0.5 deg, 0, 0], the\n"
            "10 deg 1 Hz sine reference) and write Figures 2-4 and the error table. The numbers are\n"
            "the ones notebook 04 shows: both call ehdob_core.reproduce."),
        epilog=(
            "files written to --out:\n"
            "  figure2_tracking.png/.svg           y_d and y of every scheme (full span + zoom)\n"
            "  figure3_errors.png/.svg             tracking error e = y_d - y, linear and log |e|\n"
            "  figure4_controller_output.png/.svg  DOB+GSMC controller output v = u - d_hat (Eq. (19))\n"
            "  table.csv, table.md                 the table as CSV (full precision) and Markdown: per\n"
            "                                      scheme and window RMS e, max |e|, peak |v|, total\n"
            "                                      variation of v, sgn(s) changes per second\n\n"
            "examples:\n"
            f"  {PROG} reproduce --out results\n"
            f"  {PROG} reproduce --out short --t-final 2 --schemes pid,dob+gsmc\n"
            f"  {PROG} reproduce --out digital --schemes pid,pid+dob --Ts 1e-3\n"
            f"  {PROG} reproduce --out layer --switch sat --phi 4.5 --t0 8 --t1 10"))
    r.add_argument("--out", required=True, metavar="DIR",
                   help="output folder (created if missing; existing files of the same name are replaced)")
    r.add_argument("--schemes", type=_schemes, default=rp.PAPER_SCHEMES, metavar="LIST",
                   help=f"comma-separated subset of {', '.join(SCHEMES)} (default {default_schemes}: "
                        "the paper's three; 'gsmc' is the GSMC without DOB)")
    r.add_argument("--t-final", type=_positive, default=10.0, metavar="T",
                   help="simulated time in s (default 10: the paper's 2-s figures plus a steady-state window)")
    r.add_argument("--t0", type=_finite, default=None, metavar="T0",
                   help="start of the table's time window in s (with --t1; default: the windows 0-2 s, "
                        "1-2 s and the last 2 s, clipped to --t-final); also the zoom of Figure 2")
    r.add_argument("--t1", type=_finite, default=None, metavar="T1",
                   help="end of the table's time window in s (default --t-final if only --t0 is given)")
    r.add_argument("--Ts", type=_positive, default=None, metavar="TS",
                   help="sample time in s of digital controllers (zero-order hold) for all schemes; default: "
                        "continuous-time controllers as in the paper. Must be below each scheme's critical "
                        "sample time (about 1.2e-4 s for DOB+GSMC with the paper's k, about 3e-3 s for PID)")
    r.add_argument("--switch", choices=("sgn", "sat", "eq"), default="sgn",
                   help="realisation of sgn(s) in Eq. (10) for the GSMC schemes: sgn = relay (default), "
                        "sat = boundary layer sat(s/phi), eq = equivalent control of ideal sliding "
                        "(continuous time only)")
    r.add_argument("--phi", type=_positive, default=None, metavar="PHI",
                   help="boundary-layer width phi (unit of s) for --switch sat and Figure 4(c); default "
                        "c*b_n*q*Ts, which makes the sampled layer deadbeat (Ts = --Ts, else --fig4-Ts)")
    r.add_argument("--fig4", choices=("chattering", "run"), default="chattering",
                   help="content of Figure 4: 'chattering' (default) = the DOB+GSMC output v with the relay, "
                        "(a) ideal sliding, (b) digital sgn at --fig4-Ts, (c) boundary layer; 'run' = v of "
                        "this run's DOB+GSMC only (simulated for the figure if not in --schemes)")
    r.add_argument("--fig4-Ts", type=_positive, default=rp.DEFAULT_TS, metavar="TS",
                   help=f"sample time in s of Figure 4(b),(c) (default {rp.DEFAULT_TS:g}; must be below the "
                        "DOB+GSMC critical sample time)")
    return parser


def _validate(parser, a):
    sub = "reproduce"
    err = lambda msg: parser.error(f"{sub}: {msg}")   # noqa: E731  (exits with status 2)
    if a.t0 is not None or a.t1 is not None:
        t0 = 0.0 if a.t0 is None else a.t0
        t1 = a.t_final if a.t1 is None else a.t1
        if not 0 <= t0 < t1:
            err(f"argument --t0/--t1: need 0 <= t0 < t1, got t0 = {t0:g}, t1 = {t1:g}")
        if t1 > a.t_final + 1e-12:
            err(f"argument --t1: window end {t1:g} s is after --t-final {a.t_final:g} s")
        a.windows = ((t0, t1),)
    else:
        a.windows = rp.default_windows(a.t_final)
    if a.Ts is not None:
        if a.switch == "eq":
            err("argument --switch: 'eq' (ideal sliding) is continuous-time only; drop --Ts or use sgn/sat")
        if a.Ts > a.t_final:
            err(f"argument --Ts: {a.Ts:g} s is longer than --t-final {a.t_final:g} s")
    if a.fig4 == "chattering" and a.fig4_Ts > a.t_final:
        err(f"argument --fig4-Ts: {a.fig4_Ts:g} s is longer than --t-final {a.t_final:g} s")
    if a.fig4 == "chattering":
        refused = check("dob+gsmc", PAPER, SimOptions.from_kwargs(t_final=a.t_final, Ts=a.fig4_Ts)).errors
        if refused:
            err(f"argument --fig4-Ts: {a.fig4_Ts:g} s is refused for the paper's DOB+GSMC gains: {refused[0]}")
    out = Path(a.out)
    for parent in (out, *out.parents):
        if parent.exists() and not parent.is_dir():
            err(f"argument --out: {parent} exists and is not a directory")


def reproduce(a) -> int:
    t_start = time.perf_counter()

    def say(msg):
        print(f"[reproduce {time.perf_counter() - t_start:6.1f} s] {msg}", file=sys.stderr, flush=True)

    say(f"paper scenario: x0 = {PAPER.x0}, reference {PAPER.amplitude:g} deg {PAPER.frequency:g} Hz, "
        f"0-{a.t_final:g} s, schemes {', '.join(a.schemes)}")
    opts = {}
    if a.Ts is not None:
        opts["Ts"] = a.Ts
    if a.switch != "sgn":
        opts["switch"] = a.switch
    if a.switch == "sat":
        opts["phi"] = a.phi if a.phi is not None else rp.deadbeat_phi(a.Ts if a.Ts is not None else a.fig4_Ts)
        say(f"boundary layer phi = {opts['phi']:.4g}")
    for sc in a.schemes:        # refuse before simulating anything, with the checks' own words
        refused = check(sc, PAPER, SimOptions.from_kwargs(t_final=a.t_final, **opts)).errors
        if refused:
            opt = "--Ts" if a.Ts is not None and refused[0].topic == "sampling" else "--schemes/--switch/--phi"
            print(f"{PROG} reproduce: error: argument {opt}: {sc}: {refused[0]}", file=sys.stderr)
            return 2
    try:
        results = rp.run_paper_scenario(a.t_final, a.schemes, progress=say, **opts)
    except (ValueError, SimulationDiverged) as exc:
        opt = "--Ts" if a.Ts is not None and "Ts" in str(exc) else "--schemes/--switch/--phi"
        print(f"{PROG} reproduce: error: argument {opt}: {exc}", file=sys.stderr)
        return 2
    rows = rp.error_table(results, a.windows)
    say(f"table: {len(rows)} rows ({len(results)} schemes x {len(a.windows)} windows)")

    if a.fig4 == "chattering":
        base = results.get("dob+gsmc") if (a.Ts is None and a.switch == "sgn") else None
        try:
            fig4 = rp.chattering(base, a.t_final, Ts=a.fig4_Ts, phi=a.phi, progress=say)
        except (ValueError, SimulationDiverged) as exc:
            print(f"{PROG} reproduce: error: argument --fig4-Ts: {exc}", file=sys.stderr)
            return 2
    else:
        if "dob+gsmc" in results:
            fig4 = {"dob+gsmc": results["dob+gsmc"]}
        else:
            say("DOB+GSMC not in --schemes: simulating it for Figure 4")
            try:
                fig4 = rp.run_paper_scenario(a.t_final, ("dob+gsmc",), progress=say, **opts)
            except (ValueError, SimulationDiverged) as exc:
                print(f"{PROG} reproduce: error: argument --Ts: {exc}", file=sys.stderr)
                return 2
    zoom = a.windows[0] if len(a.windows) == 1 else (0.0, min(2.0, a.t_final))
    files = rp.write_outputs(a.out, results, rows, fig4, zoom=zoom, progress=say)
    print(rp.table_markdown(rows))
    for p in files:
        print(p)
    say(f"done: {len(files)} files in {a.out}")
    return 0


def main(argv=None) -> int:
    parser = build_parser()
    a = parser.parse_args(argv)
    if a.command == "reproduce":
        _validate(parser, a)
        return reproduce(a)
    parser.error(f"unknown command {a.command!r}")   # pragma: no cover (argparse rejects it first)
    return 2


if __name__ == "__main__":
    sys.exit(main())
