"""Figures of Chapter 2, the disturbance observer (``notebooks/02-disturbance-observer``).

Each function draws what the chapter computed with :mod:`ehdob_core.dob`
and returns the figure.  (The chapter's τ explorer, Fig. 2.5, is
:func:`ehdob_core.explorers.dob_tau_explorer`.)
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.lines import Line2D

from .. import diagrams
from ..params import PAPER, PaperParams

__all__ = ["loop_diagram", "friction_spikes", "disturbance_bode", "small_gain_over_tau"]

#: Colours of the three τ of the friction figure (the smallest, the paper's, the largest).
SPIKE_COLORS = ("C0", "C3", "C2")


def loop_diagram():
    """Fig. 2.1: the paper's Fig. 1 rebuilt from its text, the DOB loop of Eqs. (3)-(5) and (19).

    Returns
    -------
    matplotlib.figure.Figure
        A 9 x 4.8 in figure drawn by :func:`ehdob_core.diagrams.dob_block_diagram`.
    """
    fig, ax = plt.subplots(figsize=(9, 4.8))
    diagrams.dob_block_diagram(ax)
    return fig


def friction_spikes(t, spikes: dict, params: PaperParams = PAPER):
    """Fig. 2.2: the residual d̃ = (1 − Q) d of the Coulomb friction for three τ, against t and against t/τ.

    Parameters
    ----------
    t : array_like
        Time, s.
    spikes : dict
        ``{tau: dict(d=..., res=...)}`` on ``t`` (V), three entries
        (:func:`ehdob_core.dob.friction_spikes`); drawn in :data:`SPIKE_COLORS`.
    params : PaperParams
        The switching gain q (grey band |d̃| < q) and the reference
        frequency f (first reversal at 1/(4f)).

    Returns
    -------
    matplotlib.figure.Figure
        Two panels and one legend above them.
    """
    t = np.asarray(t, float)
    t_rev = 0.25 / params.frequency
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6))
    ax[0].plot(t, next(iter(spikes.values()))["d"], "k", lw=0.8, label="$d$ (friction)")
    for (tau_, sp_), col in zip(spikes.items(), SPIKE_COLORS):
        ax[0].plot(t, sp_["res"], color=col, lw=1.1, label=fr"$\tilde d$, $\tau$ = {1e3 * tau_:g} ms")
    for a in ax:
        a.axhspan(-params.q, params.q, color="0.85", zorder=0, label="$|\\tilde d| < q$" if a is ax[1] else None)
        a.set_xlabel("t [s]")
        a.set_ylabel("disturbance [V]")
        a.grid(alpha=0.3)
    ax[0].set_title(r"$\tilde d = (1-Q)\,d$ on the friction square wave")
    first = t < t_rev + 0.5 / params.frequency          # up to the next reversal
    for (tau_, sp_), col in zip(spikes.items(), SPIKE_COLORS):
        ax[1].plot((t[first] - t_rev) / tau_, sp_["res"][first], color=col, lw=1.1, label=fr"$\tau$ = {1e3 * tau_:g} ms")
    ax[1].set_xlim(-1, 12)
    ax[1].set_xlabel(r"$(t - t_{\rm reversal})/\tau$ [1]")
    ax[1].set_title(r"the same spikes against $t/\tau$: one shape")
    h0, l0 = ax[0].get_legend_handles_labels()
    h1, l1 = ax[1].get_legend_handles_labels()
    fig.legend(h0 + h1[:1], l0 + l1[:1], loc="upper center", ncol=5, fontsize=9, frameon=False)   # above: no data under it
    plt.tight_layout(rect=(0, 0, 1, 0.9))
    return fig


def disturbance_bode(omega, gains: dict, G_p_mag, highlight: float | None = None, params: PaperParams = PAPER):
    """Fig. 2.3: |Q|, |1 − Q| of Eq. (7) and |G_DY| of Eq. (5) against the bare plant |G_p|, for several τ.

    Parameters
    ----------
    omega : array_like
        Frequencies, rad/s.
    gains : dict
        ``{tau: dict(Q, one_minus_Q, G_DY)}``, magnitudes on ``omega``
        (:func:`ehdob_core.dob.disturbance_gains`); τ number i is drawn in ``C{i}``.
    G_p_mag : array_like
        |G_p(jω)| on ``omega``, deg/V (the loop without the observer).
    highlight : float, optional
        The τ drawn thick (the paper's).
    params : PaperParams
        The reference frequency f (dotted line at 2πf).

    Returns
    -------
    matplotlib.figure.Figure
        Two log-log panels and one legend above them.
    """
    fig, (a0, a1) = plt.subplots(1, 2, figsize=(11, 4.8))
    w_ref = 2 * np.pi * params.frequency
    a1.loglog(omega, G_p_mag, "k-.", lw=1.2)
    keys = []
    for i, (tau_, g) in enumerate(gains.items()):
        col = f"C{i}"
        lw = 2.2 if (highlight is not None and np.isclose(tau_, highlight)) else 1.2
        a0.loglog(omega, g["Q"], color=col, lw=lw)
        a0.loglog(omega, g["one_minus_Q"], "--", color=col, lw=lw)
        a1.loglog(omega, g["G_DY"], color=col, lw=lw)
        keys.append(Line2D([], [], color=col, lw=lw, label=fr"$\tau$ = {1e3 * tau_:.3g} ms"))
    a0.set_ylim(1e-6, 3)
    a0.set_ylabel("magnitude [1]")
    a1.set_ylim(1e-6, 1e3)
    a1.set_ylabel("magnitude [deg/V]")
    for a in (a0, a1):
        a.axvline(w_ref, color="0.15", lw=1.3, ls=":")
        a.set_xlabel(r"$\omega$ [rad/s]")
        a.grid(True, which="both", alpha=0.25)
    keys += [Line2D([], [], color="0.3", label=r"$|Q|$, $|G_{DY}|$"), Line2D([], [], color="0.3", ls="--", label=r"$|1-Q|$"),
             Line2D([], [], color="k", ls="-.", lw=1.2, label=r"$|G_p|$ (no DOB)"),
             Line2D([], [], color="0.15", lw=1.3, ls=":", label=r"reference $2\pi f$")]
    fig.legend(handles=keys, loc="upper center", ncol=4, frameon=False, bbox_to_anchor=(0.5, 1.0))
    a0.set_title(r"Q-filter $Q$ (solid) and $1-Q$ (dashed)")
    a1.set_title(r"disturbance to output, $|G_{DY}(j\omega)|$")
    plt.tight_layout(rect=(0, 0, 1, 0.86))
    return fig


def small_gain_over_tau(taus, sg, bound: float, slowest, tau_paper: float = PAPER.tau):
    """Fig. 2.4: the small-gain number ‖QΔ‖∞ over τ with its bound, and the slowest inner-loop pole.

    Parameters
    ----------
    taus : array_like
        The grid of τ, s.
    sg : array_like
        ‖QΔ‖∞ on the grid (:func:`ehdob_core.dob.tau_robust_range`), 1.
    bound : float
        ‖Q‖∞‖Δ‖∞, 1.
    slowest : array_like
        Largest real part of the inner loop's poles without the integrator, 1/s.
    tau_paper : float
        The paper's τ, s (dotted line).

    Returns
    -------
    matplotlib.figure.Figure
        Two log-x panels.
    """
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.5), layout="tight")
    ax[0].semilogx(taus, sg, "o-", ms=3, label=r"$\|Q\Delta\|_\infty$")
    ax[0].axhline(1, color="C3", lw=1, label="small-gain limit")
    ax[0].axhline(bound, color="0.4", lw=1, ls="--", label=r"$\|Q\|_\infty\|\Delta\|_\infty$")
    ax[0].axvline(tau_paper, color="0.15", lw=1.3, ls=":", label=r"paper's $\tau$")
    ax[0].set_xlabel(r"$\tau$ [s]")
    ax[0].set_ylabel(r"$\|Q\Delta\|_\infty$ [1]")
    ax[0].set_ylim(0, 1.1)
    ax[0].legend(fontsize=8)
    ax[0].set_title("small-gain test over $\\tau$")
    ax[1].semilogx(taus, slowest, "o-", ms=3, color="C2")
    ax[1].axvline(tau_paper, color="0.15", lw=1.3, ls=":")
    ax[1].set_xlabel(r"$\tau$ [s]")
    ax[1].set_ylabel("max Re(pole) [1/s]")
    ax[1].set_title("slowest inner-loop pole (integrator excluded)")
    for a in ax:
        a.grid(True, which="both", alpha=0.3)
    return fig
