"""Figures of chapter 6, interactive tuning (notebooks/05-interactive-tuning).

The chapter's frames (Fig. 6.1) and dashboard (Fig. 6.3) are drawn by
:mod:`ehdob_core.frames` and :mod:`ehdob_core.widgets`; this module draws its
static figure.
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

__all__ = ["small_gain_vs_tau"]


def small_gain_vs_tau(taus, sg_paper, sg_mis, omega_h: float, omega_h_mis: float, tau_paper: float) -> Figure:
    """Fig. 6.2: the small-gain number ‖QΔ‖∞ of the DOB inner loop against the Q-filter τ (Eq. (7)).

    Parameters
    ----------
    taus : array
        Time constants τ [s] (log axis).
    sg_paper, sg_mis : array
        ‖QΔ‖∞ at each τ for the paper's plant (hydraulic frequency ``omega_h``)
        and for the plant with ``omega_h_mis`` [rad/s]
        (:func:`ehdob_core.dob.tau_robust_range`).
    tau_paper : float
        The paper's τ, marked dashed; the dotted line at 1 is the small-gain bound.
    """
    taus, sg_paper, sg_mis = (np.asarray(x, float) for x in (taus, sg_paper, sg_mis))
    if not (taus.shape == sg_paper.shape == sg_mis.shape) or taus.ndim != 1:
        raise ValueError("taus, sg_paper and sg_mis must be 1-D arrays of one length")
    fig, ax = plt.subplots(figsize=(7, 3.2))
    ax.semilogx(taus, sg_paper, label=f"paper's plant (ω_h = {omega_h:g} rad/s)")
    ax.semilogx(taus, sg_mis, label=f"model error: ω_h = {omega_h_mis:g} rad/s")
    ax.axhline(1.0, color="k", lw=0.8, ls=":")
    ax.axvline(tau_paper, color="0.5", lw=0.8, ls="--", label="paper's τ")
    ax.set_xlabel("Q-filter time constant τ (s)")
    ax.set_ylabel("‖QΔ‖∞ (1)")
    ax.set_title("small-gain test of the DOB inner loop: robust where the curve is below 1")
    ax.legend(fontsize=8)
    ax.grid(True, which="both", alpha=0.3)
    return fig
