"""Responsiveness of the interactive-tuning dashboard (issue: one update ≤ 150 ms median).

Drives :meth:`ehdob_core.widgets.TuningDashboard.update` headless (matplotlib
Agg, no display, no kernel) on the paper's scenario with the dashboard's
default schemes, over a sequence of slider moves that alternately change τ and
q to values not seen before, and prints the median and 90th percentile of one
update (simulate + redraw + PNG encode), wall-clock and process CPU time.

Two runs are reported:

* ``slider`` — the dashboard as a user meets it: its per-scheme cache means a
  τ move re-simulates only the DOB schemes and a q move only the GSMC schemes;
* ``cold``   — cache disabled: every update re-simulates every shown scheme.

The machine is shared, so the load average is printed with the numbers; CPU
time is less sensitive to other processes than wall time.

Usage::

    .venv/bin/python benchmarks/bench_dashboard.py [--updates 40] [--all-schemes] [--json out.json]
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
from ehdob_core import SCHEMES, PAPER  # noqa: E402
from ehdob_core.widgets import DEFAULT_SETTINGS, TuningDashboard  # noqa: E402

TARGET_MS = 150.0


def slider_moves(n: int, shift: float = 0.0) -> list[dict]:
    """n settings changes: τ and q alternately, each to a value not used before.

    ``shift`` (0 ≤ shift < 1) offsets the values so that two runs never share one.
    """
    m = (n + 1) // 2
    taus = PAPER.tau * 2.5 ** np.linspace(-1, 1, m) * (1 + 0.01 * shift)
    qs = np.linspace(0.1, 2.0, n // 2 + 1) + 0.01 * shift
    moves = []
    for i in range(n):
        moves.append({"tau": float(taus[i // 2])} if i % 2 == 0 else {"q": float(qs[i // 2])})
    return moves


def run(n: int, schemes, cache: bool, shift: float = 0.0) -> dict:
    dash = TuningDashboard(cache_size=64 if cache else 0, schemes=schemes)
    dash.update()                       # warm-up: numba compilation, first model assembly
    dash.update(tau=PAPER.tau * 1.01)   # and one ordinary update
    wall, cpu, sim, draw, status = [], [], [], [], []
    redraws0 = dash.full_redraws
    for move in slider_moves(n, shift):
        t0, c0 = time.perf_counter(), time.process_time()
        out = dash.update(**move)
        wall.append(time.perf_counter() - t0)
        cpu.append(time.process_time() - c0)
        sim.append(out["timing"]["simulate"])
        draw.append(out["timing"]["draw"])
        status.append(out["status"])
    ms = lambda a, p: float(np.percentile(np.asarray(a) * 1e3, p))  # noqa: E731
    return dict(
        mode="slider" if cache else "cold", updates=n, schemes=list(schemes),
        wall_median_ms=ms(wall, 50), wall_p90_ms=ms(wall, 90),
        cpu_median_ms=ms(cpu, 50), cpu_p90_ms=ms(cpu, 90),
        simulate_median_ms=ms(sim, 50), draw_median_ms=ms(draw, 50),
        full_redraws=dash.full_redraws - redraws0, png_bytes=len(dash.png),
        statuses=sorted(set(status)),
    )


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--updates", type=int, default=40, help="timed updates per run (≥ 30)")
    ap.add_argument("--all-schemes", action="store_true", help="show all four schemes (default: the dashboard's)")
    ap.add_argument("--json", type=Path, help="also write the results as JSON")
    args = ap.parse_args(argv)
    if args.updates < 30:
        ap.error("--updates must be at least 30")
    schemes = SCHEMES if args.all_schemes else DEFAULT_SETTINGS["schemes"]
    load0 = os.getloadavg()
    results = [run(args.updates, schemes, cache=True), run(args.updates, schemes, cache=False, shift=0.5)]
    load1 = os.getloadavg()
    print(f"dashboard update, paper scenario, schemes {', '.join(schemes)}, h = {DEFAULT_SETTINGS['h']:g} s, "
          f"{os.cpu_count()} CPUs, load average {load0[0]:.2f} -> {load1[0]:.2f}")
    print(f"{'mode':7s} {'n':>3s} {'wall med':>9s} {'wall p90':>9s} {'cpu med':>8s} {'cpu p90':>8s} "
          f"{'sim med':>8s} {'draw med':>8s} {'full redraws':>12s}")
    for r in results:
        print(f"{r['mode']:7s} {r['updates']:3d} {r['wall_median_ms']:8.1f}  {r['wall_p90_ms']:8.1f}  "
              f"{r['cpu_median_ms']:7.1f}  {r['cpu_p90_ms']:7.1f}  {r['simulate_median_ms']:7.1f}  "
              f"{r['draw_median_ms']:7.1f}  {r['full_redraws']:12d}")
    ok = results[0]["wall_median_ms"] <= TARGET_MS
    print(f"target: median ≤ {TARGET_MS:g} ms for slider moves -> {'met' if ok else 'NOT met'} "
          f"(wall {results[0]['wall_median_ms']:.1f} ms)")
    if args.json:
        args.json.write_text(json.dumps(dict(load=[load0, load1], results=results), indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
