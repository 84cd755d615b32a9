"""Figures of Chapter 4, global sliding mode control (``notebooks/03-global-sliding-mode``).

Each function draws :class:`~ehdob_core.results.SimResult` runs and the
prediction of Eq. (18) (:func:`ehdob_core.gsmc.sliding_error_response`) that
the chapter computed, and returns the figure.  (Fig. 4.3, the GSMC explorer,
is :func:`ehdob_core.explorers.gsmc_explorer`.)  A scheme is drawn in its
registry colour (:func:`ehdob_core.plotting.color`); the LQR weights of
Fig. 4.2 are not schemes and take colours no scheme uses.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

from .. import plotting

__all__ = ["sliding_error", "lqr_weights"]

#: Colours of the LQR weights of Fig. 4.2, in the order given.
VARIANT_COLORS = ("#D55E00", "#56B4E9", "0.2")     # Okabe-Ito vermillion and sky blue, dark grey: no scheme's


def sliding_error(r_paper, r_ideal, t_pred, e_pred, r_pid):
    """Fig. 4.1: tracking error of DOB+GSMC with the paper's k against the prediction of Eq. (18), and the PID.

    Parameters
    ----------
    r_paper : SimResult
        DOB+GSMC in the paper's scenario (loads, G_p ≠ G_n, sgn).
    r_ideal : SimResult
        DOB+GSMC with G_p = G_n, no loads and ideal sliding (``switch="eq"``).
    t_pred, e_pred : array_like
        The prediction of Eq. (18): time (s) and error (deg).
    r_pid : SimResult
        The PID of Sec. 4 in the paper's scenario.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = plt.subplots(figsize=(8, 3.8), layout="tight")
    ax.plot(r_paper.t, r_paper.e, color="0.6", lw=0.9, label="DOB+GSMC, paper scenario (loads, $G_p \\neq G_n$, sgn)")
    ax.plot(r_ideal.t, r_ideal.e, color=plotting.color("dob+gsmc"), lw=2.5, alpha=0.6,
            label="DOB+GSMC, $G_p = G_n$, no loads, ideal sliding")
    ax.plot(t_pred, e_pred, "--", color="k", lw=1.3, label="prediction of Eq. (18)")
    ax.plot(r_pid.t, r_pid.e, color=plotting.color("pid"), lw=0.9, label="PID, paper scenario")
    ax.axhline(0, color="k", lw=0.5)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("tracking error $e = y_d - y$ [deg]")
    ax.set_title("Sliding dynamics at the paper's k, from the paper's initial state")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    return fig


def lqr_weights(t_pred, e_pred: dict, runs: dict, slow: dict, q: float):
    """Fig. 4.2: three LQR weights q₁: the error predicted by Eq. (18) and simulated, and the controller output v.

    Parameters
    ----------
    t_pred : array_like
        Time of the predictions, s.
    e_pred : dict
        ``{q1: error predicted by Eq. (18) on t_pred}``, deg.
    runs : dict
        ``{q1: SimResult}`` of DOB+GSMC in the paper's scenario with that gain.
    slow : dict
        ``{q1: slowest pole of A_n − b_n k}`` (complex, 1/s), for the legend.
    q : float
        The switching gain of the runs, V (title).

    Returns
    -------
    matplotlib.figure.Figure
        Two panels (error, v) and one legend above them; the kick v(0) is
        off the scale of the right panel and given in its title.
    """
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.8))
    for q1_, col in zip(runs, VARIANT_COLORS):
        r_, slow_ = runs[q1_], slow[q1_]
        label = fr"$q_1$ = {q1_:g}: slow poles {slow_.real:.2f} ± {abs(slow_.imag):.2f}j"
        ax[0].plot(t_pred, e_pred[q1_], "--", color=col, lw=1.2)
        ax[0].plot(r_.t, r_.e, color=col, lw=0.9, label=label)
        ax[1].plot(r_.t, r_.v, color=col, lw=0.6, label=label)
    ax[0].set_ylabel("tracking error [deg]")
    ax[0].set_title("error: prediction (dashed) and simulation (solid) coincide")
    ax[1].set_ylabel("controller output $v$ [V]")
    v_late = np.concatenate([r_.v[r_.t > 0.02] for r_ in runs.values()])
    ax[1].set_ylim(1.2 * v_late.min(), 1.2 * v_late.max())       # the initial kick k x_e(0) is off scale: say so
    kicks = " / ".join(f"{r_.v[0]:.0f}" for r_ in runs.values())
    ax[1].set_title(f"controller output (relay switching, $q$ = {q:g} V)\noff scale at t = 0: v(0) = {kicks} V")
    styles = [Line2D([], [], color="0.3", ls="--", lw=1.2, label="dashed: Eq. (18)"),
              Line2D([], [], color="0.3", lw=0.9, label="solid: simulation")]
    for a in ax:
        a.set_xlabel("t [s]")
        a.grid(alpha=0.3)
    fig.legend(handles=ax[0].get_legend_handles_labels()[0] + styles, fontsize=9, loc="upper center", ncol=3,
               frameon=False)
    plt.tight_layout(rect=(0, 0, 1, 0.84))       # the legend above the panels, off the curves
    return fig
