"""Median update time of every live explorer of the book (issue: ≤ 150 ms each).

One update = what a slider release costs in the kernel: recompute (frequency
responses or a simulation), redraw, encode the PNG.  Measured headless on the
Agg canvas, in this process, after one warm-up update (numba compiled, caches
built), over slider moves that each go to a position not visited before
(neighbouring positions of the slider specs in :mod:`ehdob_core.sliders`, as a
keyboard user moves them):

* ``chapter02-tau``      — :class:`ehdob_core.explorers.DobTauExplorer`;
* ``chapter03-k``        — :class:`ehdob_core.explorers.GsmcExplorer`, LQR weight q₁ (hence k);
* ``chapter03-q``        — the same explorer, switching gain q;
* ``chapter05-dashboard-q`` / ``-tau`` / ``-k`` — :class:`ehdob_core.widgets.TuningDashboard`
  (``update(q=...)``, ``update(tau=...)``, ``update(k_preset=...)``; each k preset at a q
  not used before, so no update is a cache hit).

"before" reproduces the chapters' explorer cells as they were (a new pyplot
figure per update, python-control interconnections and frequency responses,
``plt.show()`` through the inline backend = a tight-bbox ``savefig`` to PNG);
the dashboard has no "before" here (``benchmarks/bench_dashboard.py`` covers
it).  Browser time (release → new image) adds the widget round trip; see
``tests/test_jupyter_live.py``.

The last lines are one per explorer, ``<explorer>: median <N> ms``, for scripts.

Usage::

    .venv/bin/python benchmarks/bench_explorers.py [--updates 12] [--no-before] [--json out.json]
"""
from __future__ import annotations

import argparse
import contextlib
import io
import json
import os
import sys
import time
import warnings
from pathlib import Path

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))
import ehdob_core as eh  # noqa: E402
from ehdob_core import dob, explorers, gsmc, plant, sliders  # noqa: E402
from ehdob_core.params import PAPER  # noqa: E402
from ehdob_core.simulate import single_blas_thread  # noqa: E402

TARGET_MS = 150.0


# --------------------------------------------------------------------------- slider walks
def walk(name: str, n: int, start=None) -> list:
    """n positions of slider ``name``, neighbours in turn, never the same twice, starting next to ``start``."""
    pos = list(sliders.spec(name).positions())
    start = sliders.spec(name).default if start is None else start
    i0 = min(range(len(pos)), key=lambda i: abs(pos[i] - start) if pos[i] is not None else 1e9)
    out, up, i = [], True, i0
    visited = {i0}
    while len(out) < n and len(visited) < len(pos):
        j = i + 1 if up else i - 1
        if not 0 <= j < len(pos):
            up = not up
            j = i0 + 1 if up else i0 - 1
            while j in visited and 0 <= j < len(pos):
                j += 1 if up else -1
            if not 0 <= j < len(pos):
                break
        if j not in visited:
            out.append(pos[j])
            visited.add(j)
        i = j
    return out


def drag_walk(name: str, n: int, start=None, share: float = 0.3) -> list:
    """n positions of slider ``name`` as mouse drags reach them: each ``share`` of the range from the last.

    The browser test drags a handle by 30 % of the track; a jump that far
    usually changes an axis limit, so these moves measure the updates that
    redraw a figure's background (the keyboard's neighbours mostly blit).
    """
    pos = list(sliders.spec(name).positions())
    start = sliders.spec(name).default if start is None else start
    i0 = min(range(len(pos)), key=lambda i: abs(pos[i] - start) if pos[i] is not None else 1e9)
    step = max(1, int(round(share * (len(pos) - 1))))
    out, visited, i, k = [], {i0}, i0, 0
    while len(out) < n and len(visited) < len(pos):
        j = i + step if i + step < len(pos) else i - step          # there and back, a little further each time
        j = min(max(j + (k % 3) - 1, 0), len(pos) - 1)
        while j in visited and len(visited) < len(pos):
            j = (j + 1) % len(pos)
        out.append(pos[j])
        visited.add(j)
        i, k = j, k + 1
    return out


class PlainDraws:
    """Context: redraws as before the text stamps and partial redraws (the "before" of the drag rows).

    Every new background is a plain full ``canvas.draw()`` (every text laid out and
    rasterised again, all four axes of the dashboard drawn), and the dashboard's
    status texts (the amber actuator warning) are drawn at every update, not
    copied from kept pixels (``plotting.TextPixels``).  Not reproduced: the
    explorers' old title line of numbers drawn into every PNG (now HTML above the
    image) and the old decimation to 1,500-2,000 points per trace (now 800; the
    "before" objects are built with the old values).
    """

    OLD_MAX_POINTS = {"DobTauExplorer": None, "GsmcExplorer": 1500, "TuningDashboard": 2000}

    def __enter__(self):
        from ehdob_core import plotting, widgets

        self._orig = (plotting.TextStamps.full_draw, widgets.DashboardView._redraw_changed_axes,
                      plotting.TextPixels.draw)
        plotting.TextStamps.full_draw = lambda stamps, artists, key=None: stamps.canvas.draw()
        widgets.DashboardView._redraw_changed_axes = lambda view, bg_key: False
        plotting.TextPixels.draw = lambda pixels, artist: pixels.canvas.figure.draw_artist(artist)
        return self

    def __exit__(self, *exc):
        from ehdob_core import plotting, widgets

        (plotting.TextStamps.full_draw, widgets.DashboardView._redraw_changed_axes,
         plotting.TextPixels.draw) = self._orig


def timed(fn, values) -> list[float]:
    ts = []
    for v in values:
        t0 = time.perf_counter()
        fn(v)
        ts.append(time.perf_counter() - t0)
    return ts


# --------------------------------------------------------------------------- "before": the notebook cells
class NotebookChapter02:
    """The τ explorer cell of notebooks/02 before this change (dob_tau_figure + dob_bode)."""

    def __init__(self):
        import control as ct
        import matplotlib.pyplot as plt
        from ehdob_core import chapter

        chapter.setup()
        self.ct, self.plt = ct, plt
        self.G_p, self.G_n = plant.actual_plant_tf(PAPER), plant.nominal_plant_tf(PAPER)
        self.w_bode = np.logspace(-1, 4, 1200)
        self.w_ref = 2 * np.pi * PAPER.frequency

    def _bode(self, axes, taus, highlight):
        ct, w_bode = self.ct, self.w_bode
        a0, a1 = axes
        a1.loglog(w_bode, np.abs(np.squeeze(self.G_p(1j * w_bode))), "k", lw=1, label=r"$G_p$ (no DOB)")
        for i, tau_ in enumerate(taus):
            col, lw = f"C{i}", 2.2
            Qt = dob.q_filter(tau_)
            _, gdy = dob.loop_transfer_functions(params=PAPER.replace(tau=float(tau_)))
            lab = fr"$\tau$ = {1e3 * tau_:.3g} ms"
            a0.loglog(w_bode, ct.frequency_response(Qt, w_bode).magnitude, color=col, lw=lw, label=r"$|Q|$, " + lab)
            a0.loglog(w_bode, ct.frequency_response(1 - Qt, w_bode).magnitude, "--", color=col, lw=lw,
                      label=r"$|1-Q|$, " + lab)
            a1.loglog(w_bode, ct.frequency_response(gdy, w_bode).magnitude, color=col, lw=lw, label=r"$G_{DY}$, " + lab)
        a0.set_ylim(1e-6, 3)
        a0.set_ylabel("magnitude [1]")
        a1.set_ylim(1e-6, 1e3)
        a1.set_ylabel("magnitude [deg/V]")
        for a in axes:
            a.axvline(self.w_ref, color="0.5", lw=0.8, ls=":")
            a.set_xlabel(r"$\omega$ [rad/s]")
            a.grid(True, which="both", alpha=0.25)
            a.legend(fontsize=7, loc="lower left")
        a0.set_title(r"Q-filter $Q$ (solid) and $1-Q$ (dashed)")
        a1.set_title(r"disturbance to output, $|G_{DY}(j\omega)|$")

    def __call__(self, tau):
        plt = self.plt
        p = PAPER.replace(tau=float(tau))
        fig, ax = plt.subplots(1, 2, figsize=(11, 4))
        self._bode(ax, (tau,), highlight=tau)
        hf = dob.high_frequency_gain(dob.q_gn_inverse(dob.q_filter(tau), self.G_n))
        fig.suptitle(fr"$\tau$ = {1e3 * tau:.3g} ms:  $\|Q\Delta\|_\infty$ = {dob.small_gain_margin(p):.3f},  "
                     fr"noise gain $y\to\hat d$ = {hf:.3g} V/deg")
        plt.tight_layout()
        _inline_show(fig)


class NotebookChapter03:
    """The q₁/q explorer cell of notebooks/03 before this change (gsmc_explorer + plot_variant)."""

    def __init__(self):
        import matplotlib.pyplot as plt
        from ehdob_core import chapter

        chapter.setup()
        self.plt = plt
        ref = eh.SineReference(PAPER.amplitude, PAPER.frequency)
        self.x_e0 = ref(np.zeros(1))[:3, 0] - np.array(PAPER.x0)

    def __call__(self, log10_q1, q):
        plt = self.plt
        k_ = gsmc.lqr_gain(PAPER, Q=(10**log10_q1, 0.01, 0.01))
        p = PAPER.replace(k=tuple(float(v) for v in k_), q=float(q))
        poles_ = np.linalg.eigvals(gsmc.closed_loop_matrix(p))
        fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
        t_ = np.linspace(0, 2.0, 161)
        e_ = gsmc.sliding_error_response(t_, self.x_e0, p)[0]
        r_ = eh.simulate("dob+gsmc", t_final=2.0, params=p)
        ax[0].plot(t_, e_, "--", color="C0", lw=1.2)
        ax[0].plot(r_.t, r_.e, color="C0", lw=0.9, label="DOB+GSMC")
        ax[1].plot(r_.t, r_.v, color="C0", lw=0.6, label="DOB+GSMC")
        ax[0].set_ylabel("tracking error [deg]")
        ax[1].set_ylabel("controller output $v$ [V]")
        v_late = r_.v[r_.t > 0.02]
        ax[1].set_ylim(min(-1, 1.2 * v_late.min()), max(1, 1.2 * v_late.max()))
        for a in ax:
            a.set_xlabel("t [s]")
            a.grid(alpha=0.3)
        fig.suptitle(f"k = {np.round(p.k, 4)}, poles {np.round(poles_, 2)}, q = {q:g} V: "
                     f"RMS error (1-2 s) = {r_.rms(1, 2):.3g} deg")
        plt.tight_layout()
        _inline_show(fig)


def _inline_show(fig):
    """What ``plt.show()`` costs under the inline backend: a tight-bbox PNG, then the figure is closed."""
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", bbox_inches="tight")
    plt.close(fig)


# --------------------------------------------------------------------------- runs
def bench(n: int, before: bool) -> dict:
    rows = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        eh.simulate("dob+gsmc")                                  # numba compiled before anything is timed

        # chapter 02
        taus = walk("tau", n)
        ex2 = explorers.DobTauExplorer()
        ex2.update()
        rows["chapter02-tau"] = dict(after=timed(lambda v: ex2.update(tau=v), taus))
        if before:
            nb2 = NotebookChapter02()
            nb2(PAPER.tau)
            rows["chapter02-tau"]["before"] = timed(nb2, taus[: max(3, n // 2)])

        # chapter 03
        q1s = walk("lqr_q1", n)
        qs = walk("q", n)
        ex3 = explorers.GsmcExplorer()
        ex3.update()
        rows["chapter03-k"] = dict(after=timed(lambda v: ex3.update(lqr_q1=v), q1s))
        ex3.update(lqr_q1=sliders.spec("lqr_q1").default)
        rows["chapter03-q"] = dict(after=timed(lambda v: ex3.update(q=v), qs))
        if before:
            nb3 = NotebookChapter03()
            nb3(np.log10(0.1), PAPER.q)
            m = max(3, n // 2)
            rows["chapter03-k"]["before"] = timed(lambda v: nb3(np.log10(v), PAPER.q), q1s[:m])
            rows["chapter03-q"]["before"] = timed(lambda v: nb3(np.log10(0.1), v), qs[:m])

        # chapter 05: the dashboard (public API only)
        from ehdob_core.widgets import TuningDashboard

        dash = TuningDashboard()
        dash.update()
        rows["chapter05-dashboard-q"] = dict(after=timed(lambda v: dash.update(q=v), walk("q", n, start=0.55)))
        dash.update(q=PAPER.q)
        rows["chapter05-dashboard-tau"] = dict(after=timed(lambda v: dash.update(tau=v), walk("tau", n)))
        dash.update(tau=PAPER.tau)
        presets = ["lqr", "poles-10", "poles-30", "poles-50", "paper"]
        k_times = []
        for c in range(max(1, -(-n // len(presets)))):
            dash.update(q=PAPER.q + 0.01 * (c + 1))               # not timed: a q never used, so no cache hit
            k_times += timed(lambda v: dash.update(k_preset=v), presets)
        rows["chapter05-dashboard-k"] = dict(after=k_times[:n])
    rows.update(bench_drags(n))
    return rows


def bench_drags(n: int) -> dict:
    """Mouse-drag moves (:func:`drag_walk`): as now ("after") and with the plain redraws of :class:`PlainDraws`
    ("before"), side by side.

    Each variant gets new explorers, so neither reuses the other's backgrounds.
    """
    from ehdob_core.widgets import TuningDashboard

    cases = {"chapter02-tau": (explorers.DobTauExplorer, "tau"), "chapter03-k": (explorers.GsmcExplorer, "lqr_q1"),
             "chapter03-q": (explorers.GsmcExplorer, "q"), "chapter05-dashboard-q": (TuningDashboard, "q"),
             "chapter05-dashboard-tau": (TuningDashboard, "tau")}
    rows = {}
    for kind, (make, name) in cases.items():
        values, r = drag_walk(name, n), {}
        for variant in ("after", "before"):
            mp = PlainDraws.OLD_MAX_POINTS[make.__name__] if variant == "before" else None
            obj = make(max_points=mp) if mp else make()
            with (PlainDraws() if variant == "before" else contextlib.nullcontext()):
                obj.update()
                r[variant] = timed(lambda v: obj.update(**{name: v}), values)
            r[f"full_redraws_{variant}"] = obj.full_redraws - 1
        rows[kind + " (drag)"] = r
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--updates", type=int, default=12, help="slider moves per explorer (default 12)")
    ap.add_argument("--no-before", action="store_true", help="skip the slow 'before' variants")
    ap.add_argument("--json", type=Path, help="write the raw timings (s) here")
    args = ap.parse_args(argv)
    if args.updates < 3:
        ap.error("--updates must be at least 3")

    load = os.getloadavg()
    t0 = time.perf_counter()
    with single_blas_thread():
        rows = bench(args.updates, before=not args.no_before)
    print(f"load average before the run: {load[0]:.2f} {load[1]:.2f} {load[2]:.2f} "
          f"({os.cpu_count()} CPUs); run took {time.perf_counter() - t0:.0f} s")
    print("median of one update (recompute + redraw + PNG encode), headless, ms:")
    print(f"{'explorer':26s} {'before':>10s} {'after':>9s} {'speed-up':>9s} {'after p90':>10s}")
    for name, r in rows.items():
        after = 1e3 * np.median(r["after"])
        p90 = 1e3 * np.percentile(r["after"], 90)
        if "before" in r:
            b = 1e3 * np.median(r["before"])
            print(f"{name:26s} {b:10.0f} {after:9.0f} {b / after:8.1f}× {p90:10.0f}")
        else:
            print(f"{name:26s} {'—':>10s} {after:9.0f} {'':>9s} {p90:10.0f}")
    slow = [n for n, r in rows.items() if 1e3 * np.median(r["after"]) > TARGET_MS]
    print(f"target ≤ {TARGET_MS:.0f} ms median: " + ("met by every explorer" if not slow else
                                                     "NOT met by " + ", ".join(slow)))
    if args.json:
        args.json.write_text(json.dumps(dict(load=load, rows=rows), indent=1))
    for name, r in rows.items():
        print(f"{name}: median {1e3 * np.median(r['after']):.0f} ms")
    return 0


if __name__ == "__main__":
    sys.exit(main())
