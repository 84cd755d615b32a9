"""Benchmark of the closed-loop simulator (issue #3). Prints numbers measured side by side in one run.

    python benchmarks/bench_simulate.py [--batch 200] [--repeat 20]

1. The paper scenario (2 s) for all four schemes, warm (numba compiled, models cached),
   and with the model cache cleared (what a slider that changes τ or k sees).
2. The same PID loop through python-control's nlsys + interconnect + input_output_response
   (the tool a user would reach for), its accuracy against ours, and the speed ratio.
3. A batch of random plants (K_a, ω_h, ξ_h within ±20 %), one scheme.
"""
import argparse
import importlib
import os
import statistics
import time

import numpy as np
import control as ct

import ehdob_core as eh
from ehdob_core.params import PAPER

sim = importlib.import_module("ehdob_core.simulate")   # the module (eh.simulate is the function)


def timed(fn, repeat):
    """(median, max, min) of ``repeat`` calls, s (the min is the least disturbed by a busy machine)."""
    out = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        out.append(time.perf_counter() - t0)
    return statistics.median(out), max(out), min(out)


def clear_caches():
    if hasattr(eh, "clear_caches"):          # the package's one cache policy
        eh.clear_caches()
    else:                                    # versions before it (to compare the benchmark across versions)
        for f in (sim.controller_system, sim.closed_loop_system, sim._continuous_model, sim._dob_cached):
            f.cache_clear()


def python_control_pid(t_final=2.0, n_eval=2001):
    """The Sec. 4 PID loop with Coulomb friction, built with nlsys/interconnect."""
    p = PAPER
    K, w, xi = p.plant
    l = np.array([p.K_p, p.K_d, p.J]) * np.pi / 180 / p.K_t
    m = p.M_f0 / p.K_t

    def plant_upd(t, x, u, params):
        d = -l @ x - m * np.sign(x[1])
        return [x[1], x[2], -w**2 * x[1] - 2 * xi * w * x[2] + K * w**2 * (u[0] + d)]

    plant = ct.nlsys(plant_upd, lambda t, x, u, params: x, inputs=["v"], outputs=["y", "ydot", "yddot"],
                     states=3, name="plant")

    def pid_upd(t, x, u, params):
        return [u[0] - u[2]]

    def pid_out(t, x, u, params):
        e, edot = u[0] - u[2], u[1] - u[3]
        return [p.k_p * e + p.k_i * x[0] + p.k_d * edot]

    pid = ct.nlsys(pid_upd, pid_out, inputs=["yd", "yd1", "y", "ydot"], outputs=["v"], states=1, name="pid")
    loop = ct.interconnect([plant, pid], inplist=["yd", "yd1"], outlist=["y"])
    T = np.linspace(0, t_final, n_eval)
    wr = 2 * np.pi * p.frequency
    U = [p.amplitude * np.sin(wr * T), p.amplitude * wr * np.cos(wr * T)]
    X0 = [*p.x0, 0.0]
    resp = ct.input_output_response(loop, T, U, X0, solve_ivp_kwargs=dict(rtol=1e-8, atol=1e-8, max_step=1e-3))
    return T, resp.outputs


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--batch", type=int, default=200, help="number of random plants in the batch test")
    ap.add_argument("--repeat", type=int, default=20, help="repetitions for the warm timings")
    args = ap.parse_args()

    t0 = time.perf_counter()
    for s in eh.SCHEMES:
        eh.simulate(s, 2.0)
    print(f"first call (numba load/compile + model build): {time.perf_counter() - t0:.2f} s; "
          f"load average {os.getloadavg()[0]:.2f}")

    acc = {s: float(np.max(np.abs(eh.simulate(s, 2.0).y - eh.simulate(s, 2.0, h=sim.DEFAULT_H / 8).y[::8])))
           for s in eh.SCHEMES}
    print(f"accuracy at h = {sim.DEFAULT_H:g} s (max |Δy| against h/8): "
          + ", ".join(f"{s} {v:.1e} deg" for s, v in acc.items()))

    four = lambda: [eh.simulate(s, 2.0) for s in eh.SCHEMES]
    med, worst, best = timed(four, args.repeat)
    print(f"paper scenario, 4 schemes, 2 s, warm:               median {med * 1e3:7.1f} ms   max {worst * 1e3:7.1f} ms"
          f"   min {best * 1e3:7.1f} ms")
    per = {s: timed(lambda s=s: eh.simulate(s, 2.0), args.repeat)[0] for s in eh.SCHEMES}
    print("  per scheme (median): " + ", ".join(f"{s} {v * 1e3:.1f} ms" for s, v in per.items()))

    def four_cold():
        clear_caches()
        four()
    medc, _, bestc = timed(four_cold, max(3, args.repeat // 4))
    print(f"paper scenario, 4 schemes, model cache cleared:     median {medc * 1e3:7.1f} ms   min {bestc * 1e3:7.1f} ms")

    t0 = time.perf_counter()
    T, y_ct = python_control_pid()
    t_ct = time.perf_counter() - t0
    r = eh.simulate("pid", 2.0)
    err = np.max(np.abs(np.interp(T, r.t, r.y) - y_ct))
    t_ours = per["pid"]
    print(f"PID loop via python-control nlsys+interconnect+input_output_response: {t_ct:.2f} s "
          f"(max |Δy| vs ehdob {err:.1e} deg)")
    print(f"  ehdob pid {t_ours * 1e3:.1f} ms  ->  ratio python-control / ehdob = {t_ct / t_ours:.0f}x")

    rng = np.random.default_rng(2024)
    plants = [PAPER.replace(K_a=PAPER.K_a * rng.uniform(0.8, 1.2), omega_h=PAPER.omega_h * rng.uniform(0.8, 1.2),
                            xi_h=PAPER.xi_h * rng.uniform(0.8, 1.2)) for _ in range(args.batch)]
    for scheme in ("pid+dob", "dob+gsmc"):
        t0 = time.perf_counter()
        rms = [eh.simulate(scheme, 2.0, params=p).rms(0, 2) for p in plants]
        dt = time.perf_counter() - t0
        print(f"batch of {args.batch} random plants (±20 %), {scheme}, 2 s each: {dt:.2f} s "
              f"({dt / args.batch * 1e3:.1f} ms per plant; RMS e median {np.median(rms):.3f} deg)")


if __name__ == "__main__":
    main()
