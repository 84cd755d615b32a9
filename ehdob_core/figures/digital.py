"""Figures of the going-digital chapter (``notebooks/06-going-digital``), Figs. 7.1-7.5.

Every function draws what the chapter computed (spectral radii, RMS errors,
digital runs, chattering measures) and returns the
:class:`matplotlib.figure.Figure`; colours and labels of the schemes come from
the registry (:mod:`ehdob_core.plotting`).
"""
from __future__ import annotations

import numpy as np
import matplotlib.pyplot as plt

from .. import plotting

__all__ = ["spectral_radius_vs_Ts", "dob_held_vs_emulation", "critical_runs", "sampled_relay",
           "sigma_discretisation"]


def spectral_radius_vs_Ts(Ts_grid, rho, Tc):
    """Fig. 7.1: spectral radius ρ of the sampled loop against the sample time, log-log.

    Parameters
    ----------
    Ts_grid : array_like
        Sample times, s (drawn in ms).
    rho : dict
        Scheme name -> spectral radii at ``Ts_grid`` (zero-order hold, switch
        and friction sign frozen).
    Tc : dict
        Scheme name -> critical sample time, s (dotted vertical lines).

    The GSMC curve is dashed with open circles and drawn on top, because it
    coincides with DOB+GSMC.
    """
    Ts_ms = np.asarray(Ts_grid) * 1e3
    fig, ax = plt.subplots(figsize=(8, 3.8), layout="tight")
    for s, rho_s in rho.items():
        gs = s == "gsmc"                       # dashed, hollow markers, on top: it coincides with DOB+GSMC
        ax.loglog(Ts_ms, rho_s, marker="o", ms=7 if gs else 3, mfc="none" if gs else None,
                  color=plotting.color(s), label=plotting.label(s), ls="--" if gs else "-", zorder=3 if gs else 2)
        ax.axvline(Tc[s] * 1e3, color=plotting.color(s), lw=1.8, ls=":")
    ax.axhline(1.0, color="k", lw=0.8)
    ax.set_xlabel("sample time $T_s$ [ms]")
    ax.set_ylabel(r"spectral radius $\rho$ of the sampled loop")
    ax.set_title("Stable below the line $\\rho = 1$; dotted: the critical sample times")
    ax.grid(alpha=0.3, which="both"); ax.legend(fontsize="small")
    return fig


def dob_held_vs_emulation(Ts, held, emul, rms_cont, scheme: str = "pid+dob"):
    """Fig. 7.2: RMS error (1-2 s) of a digital PID+DOB against the sample time.

    Parameters
    ----------
    Ts : array_like
        Sample times, s (drawn in ms, logarithmic axis).
    held, emul : array_like
        RMS errors, deg, with the DOB fed with the applied (held) command and as
        an emulation of the continuous controller.
    rms_cont : float
        The continuous-time loop's RMS error, deg (dotted line).
    scheme : str
        Scheme whose registry colour the held-command curve takes.
    """
    x = np.asarray(Ts) * 1e3
    fig, ax = plt.subplots(figsize=(7, 3.4), layout="tight")
    ax.semilogx(x, held, "o-", color=plotting.color(scheme), label="held command (the plant's $v_k$)")
    ax.semilogx(x, emul, "s--", color="0.35", label="emulation of the continuous controller")
    ax.axhline(rms_cont, color="k", ls=":", lw=1, label="continuous time")
    ax.set_xlabel("sample time $T_s$ [ms]"); ax.set_ylabel("RMS error, 1-2 s [deg]")
    ax.set_title("PID+DOB: the digital DOB fed with the applied command, or emulated")
    ax.grid(alpha=0.3, which="both"); ax.legend(fontsize=8)
    return fig


def _critical_gsmc(ax, r_lo, r_hi, t_div, below, above):
    """Top row and bottom right of Fig. 7.3: DOB+GSMC below and above T_c."""
    step = int(round(r_hi.Ts / r_hi.h))
    for r_, lab, col in ((r_lo, f"{below:g} $T_c$", "C0"), (r_hi, f"{above:g} $T_c$", "C3")):
        m = np.isfinite(r_.e)
        ax[0, 0].semilogy(r_.t[m], np.abs(r_.e[m]) + 1e-6, color=col, lw=0.8, label=lab)
        tk, vk = r_.t[::step], r_.v[::step]                       # one value per sample
        mk = np.isfinite(vk) & (tk <= t_div)
        ax[0, 1].semilogy(tk[mk], np.abs(vk[mk]), color=col, lw=0.6, label=lab)
        sl = (r_.t >= 0.004) & (r_.t <= 0.0055)
        ax[1, 1].step((r_.t[sl] - 0.004) * 1e3, r_.v[sl], where="post", color=col, lw=0.9, label=lab)
    ax[0, 0].set_ylabel("|tracking error| [deg]"); ax[0, 0].set_title("DOB+GSMC just below and just above $T_c$")
    ax[0, 1].set_ylabel("$|v_k|$ [V]"); ax[0, 1].set_title("controller output at the samples, until the blow-up")
    ax[1, 1].set_ylabel("$v$ [V]"); ax[1, 1].set_xlabel("time after $t$ = 4 ms [ms]")
    ax[1, 1].set_title("$v$ flips sign every sample; above $T_c$ it grows")


def critical_runs(r_lo, r_hi, t_div, pid_runs, below: float = 0.99, above: float = 1.01):
    """Fig. 7.3: digital loops just below and just above their critical sample time.

    Parameters
    ----------
    r_lo, r_hi : SimResult
        DOB+GSMC sampled at ``below`` and ``above`` times T_c (``r_hi`` blows
        up: NaN after ``t_div``).
    t_div : float
        Time of the blow-up of ``r_hi``, s (the sampled output is drawn until then).
    pid_runs : dict
        Label (with ``Tc`` written as in the chapter) -> PID run; three runs,
        the last (drawn at the back) the one that diverges.
    below, above : float
        The factors of T_c of ``r_lo`` and ``r_hi`` (legend entries).

    Panels: |e| of DOB+GSMC (top left), |v_k| at the samples (top right),
    v over 1.5 ms from t = 4 ms (bottom right), |e| of the PID runs (bottom left).
    """
    fig, ax = plt.subplots(2, 2, figsize=(11, 6.5), layout="tight")
    _critical_gsmc(ax, r_lo, r_hi, t_div, below, above)
    for (lab, r_), col, z in zip(pid_runs.items(), ("C0", "C1", "C3"), (3, 2, 1)):   # the diverging run at the back
        m = np.isfinite(r_.e)
        ax[1, 0].semilogy(r_.t[m], np.abs(r_.e[m]) + 1e-6, lw=0.6, color=col, zorder=z,
                          alpha=0.8 if z == 1 else 1, label=lab.replace("Tc", "$T_c$"))
    ax[1, 0].set_ylabel("|tracking error| [deg]"); ax[1, 0].set_title("PID near its $T_c$ (30-s runs)")
    for a in ax.ravel():
        a.grid(alpha=0.3)
    for a in (ax[0, 0], ax[0, 1]):
        a.legend(fontsize="small")
    ax[1, 0].set_ylim(1e-11, 1e6); ax[1, 0].legend(fontsize="small", loc="lower right")   # below the traces
    ax[1, 1].legend(fontsize="small", loc="upper left", bbox_to_anchor=(1.01, 1.0))   # outside: v fills the panel
    for a in (ax[0, 0], ax[0, 1], ax[1, 0]):
        a.set_xlabel("t [s]")
    return fig


def sampled_relay(Ts, rate, tv, amp, cont, Tc, traces):
    """Fig. 7.4: DOB+GSMC with a sampled relay against the sample time.

    Parameters
    ----------
    Ts : array_like
        Sample times, s (drawn in µs).
    rate, tv, amp : array_like
        Switching rate (1/s), total variation of v (V) and ripple of v (RMS,
        V) over the second second at each ``Ts``.
    cont : sequence of 3 floats
        The same three measures of the continuous-time run (dotted lines).
    Tc : float
        Critical sample time, s (dashed vertical line).
    traces : dict
        Sample time (s) -> digital run, drawn as v over the 3 ms after t = 1.2 s
        (bottom right), in the colours C0, C1, C3.
    """
    Ts = np.asarray(Ts)
    fig, ax = plt.subplots(2, 2, figsize=(11, 7.5), layout="tight")
    ax = ax.ravel()
    x = Ts * 1e6
    ax[0].loglog(x, rate, "o-"); ax[0].loglog(x, 1 / Ts, "k--", lw=0.8, label="$1/T_s$ (one per sample)")
    ax[0].set_ylabel("switching rate [1/s]")
    ax[1].loglog(x, tv, "o-"); ax[1].set_ylabel("total variation of $v$ (1-2 s) [V]")
    ax[2].semilogx(x, amp, "o-"); ax[2].set_ylabel("ripple of $v$ (RMS) [V]")
    for a, c_ in zip(ax[:3], cont):
        a.axhline(c_, color="0.5", ls=":", lw=1, label="continuous-time run")
    for a in ax[:3]:
        a.axvline(Tc * 1e6, color="C3", lw=0.8, ls="--")
        a.set_xlabel("$T_s$ [µs]"); a.grid(alpha=0.3, which="both"); a.legend(fontsize="small")
    for (T_, r), col in zip(traces.items(), ("C0", "C1", "C3")):
        m = (r.t >= 1.2) & (r.t <= 1.203)
        ax[3].step((r.t[m] - 1.2) * 1e3, r.v[m], where="post", color=col, lw=0.8, label=f"$T_s$ = {T_ * 1e6:.0f} µs")
    ax[3].set_xlabel("time after $t$ = 1.2 s [ms]"); ax[3].set_ylabel("$v$ [V]"); ax[3].grid(alpha=0.3)
    ax[3].legend(fontsize="small", ncol=3, loc="lower center", bbox_to_anchor=(0.5, 1.0))   # above the panel
    fig.suptitle("DOB+GSMC with a sampled relay; dashed vertical line: $T_c$")
    return fig


def sigma_discretisation(Ts, dy, tv_ratio):
    """Fig. 7.5: forward Euler against the trapezoid for the integral σ of Eq. (9).

    Parameters
    ----------
    Ts : array_like
        Sample times, s (drawn in µs).
    dy : array_like
        Largest difference of the two position trajectories, deg (left,
        log-log, with a slope-1 guide through the first point).
    tv_ratio : array_like
        Total variation of v with the trapezoid over that with Euler (right).
    """
    Ts = np.asarray(Ts)
    dy = np.asarray(dy)
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.4), layout="tight")
    ax[0].loglog(Ts * 1e6, dy, "o-", label="simulated")
    ax[0].loglog(Ts * 1e6, dy[0] * Ts / Ts[0], "k--", lw=0.8, label="slope 1")
    ax[0].set_ylabel(r"max $|y_\mathrm{Euler} - y_\mathrm{trap}|$ [deg]"); ax[0].legend(fontsize="small")
    ax[1].semilogx(Ts * 1e6, tv_ratio, "o-")
    ax[1].set_ylabel("TV(trapezoid) / TV(Euler)")
    for a in ax:
        a.set_xlabel("$T_s$ [µs]"); a.grid(alpha=0.3, which="both")
    fig.suptitle("Discretising σ in DOB+GSMC (rest of the controller: ZOH)")
    return fig
