"""Figures of Chapter 1, the plant and its loads (``notebooks/01-plant-and-loads``).

Each function draws what the chapter computed (frequency responses, step
responses, the model error, the load torques of Eq. (2)) and returns the
figure; ``C0``, ``C1``, ... are the colours of the book's cycle
(:data:`ehdob_core.chapter.BOOK_RC`, the scheme registry's colours).
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

from ..params import PAPER, PaperParams

__all__ = ["bode_actual_nominal", "step_responses", "model_error", "load_torques"]


def bode_actual_nominal(omega, fr_p, fr_n, params: PaperParams = PAPER):
    """Fig. 1.1: Bode plot of Eq. (1) for the actual plant G_p and the nominal model G_n of Eq. (6).

    Parameters
    ----------
    omega : array_like
        Frequencies, rad/s.
    fr_p, fr_n : control.FrequencyResponseData
        ``control.frequency_response`` of G_p and G_n on ``omega``
        (``.magnitude`` in deg/V, ``.phase`` in rad).
    params : PaperParams
        Supplies ω_h and ω_hn, drawn as vertical lines.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels sharing ω: magnitude (dB) and unwrapped phase (deg).
    """
    fig, ax = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True, layout="tight")
    for fr, lab, ls in ((fr_p, r"$G_p$ (actual)", "-"), (fr_n, r"$G_n$ (nominal)", "--")):
        ax[0].semilogx(omega, 20 * np.log10(fr.magnitude), ls, label=lab)
        ax[1].semilogx(omega, np.degrees(np.unwrap(fr.phase)), ls, label=lab)
    for a in ax:
        a.axvline(params.omega_h, color="C0", lw=0.7, alpha=0.6)
        a.axvline(params.omega_hn, color="C1", lw=0.7, alpha=0.6)
        a.grid(True, which="both", alpha=0.3)
    ax[0].set_ylabel("magnitude [dB, deg/V]")
    ax[1].set_ylabel("phase [deg]")
    ax[1].set_xlabel(r"$\omega$ [rad/s]")
    ax[0].legend()
    return fig


def step_responses(t, y_p, y_n, ydot_p, ydot_n):
    """Fig. 1.2: unit-step responses of G_p and G_n, angle (the integrator of Eq. (1)) and speed.

    Parameters
    ----------
    t : array_like
        Time, s.
    y_p, y_n : array_like
        Angle responses of G_p and G_n to u = 1 V, deg.
    ydot_p, ydot_n : array_like
        Speed responses (s·G_p, s·G_n: :func:`ehdob_core.plant.velocity_tf`), deg/s.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels: angle (left) and speed (right).
    """
    fig, ax = plt.subplots(1, 2, figsize=(9, 3.5), layout="tight")
    ax[0].plot(t, y_p, label=r"$G_p$")
    ax[0].plot(t, y_n, "--", label=r"$G_n$")
    ax[0].set_ylabel("angle $y$ [deg] for $u$ = 1 V")
    ax[1].plot(t, ydot_p, label=r"$G_p$")
    ax[1].plot(t, ydot_n, "--", label=r"$G_n$")
    ax[1].set_ylabel(r"speed $\dot y$ [deg/s] for $u$ = 1 V")
    for a in ax:
        a.set_xlabel("t [s]")
        a.grid(alpha=0.3)
        a.legend()
    return fig


def model_error(omega, delta, w_peak: float, delta_peak: float, params: PaperParams = PAPER):
    """Fig. 1.3: magnitude of the multiplicative model error Δ = G_p/G_n − 1, with its peak marked.

    Parameters
    ----------
    omega : array_like
        Frequencies, rad/s.
    delta : array_like
        Δ(jω) on ``omega`` (complex or its magnitude, 1;
        :func:`ehdob_core.plant.model_error`).
    w_peak, delta_peak : float
        Where |Δ| peaks (rad/s) and its peak value (1).
    params : PaperParams
        Supplies ω_h and ω_hn, drawn as dotted vertical lines.

    Returns
    -------
    matplotlib.figure.Figure
        One log-x panel of |Δ(jω)|.
    """
    fig, ax = plt.subplots(figsize=(7, 3.2), layout="tight")
    ax.semilogx(omega, np.abs(delta))
    ax.axvline(params.omega_h, color="C0", lw=0.7, ls=":", label=r"$\omega_h$")
    ax.axvline(params.omega_hn, color="C1", lw=0.7, ls=":", label=r"$\omega_{hn}$")
    ax.plot(w_peak, delta_peak, "o", color="C3", label="peak")
    ax.set_xlabel(r"$\omega$ [rad/s]")
    ax.set_ylabel(r"$|\Delta(j\omega)|$ [1]")
    ax.set_title(r"Multiplicative model error $\Delta = G_p/G_n - 1$")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    return fig


def load_torques(t, yd, yd1, torques: dict, u_ff, params: PaperParams = PAPER):
    """Fig. 1.4: the load torques of Eq. (2) along one period of the reference.

    Parameters
    ----------
    t : array_like
        Time, s.
    yd, yd1 : array_like
        The reference y_d (deg) and its speed (deg/s).
    torques : dict
        :func:`ehdob_core.plant.load_torques` along the reference: ``T_J``,
        ``T_f``, ``T_d``, ``T_p`` in N·m.
    u_ff : array_like
        The nominal feed-forward of Eq. (10), V (drawn scaled by K_t).
    params : PaperParams
        Supplies K_t and the reference frequency f (the speed is drawn over 2πf).

    Returns
    -------
    matplotlib.figure.Figure
        Three panels: the reference; T_f and K_t u_ff (N·m); T_J, T_d, T_p (mN·m).
    """
    Wr = 2 * np.pi * params.frequency
    fig, ax = plt.subplots(3, 1, figsize=(9, 7), sharex=True, layout="tight")
    ax[0].plot(t, yd, label=r"$y_d$ [deg]")
    ax[0].plot(t, yd1 / Wr, "--", label=r"$\dot y_d/(2\pi f)$ [deg]")
    ax[0].set_ylabel("reference")
    ax[1].plot(t, torques["T_f"], color="C3", label=r"$T_f$")
    ax[1].plot(t, u_ff * params.K_t, color="k", lw=0.8, ls=":", label=r"$K_t\,u_{ff}$ (control needed)")
    ax[1].set_ylabel("torque [N·m]")
    for key, col in (("T_J", "C0"), ("T_d", "C1"), ("T_p", "C2")):
        ax[2].plot(t, 1e3 * torques[key], color=col, label=f"${key[0]}_{key[2]}$")
    ax[2].set_ylabel("torque [mN·m]")
    ax[2].set_xlabel("t [s]")
    for a in ax:
        a.legend(loc="center left", bbox_to_anchor=(1.01, 0.5))
        a.grid(alpha=0.3)
    return fig
