"""Figures of chapter 5, the simulation comparison (notebooks/04-simulation-comparison).

The paper's Figures 2-4 are drawn by :func:`ehdob_core.reproduce.figure2`,
:func:`~ehdob_core.reproduce.figure3` and :func:`~ehdob_core.reproduce.figure4`
(one code path with the command line); the functions here call them and give
them the chapter's titles (Figs. 5.1, 5.2, 5.5), and draw the chapter's own
figures (Figs. 5.3, 5.4).
"""
from __future__ import annotations

import re
from typing import Mapping

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from .. import reproduce as _rp
from ..chapter import fmt_us
from ..plotting import color, label
from ..results import SimResult

__all__ = ["paper_figure2", "paper_figure3", "paper_figure4", "sliding_prediction", "switching_function"]


def paper_figure2(base: Mapping[str, SimResult], zoom=(0.0, 2.0)) -> Figure:
    """Fig. 5.1: the paper's Figure 2 rebuilt, angle y of each scheme against y_d.

    :func:`ehdob_core.reproduce.figure2` (full span and the ``zoom`` window),
    titled "paper's Fig. 2 (rebuilt)".
    """
    fig = _rp.figure2(base, zoom=zoom)
    ax = fig.axes[0]
    ax.set_title(ax.get_title().replace("Figure 2 (rebuilt)", "paper's Fig. 2 (rebuilt)"))
    return fig


def paper_figure3(base: Mapping[str, SimResult]) -> Figure:
    """Fig. 5.2: the paper's Figure 3 rebuilt, tracking error e = y_d − y, linear and log |e|.

    :func:`ehdob_core.reproduce.figure3`, titled "paper's Fig. 3 (rebuilt)".
    """
    fig = _rp.figure3(base)
    fig.axes[0].set_title("paper's Fig. 3 (rebuilt): tracking errors")
    return fig


def paper_figure4(shown: Mapping[str, tuple], kick_after: float = 0.05) -> Figure:
    """Fig. 5.5: the paper's Figure 4 rebuilt, DOB+GSMC controller output v = u − d̂ (Eq. (19)).

    :func:`ehdob_core.reproduce.figure4` of the realisations ``shown``
    (key → (label, SimResult), from :func:`ehdob_core.reproduce.chattering`),
    with the left panels on one common scale that leaves out the one-sample
    kick v(0) of Eq. (10) (the scale is 1.15 times the largest |v| after
    ``kick_after`` seconds); each left title gives times in µs and the
    off-scale v(0).
    """
    if not shown:
        raise ValueError("shown must name at least one realisation (key -> (label, SimResult))")
    fig = _rp.figure4(shown)
    fig.suptitle("paper's Fig. 4 (rebuilt): DOB+GSMC controller output v = u − d̂ (Eq. (19))")
    v_lim = 1.15 * max(np.max(np.abs(r.v[r.t > kick_after])) for _, r in shown.values())
    for ax, (_, r) in zip(fig.axes[::2], shown.values()):
        ax.set_ylim(-v_lim, v_lim)
        title = re.sub(r"(\d[\d.e+-]*) s\b", lambda m: fmt_us(float(m.group(1))), ax.get_title(loc="left"))
        ax.set_title(title + f"  (v(0) = {r.v[0]:.2f} V, off scale)", fontsize=10.5, loc="left")
    for ax in fig.axes[1::2]:
        ax.title.set_fontsize(10.5)
    return fig


def sliding_prediction(run: SimResult, pred, other: SimResult, t_max: float = 4.0) -> Figure:
    """Fig. 5.3: the DOB+GSMC error, simulated and predicted by the sliding dynamics Eq. (18).

    Parameters
    ----------
    run : SimResult
        The DOB+GSMC run; ``pred`` is Eq. (18)'s error from x_e(0) on ``run.t``
        (:func:`ehdob_core.reproduce.sliding_prediction`).
    other : SimResult
        The run drawn for comparison (PID+DOB in the chapter), on the same time grid.
    t_max : float
        Right end of the plot [s].
    """
    pred = np.asarray(pred)
    if pred.shape != run.t.shape or other.t.shape != run.t.shape:
        raise ValueError("pred and other must be on the time grid of run")
    fig, ax = plt.subplots(figsize=(9, 3.2))
    m = run.t <= t_max
    ax.plot(run.t[m], run.e[m], color=color("dob+gsmc"), label=f"{label('dob+gsmc')}, simulated")
    ax.plot(run.t[m], pred[m], "k--", lw=1, label="Eq. (18) from $x_e(0)$")
    ax.plot(run.t[m], other.e[m], color=color(other.scheme), lw=0.8, label=f"{label(other.scheme)}, simulated")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("e [deg]")
    ax.grid(alpha=0.3)
    ax.legend()
    return fig


def switching_function(run: SimResult, e_free, e_forced, band: float, t_max: float = 2.0) -> Figure:
    """Fig. 5.4: |s| of DOB+GSMC against the sliding band, and the error Eq. (18) does not predict.

    Top: |s| (log scale, +10⁻³ so s = 0 is drawn) with the band 2·c·b_n·q·h
    (:func:`ehdob_core.reproduce.sliding_band`). Bottom: ``run.e − e_free``
    (``e_free`` is Eq. (18) from x_e(0)) and ``e_forced``, the response of the
    error dynamics to the input q·w + d̃
    (:func:`ehdob_core.reproduce.error_decomposition`), up to ``t_max``.
    """
    e_free, e_forced = np.asarray(e_free), np.asarray(e_forced)
    if e_free.shape != run.t.shape or e_forced.shape != run.t.shape:
        raise ValueError("e_free and e_forced must be on the time grid of run")
    if not band > 0:
        raise ValueError(f"band must be > 0, got {band!r}")
    m = run.t <= t_max
    fig, (a0, a1) = plt.subplots(2, 1, figsize=(10, 5), sharex=True, layout="constrained")
    a0.semilogy(run.t[m], np.abs(run.s[m]) + 1e-3, lw=0.7, color=color("dob+gsmc"), label="|s|, DOB+GSMC")
    a0.axhline(band, color="k", ls="--", lw=1, label="sliding band 2·c·b_n·q·h")
    a0.set_ylabel("|s| [c-weighted deg]")
    a0.set_ylim(1e-1, 1e5)
    a0.grid(alpha=0.3)
    a0.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))    # outside: the data fill the panel
    a1.plot(run.t[m], (run.e - e_free)[m], lw=1.2, color=color("dob+gsmc"), label="simulated e minus Eq. (18)")
    a1.plot(run.t[m], e_forced[m], "k--", lw=1, label="response to q·w + d̃")
    a1.set_xlabel("t [s]")
    a1.set_ylabel("e [deg]")
    a1.grid(alpha=0.3)
    a1.legend(loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig
