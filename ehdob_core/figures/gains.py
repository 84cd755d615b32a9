"""Figures of chapter 9, better gains (notebooks/08-better-gains).

Each function draws runs and design points the chapter computed
(:func:`ehdob_core.analysis.gain_design_metrics`); none simulates.
"""
from __future__ import annotations

from typing import Mapping

import matplotlib.pyplot as plt
from matplotlib.figure import Figure

from ..plotting import color, label
from ..results import SimResult
from ..schemes import get as _scheme

__all__ = ["errors_with_k_star", "gain_tradeoff"]


def errors_with_k_star(runs_paper: Mapping[str, SimResult], runs_star: Mapping[str, SimResult], w0_star: float,
                       v_limit: float, v_max: float, shown_v=("pid", "dob+gsmc")) -> Figure:
    """Fig. 9.1: tracking error with the paper's k and with k*, and the controller output with k*.

    Top left: e of every scheme of ``runs_paper``; top right: of ``runs_star``
    (k* = three sliding poles at −``w0_star``, Eq. (18); vertical axis clipped
    to [−1.2, 2.2] deg); bottom: v of the schemes ``shown_v`` with k* against
    the limit ±``v_limit`` (dashed) and the servo-valve range ±``v_max`` (dotted).
    """
    if set(runs_paper) != set(runs_star) or not runs_paper:
        raise ValueError("runs_paper and runs_star must hold runs of the same schemes")
    fig = plt.figure(figsize=(10, 7), layout="tight")
    gs = fig.add_gridspec(2, 2)
    ax = [fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[0, 1]), fig.add_subplot(gs[1, :])]
    for s in runs_paper:
        ax[0].plot(runs_paper[s].t, runs_paper[s].e, color=color(s), lw=0.8, label=label(s))
        ax[1].plot(runs_star[s].t, runs_star[s].e, color=color(s), lw=0.8, label=label(s))
    ax[0].set_title("paper's k")
    ax[1].set_title(f"k* (three poles at −{w0_star:.0f} rad/s)")
    ax[1].set_ylim(-1.2, 2.2)
    for s in shown_v:
        lab = f"{label(s)} (k*)" if _scheme(s).outer == "gsmc" else label(s)
        ax[2].plot(runs_star[s].t, runs_star[s].v, color=color(s), lw=0.6, label=lab)
    for sign in (1, -1):
        ax[2].axhline(sign * v_limit, color="k", ls="--", lw=0.8, label="limit V" if sign > 0 else None)
        ax[2].axhline(sign * v_max, color="k", ls=":", lw=0.8, label="$\\pm v_{max}$" if sign > 0 else None)
    ax[2].set_title("controller output")
    ax[2].set_ylabel("v [V]")
    for a in ax[:2]:
        a.set_ylabel("tracking error e [deg]")
    for a in ax:
        a.set_xlabel("t [s]")
        a.grid(alpha=0.3)
    fig.legend(*ax[0].get_legend_handles_labels(), loc="lower center", ncol=4, bbox_to_anchor=(0.5, 1.0))
    ax[2].legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=4)
    return fig


def gain_tradeoff(families: Mapping[str, list], paper_point: dict, star_point: dict, v_limit: float,
                  rms_other: float, other: str = "pid+dob") -> Figure:
    """Fig. 9.2: what families of sliding gains buy and cost, against their slowest sliding pole.

    Three log-log panels against ``slowest`` (|Re λ| of A_n − b_n k, Eq. (18)):
    peak |v| of DOB+GSMC with the limit ``v_limit`` dashed (top), critical sample
    time T_c in ms (middle), RMS error over 0-2 s with ``other``'s (``rms_other``)
    dashed (bottom).  Black star: ``paper_point``; red star: ``star_point``.

    Parameters
    ----------
    families : mapping
        Family name → list of :func:`ehdob_core.analysis.gain_design_metrics` dicts (at most three families).
    paper_point, star_point : dict
        The metrics of the paper's k and of k*.
    """
    if not 1 <= len(families) <= 3:
        raise ValueError(f"families must hold one to three families of design points, got {len(families)}")
    fig, ax = plt.subplots(3, 1, figsize=(8, 9.5), sharex=True, layout="tight")
    for (lab, pts), mk in zip(families.items(), ("o-", "s--", "^:")):
        sl = [d["slowest"] for d in pts]
        ax[0].loglog(sl, [d["peak_v"] for d in pts], mk, ms=4, label=lab)
        ax[1].loglog(sl, [d["Tc"] * 1e3 for d in pts], mk, ms=4, label=lab)
        ax[2].loglog(sl, [d["rms"] for d in pts], mk, ms=4, label=lab)
    for a, kk, scale in ((ax[0], "peak_v", 1), (ax[1], "Tc", 1e3), (ax[2], "rms", 1)):
        a.plot(paper_point["slowest"], paper_point[kk] * scale, "k*", ms=11, label="paper's k")
        a.plot(star_point["slowest"], star_point[kk] * scale, "r*", ms=11, label="k*")
        a.grid(alpha=0.3, which="both")
    ax[0].axhline(v_limit, color="k", ls="--", lw=0.8, label="limit V")
    ax[0].set_ylabel("peak |v| of DOB+GSMC [V]")
    ax[1].set_ylabel("critical sample\ntime $T_c$ [ms]")
    ax[2].axhline(rms_other, color=color(other), ls="--", lw=0.8, label=label(other))
    ax[2].set_ylabel("RMS error 0-2 s\nof DOB+GSMC [deg]")
    ax[2].set_xlabel("slowest sliding pole |Re λ| [rad/s]")
    ax[0].legend(fontsize=7)
    ax[2].legend(fontsize=7)
    return fig
