"""Snapshot simulator results and compare two snapshots (a refactoring must not change them).

    .venv/bin/python scripts/compare_results.py save BEFORE.npz      # on the old code
    .venv/bin/python scripts/compare_results.py compare BEFORE.npz   # on the new code

The runs: the paper's scenario (10 s) for every scheme, and the options a
refactoring of the simulator could break (relay, boundary layer, ideal
sliding, digital controllers with the held-command and the emulated DOB,
estimators, measurement noise and quantisation, the filtered PID derivative,
another load and plant).  ``compare`` prints, per run, the largest difference
of y (deg) and of v (V) and fails (exit status 1) above ``--tol`` (1e-9 deg).
"""
from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))
import ehdob_core as eh  # noqa: E402

OBS = dict(measurement="observer", observer_poles=(-300.0, -350.0, -400.0))
RUNS = {
    **{f"paper {s}": (s, dict(t_final=10.0)) for s in eh.SCHEMES},
    "sat": ("dob+gsmc", dict(switch="sat", phi=2.0)),
    "eq": ("dob+gsmc", dict(switch="eq")),
    "gsmc eq x0": ("gsmc", dict(switch="eq", x0=(0.0, 62.83185307179586, 0.0))),
    "digital pid 2 ms": ("pid", dict(Ts=2e-3)),
    "digital pid+dob 1 ms": ("pid+dob", dict(Ts=1e-3)),
    "digital pid+dob 1 ms emulation": ("pid+dob", dict(Ts=1e-3, dob_discretisation="emulation")),
    "digital pid+dob tustin": ("pid+dob", dict(Ts=5e-4, discretisation="tustin")),
    "digital dob+gsmc 50 us": ("dob+gsmc", dict(Ts=5e-5)),
    "digital dob+gsmc sat sigma tustin": ("dob+gsmc", dict(Ts=5e-5, switch="sat", phi=5.0,
                                                          sigma_discretisation="tustin")),
    "observer": ("dob+gsmc", dict(OBS)),
    "differentiator": ("pid+dob", dict(measurement="differentiator", omega_f=3000.0)),
    "noise": ("pid+dob", dict(noise_std=1e-3, seed=3)),
    "quantisation digital": ("pid+dob", dict(Ts=2.5e-4, quantization=1e-2, **OBS)),
    "filtered derivative": ("pid", dict(derivative="filtered", N=2000.0)),
    "linear load other plant": ("pid+dob", dict(load="linear", K_a=17.0, omega_h=90.0, tau=0.02)),
    "gains": ("dob+gsmc", dict(k=(2.0, 0.3, 0.01), q=1.0, h=5e-5)),
}
SIGNALS = ("t", "y", "v", "u", "d")


def snapshot() -> dict:
    out = {}
    for name, (scheme, kw) in RUNS.items():
        kw = dict(kw)
        r = eh.simulate(scheme, kw.pop("t_final", 2.0), **kw)
        for sig in SIGNALS:
            out[f"{name}|{sig}"] = np.asarray(getattr(r, sig))
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("action", choices=("save", "compare"))
    ap.add_argument("file", type=Path)
    ap.add_argument("--tol", type=float, default=1e-9, help="largest allowed |Δy| in deg (default %(default)g)")
    a = ap.parse_args(argv)
    now = snapshot()
    if a.action == "save":
        np.savez_compressed(a.file, **now)
        print(f"saved {len(RUNS)} runs to {a.file}")
        return 0
    before = np.load(a.file)
    worst = 0.0
    print(f"{'run':36s} {'max |Δy| [deg]':>15s} {'max |Δv| [V]':>13s}")
    for name in RUNS:
        if before[f"{name}|t"].shape != now[f"{name}|t"].shape:
            print(f"{name:36s} different time grids")
            return 1
        dy = float(np.max(np.abs(before[f"{name}|y"] - now[f"{name}|y"])))
        dv = float(np.max(np.abs(before[f"{name}|v"] - now[f"{name}|v"])))
        worst = max(worst, dy)
        print(f"{name:36s} {dy:15.3g} {dv:13.3g}")
    ok = worst <= a.tol
    print(f"largest |Δy| {worst:.3g} deg: {'within' if ok else 'ABOVE'} the tolerance {a.tol:g} deg")
    return 0 if ok else 1


if __name__ == "__main__":
    raise SystemExit(main())
