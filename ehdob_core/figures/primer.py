"""Figures of Chapter 3, the sliding-mode primer (``notebooks/02b-sliding-mode-primer``).

Each function draws :class:`~ehdob_core.primer.PrimerResult` runs of the
double integrator that the chapter simulated with
:func:`ehdob_core.primer.simulate` and returns the figure.  (Fig. 3.6, the
boundary-layer slider, is :func:`ehdob_core.primer.boundary_layer_slider`.)
The curves of several runs are told apart by the Okabe-Ito colours below
(no scheme of the registry is involved).
"""
from __future__ import annotations

import matplotlib.pyplot as plt
import numpy as np

__all__ = ["phase_plane", "reaching", "equivalent_control", "invariance", "chattering", "integral_surface"]

#: Five distinct colours (Okabe-Ito) of the phase-plane trajectories.
TRAJECTORY_COLORS = ("#E69F00", "#56B4E9", "#009E73", "#D55E00", "#CC79A7")
#: Colour and line width of the long and the short sample time of Fig. 3.5.
CHATTER_STYLES = (("#E69F00", 2.6), ("#0072B2", 1.0))


def phase_plane(portrait, c: float):
    """Fig. 3.1: relay trajectories in the phase plane with the switching line s = c x₁ + x₂ = 0.

    Parameters
    ----------
    portrait : sequence of PrimerResult
        The runs (:func:`ehdob_core.primer.phase_portrait`), at most five;
        each gets a circle at its start and a square where it reaches the line.
    c : float
        Slope of the switching line.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = plt.subplots(figsize=(6.5, 4.2))
    xs = np.linspace(-3, 3, 2)
    ax.plot(xs, -c * xs, color="k", lw=1.0, ls="--", label=r"switching line $s = c x_1 + x_2 = 0$")
    for r, col in zip(portrait, TRAJECTORY_COLORS):
        line, = ax.plot(r.x1, r.x2, lw=1.4, color=col)
        i = np.searchsorted(r.t, r.t_reach)
        ax.plot(r.x1[0], r.x2[0], "o", color=line.get_color(), ms=5)
        ax.plot(r.x1[i], r.x2[i], "s", color=line.get_color(), ms=5)
    ax.set_xlim(-3, 3)
    ax.set_ylim(-3, 3)
    ax.set_xlabel("position $x_1$")
    ax.set_ylabel("velocity $x_2$")
    ax.set_title("relay control: reaching (curves), then sliding along the line")
    ax.legend(loc="upper right", fontsize=8)
    return fig


def reaching(runs: dict):
    """Fig. 3.2: the reaching phase, s(t) and x₁(t), for constant disturbances.

    Parameters
    ----------
    runs : dict
        ``{d: PrimerResult}`` for constant disturbances d; a dotted line marks
        each reaching time.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels: s (left) and the position (right).
    """
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.2))
    for d, r in runs.items():
        lab = f"d = {d:+g}"
        a1.plot(r.t, r.s, label=lab)
        a2.plot(r.t, r.x1, label=lab)
        a1.axvline(r.t_reach, color=a1.lines[-1].get_color(), lw=0.8, ls=":")
    a1.set_xlabel("t [s]")
    a1.set_ylabel("s")
    a1.set_title("s falls at rate q − d, then stays at 0")
    a2.set_xlabel("t [s]")
    a2.set_ylabel("$x_1$")
    a2.set_title("position")
    a1.legend(fontsize=8)
    return fig


def equivalent_control(r, u_avg, u_eq, window=(3.0, 6.0)):
    """Fig. 3.3: the sampled relay output, its moving average and the equivalent control u_eq = −c x₂ − d.

    Parameters
    ----------
    r : PrimerResult
        A sampled relay run (T_s = 10 ms in the chapter).
    u_avg, u_eq : array_like
        The moving average of ``r.u`` and the equivalent control on ``r.t``.
    window : (float, float)
        The time window drawn, s (open interval).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = plt.subplots(figsize=(8, 3.2))
    sl = (r.t > window[0]) & (r.t < window[1])
    ax.plot(r.t[sl], r.u[sl], lw=0.6, color="0.6", label="relay control u (sampled, Tₛ = 10 ms)")
    ax.plot(r.t[sl], np.asarray(u_avg)[sl], lw=1.6, label="0.2-s moving average of u")
    ax.plot(r.t[sl], np.asarray(u_eq)[sl], lw=1.2, ls="--", color="k", label="equivalent control $u_{eq} = -c x_2 - d$")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("u")
    ax.legend(fontsize=8, loc="upper right")
    ax.set_title("u = −c x₂ − q sgn(s) switches between −c x₂ ± q; its average is $u_{eq}$")
    return fig


def invariance(matched: dict, unmatched, d_u: float, offset: float):
    """Fig. 3.4: the position under matched disturbances (solid) and a constant unmatched one (dashed).

    Parameters
    ----------
    matched : dict
        ``{d: PrimerResult}``, d a number or a callable (labelled ``0.5 sin 2t``).
    unmatched : PrimerResult
        The run with the unmatched disturbance ``d_u``.
    d_u : float
        The unmatched disturbance (legend).
    offset : float
        Where it leaves x₁, d_u/c (dotted line).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, ax = plt.subplots(figsize=(8, 3.2))
    for d, r in matched.items():
        ax.plot(r.t, r.x1, label="matched d = " + ("0.5 sin 2t" if callable(d) else f"{d:g}"))
    ax.plot(unmatched.t, unmatched.x1, ls="--", color="k", label=f"unmatched $d_u$ = {d_u:g}")
    ax.axhline(offset, color="k", lw=0.6, ls=":")
    ax.set_xlabel("t [s]")
    ax.set_ylabel("$x_1$")
    ax.legend(fontsize=8)
    ax.set_title("on the surface a matched disturbance has no effect; an unmatched one shifts the motion")
    return fig


def chattering(runs: dict, window=(5.5, 6.0)):
    """Fig. 3.5: quasi-sliding mode of a sampled relay, s and u for two sample times.

    Parameters
    ----------
    runs : dict
        ``{Ts: PrimerResult}``, two sampled runs, the longer T_s first
        (:data:`CHATTER_STYLES`); T_s > 20 ms is drawn solid in the u panel.
    window : (float, float)
        The time window drawn, s.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels (s, u) and one legend above them.
    """
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.6))
    for (T, r), (col, lw) in zip(runs.items(), CHATTER_STYLES):
        sl = (r.t > window[0]) & (r.t < window[1])
        a1.plot(r.t[sl], r.s[sl], color=col, lw=lw, label=f"Tₛ = {T * 1e3:g} ms")
        a2.step(r.t[sl], r.u[sl], where="post", color=col, lw=lw, ls="-" if T > 0.02 else "--")
    a1.set_xlabel("t [s]")
    a1.set_ylabel("s")
    a1.set_title("s chatters in a band ∝ Tₛ")
    a2.set_xlabel("t [s]")
    a2.set_ylabel("u")
    a2.set_title("u jumps by 2q at every switching")
    fig.legend(*a1.get_legend_handles_labels(), loc="upper center", ncol=2, frameon=False)
    fig.tight_layout(rect=(0, 0, 1, 0.9))
    return fig


def integral_surface(lin, gsm, gsm_big):
    """Fig. 3.7: linear against integral switching function, x₁ and s, and the integral one under |d| > q.

    Parameters
    ----------
    lin : PrimerResult
        The linear surface (reaching, then sliding).
    gsm : PrimerResult
        The integral surface with |d| < q.
    gsm_big : PrimerResult
        The integral surface under a disturbance up to 1.5 q (dashed; d/10 in grey).

    Returns
    -------
    matplotlib.figure.Figure
        Two panels: x₁ (left) and s (right).
    """
    fig, (a1, a2) = plt.subplots(1, 2, figsize=(9, 3.2))
    a1.plot(lin.t, lin.x1, label="linear surface (reaching, then sliding)")
    a1.plot(gsm.t, gsm.x1, label="integral surface, |d| < q")
    a1.plot(gsm_big.t, gsm_big.x1, ls="--", label="integral surface, |d| up to 1.5q")
    a2.plot(lin.t, lin.s)
    a2.plot(gsm.t, gsm.s)
    a2.plot(gsm_big.t, gsm_big.s, ls="--")
    a2.plot(gsm_big.t, gsm_big.d / 10, color="0.6", lw=0.8, label="d/10")
    a1.set_xlabel("t [s]")
    a1.set_ylabel("$x_1$")
    a1.legend(fontsize=7)
    a2.set_xlabel("t [s]")
    a2.set_ylabel("s")
    a2.legend(fontsize=7)
    a2.set_title("s = 0 from the start, until |d| > q")
    return fig
