"""Figures of chapter 8, robustness by Monte Carlo (notebooks/07-robustness-monte-carlo).

Each function draws arrays of a :class:`ehdob_core.montecarlo.MonteCarloResult`
(or of several) that the chapter computed; none simulates.
"""
from __future__ import annotations

from typing import Mapping

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure
from matplotlib.ticker import FuncFormatter, LogLocator, NullFormatter, ScalarFormatter

from ..montecarlo import OK
from ..plotting import color, label

__all__ = ["UNSTABLE_COLOR", "rms_distribution", "no_friction_ratio", "small_gain_sweeps", "wide_small_gain"]

#: Red of the runs that are unstable in simulation (Figs. 8.3, 8.4).
UNSTABLE_COLOR = "#b91c1c"


def rms_distribution(rms: Mapping[str, np.ndarray], friction) -> Figure:
    """Fig. 8.1: the RMS tracking error over 0-2 s of each scheme on the drawn plants.

    Top left: box plots (whiskers min/max, log scale); top right: histograms of
    the error relative to each scheme's median; bottom: PID's and PID+DOB's
    error against the friction factor ``friction`` (M_f0 / paper's M_f0 per plant).

    Parameters
    ----------
    rms : mapping
        Scheme → RMS error per plant [deg], in the order drawn.
    friction : array
        Friction factor per plant (same length).
    """
    friction = np.asarray(friction, float)
    if not rms or any(np.shape(r) != friction.shape for r in rms.values()):
        raise ValueError("rms must map schemes to arrays of one value per plant, as long as friction")
    names = list(rms)
    fig = plt.figure(figsize=(11, 8), layout="tight")
    gs = fig.add_gridspec(2, 2)
    ax = [fig.add_subplot(gs[0, 0]), fig.add_subplot(gs[0, 1]), fig.add_subplot(gs[1, :])]
    ax[0].boxplot([rms[s] for s in names], whis=(0, 100))
    ax[0].set_xticks(range(1, len(names) + 1), [label(s) for s in names])
    ax[0].set_yscale("log")
    ax[0].set_ylabel("RMS tracking error, 0-2 s [deg]")
    ax[0].set_title(f"{friction.size} plants per scheme (whiskers: min/max)")
    for s in names:
        rel = rms[s] / np.median(rms[s]) - 1
        ax[1].hist(100 * rel, bins=30, histtype="step", lw=1.4, color=color(s), label=label(s))
    ax[1].set_xlabel("RMS error relative to the scheme's median [%]")
    ax[1].set_ylabel("plants")
    ax[1].set_title("spread of the RMS error")
    ax[1].legend(fontsize="small")
    for s, mk in (("pid", "o"), ("pid+dob", "s")):
        if s in rms:
            ax[2].plot(friction, rms[s], mk, ms=3, color=color(s), label=label(s))
    ax[2].set_xlabel("friction factor $M_{f0}/M_{f0}^{paper}$")
    ax[2].set_ylabel("RMS error, 0-2 s [deg]")
    ax[2].set_title("what drives the error")
    ax[2].legend(fontsize="small")
    for a in ax:
        a.grid(alpha=0.3)
    return fig


def no_friction_ratio(K_a, ratio, K_an: float) -> Figure:
    """Fig. 8.2: RMS(PID+DOB) / RMS(PID) over 0-2 s against the plant gain K_a, plants without friction.

    Dashed lines at ratio 1 and at the nominal gain ``K_an``: below 1 the DOB helps.
    """
    K_a, ratio = np.asarray(K_a, float), np.asarray(ratio, float)
    if K_a.shape != ratio.shape:
        raise ValueError("K_a and ratio must have one value per plant")
    fig, ax = plt.subplots(figsize=(6.5, 3.4), layout="tight")
    ax.plot(K_a, ratio, "o", ms=3, color=color("pid+dob"))
    ax.axhline(1, color="0.3", ls="--", lw=0.8)
    ax.axvline(K_an, color="0.3", ls="--", lw=0.8)
    ax.set_xlabel("plant gain $K_a$")
    ax.set_ylabel("RMS(PID+DOB) / RMS(PID), 0-2 s")
    ax.set_title("No friction: the DOB helps the PID only where $K_a < K_{an}$")
    ax.grid(alpha=0.3)
    return fig


_SYM = {"K_a": "$K_a$", "omega_h": r"$\omega_h$", "xi_h": r"$\xi_h$"}


def small_gain_sweeps(factors, sweep: Mapping) -> Figure:
    """Fig. 8.3: small-gain numbers along one-parameter sweeps, with the simulated outcome of each run.

    Per swept parameter (one panel each, log-log, at most three): the inner-loop
    number ‖QΔ‖∞ (black) and the numbers with the outer loop of PID+DOB and
    DOB+GSMC (:func:`ehdob_core.montecarlo.outer_small_gain`), each run marked
    (filled red: unstable in simulation); dashed line at 1.  The fourth panel
    holds the legend.

    Parameters
    ----------
    factors : array
        The swept factors (parameter / paper value).
    sweep : mapping
        Parameter name (``"K_a"``, ``"omega_h"``, ``"xi_h"``) → MonteCarloResult
        over the plants of ``factors`` with PID+DOB and DOB+GSMC among its schemes.
    """
    factors = np.asarray(factors, float)
    if not 1 <= len(sweep) <= 3 or set(sweep) - set(_SYM):
        raise ValueError(f"sweep must map one to three of {', '.join(_SYM)} to results")
    fig, axs = plt.subplots(2, 2, figsize=(8.5, 6.4), sharey=True, layout="tight")
    ax, lax = axs.ravel()[:3], axs[1, 1]          # three sweeps; the legend gets the 4th place
    for a, (name, r) in zip(ax, sweep.items()):
        a.loglog(factors, r.small_gain, "k-", lw=1, label=r"$\|Q\Delta\|_\infty$ (inner loop)")
        for s, mk in (("pid+dob", "o"), ("dob+gsmc", "s")):
            i = r.index(s)
            so = r.small_gain_outer[i]
            a.loglog(factors, so, "-", color=color(s), lw=1, label=f"with the outer loop, {label(s)}")
            bad = r.status[i] != OK
            a.loglog(factors[~bad], so[~bad], mk, color=color(s), mfc="none", ms=5)
            a.loglog(factors[bad], so[bad], mk, color=UNSTABLE_COLOR, ms=6,
                     label=f"{label(s)} unstable in simulation" if bad.any() else None)
        a.axhline(1, color="0.3", ls="--", lw=0.8)
        a.set_xlabel(_SYM[name] + " / paper value")
        a.grid(alpha=0.3, which="both")
        a.set_xticks([0.2, 0.5, 1, 2, 5])
        a.xaxis.set_major_formatter(ScalarFormatter())
        a.xaxis.set_minor_formatter(NullFormatter())
    ax[0].set_ylabel("small-gain number")
    ax[2].set_ylabel("small-gain number")
    lax.axis("off")
    lax.legend(*ax[min(1, len(sweep) - 1)].get_legend_handles_labels(), loc="center")
    fig.suptitle("Small-gain numbers (curves) and simulated outcomes\n(markers; red = the loop is unstable)")
    return fig


def wide_small_gain(omega_factor, small_gain, small_gain_outer, failed) -> Figure:
    """Fig. 8.4: the inner-loop small-gain number and the one with the PID outer loop, per drawn plant.

    Two log-scale scatter panels against the plant's ω_h factor: ‖QΔ‖∞ (top)
    and ‖QΔ/(1 + CG_p)‖∞ with the PID (bottom), PID+DOB stable (grey dots) or
    unstable in simulation (red crosses, ``failed``); dashed line at 1.
    """
    x, sg, sgo = (np.asarray(a, float) for a in (omega_factor, small_gain, small_gain_outer))
    failed = np.asarray(failed, bool)
    if not x.shape == sg.shape == sgo.shape == failed.shape:
        raise ValueError("omega_factor, small_gain, small_gain_outer and failed must have one value per plant")
    fig, ax = plt.subplots(2, 1, figsize=(8, 8), sharex=True, layout="tight")
    for a, y, lab in ((ax[0], sg, r"$\|Q\Delta\|_\infty$"), (ax[1], sgo, r"$\|Q\Delta/(1 + CG_p)\|_\infty$, PID")):
        a.scatter(x[~failed], y[~failed], s=10, c="0.35", label="PID+DOB stable")
        a.scatter(x[failed], y[failed], s=18, c=UNSTABLE_COLOR, marker="x", label="PID+DOB unstable")
        a.axhline(1, color="k", ls="--", lw=0.8)
        a.set_yscale("log")
        a.set_ylabel(lab)
        a.yaxis.set_minor_formatter(NullFormatter())
        a.grid(alpha=0.3, which="both")
        a.legend(fontsize="small")
    ax[0].set_title("inner-loop test: many false alarms")
    ax[1].set_title("with the outer loop: sharper")
    ax[0].yaxis.set_major_locator(LogLocator(subs=(1.0, 2.0, 5.0)))     # less than two decades: label 1, 2, 5
    ax[0].yaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))
    ax[1].set_xlabel(r"$\omega_h$ / paper value")
    return fig
