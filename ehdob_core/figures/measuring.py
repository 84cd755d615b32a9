"""Figures of the measuring-the-state chapter (``notebooks/10-measuring-the-state``), Figs. 11.1-11.7.

The controllers of the paper need the state (y, ẏ, ÿ); the chapter estimates
it with a state-variable filter (``measurement="differentiator"``, bandwidth
ω_f) or a Luenberger observer and measures what that costs.  Every estimator
has one style in every figure (:data:`ESTIMATOR_STYLE`); the schemes keep
the registry's colours (:mod:`ehdob_core.plotting`).
"""
from __future__ import annotations

import numpy as np
import matplotlib.pyplot as plt

from .. import plotting

__all__ = ["ESTIMATOR_STYLE", "line_style", "svf_response", "estimator_errors", "stability_scan", "ringing",
           "noise_sweep", "bandwidth", "dhat_noise"]

#: One style (colour, line style, marker) per estimator of the chapter, in every figure (Okabe-Ito colours).
ESTIMATOR_STYLE = {"exact": dict(color="k", ls="-", marker="o"),
                   "differentiator 3000 rad/s": dict(color="#E69F00", ls="--", marker="s"),
                   "differentiator 10000 rad/s": dict(color="#CC79A7", ls="--", marker="v"),
                   "differentiator 30000 rad/s": dict(color="#D55E00", ls="-.", marker="^"),
                   "observer (default poles)": dict(color="#0072B2", ls="-", marker="D"),
                   "observer (10x faster)": dict(color="#009E73", ls=":", marker="x")}


def line_style(name: str) -> dict:
    """The style of estimator ``name`` for a time plot: :data:`ESTIMATOR_STYLE` without the marker."""
    if name not in ESTIMATOR_STYLE:
        raise ValueError(f"name must be one of the estimators {list(ESTIMATOR_STYLE)}, got {name!r}")
    return {k: v for k, v in ESTIMATOR_STYLE[name].items() if k != "marker"}


def svf_response(w, H, wc_pid, wc_gsmc, omega_f):
    """Fig. 11.1: gain and phase of the state-variable filter's estimates relative to the exact derivatives.

    Parameters
    ----------
    w : array_like
        Frequencies, rad/s.
    H : array_like
        Frequency response of the filter, shape (3, 1, len(w)): ŷ, ŷ', ŷ'' per
        unit y; channel i is divided by (jω)^i, so that every curve is F(jω).
    wc_pid, wc_gsmc : float
        Loop crossovers of the PID (dotted) and of DOB+GSMC (dashed), rad/s.
    omega_f : float
        The filter's bandwidth, rad/s (title).
    """
    w = np.asarray(w)
    fig, ax = plt.subplots(1, 2, figsize=(10, 3.6), layout="tight")
    for i, (lbl, col) in enumerate([("$\\hat y/y$", "C0"), ("$\\hat y'/\\dot y$", "C1"), ("$\\hat y''/\\ddot y$", "C2")]):
        ratio = H[i, 0] / (1j * w) ** i                     # estimate over the exact derivative = F(jw)
        ax[0].semilogx(w, 20 * np.log10(np.abs(ratio)), color=col, lw=3 - i, label=lbl)
        ax[1].semilogx(w, np.degrees(np.unwrap(np.angle(ratio))), color=col, lw=3 - i, label=lbl)
    for a, yl in zip(ax, ["gain of estimate / true [dB]", "phase of estimate / true [deg]"]):
        a.axvline(wc_pid, color="k", ls=":", lw=1)
        a.axvline(wc_gsmc, color="k", ls="--", lw=1)
        a.set_xlabel("$\\omega$ [rad/s]"); a.set_ylabel(yl); a.grid(alpha=0.3, which="both")
    ax[1].text(wc_pid * 1.1, -250, "PID\ncrossover", fontsize=8)
    ax[1].text(wc_gsmc * 1.1, -120, "GSMC\ncrossover", fontsize=8)
    ax[0].legend(fontsize=8)
    fig.suptitle(f"State-variable filter, $\\omega_f$ = {omega_f:g} rad/s: every channel is $F(j\\omega)$ times "
                 "the exact derivative")
    return fig


def estimator_errors(runs, names):
    """Fig. 11.2: tracking error over the run with exact and with estimated states, one panel per scheme.

    Parameters
    ----------
    runs : dict
        (scheme, estimator name) -> SimResult.
    names : dict
        Scheme -> the estimator names drawn in its panel (in the styles of
        :func:`line_style`); the panels are titled with the schemes' labels.
    """
    fig, ax = plt.subplots(1, len(names), figsize=(11, 3.8), layout="tight")
    for a, (s, ests) in zip(np.atleast_1d(ax), names.items()):
        for name in ests:
            r = runs[s, name]
            a.plot(r.t, r.e, lw=0.9, label=name, **line_style(name))
        a.set_title(plotting.label(s))
        a.set_xlabel("t [s]"); a.set_ylabel("tracking error $e = y_d - y$ [deg]"); a.grid(alpha=0.3)
        a.legend(fontsize=8)
    return fig


def stability_scan(wf_grid, max_re):
    """Fig. 11.3: largest real part of the closed-loop eigenvalues against the differentiator's bandwidth.

    Parameters
    ----------
    wf_grid : array_like
        Bandwidths ω_f, rad/s (logarithmic axis).
    max_re : dict
        Scheme -> max Re λ (1/s) at ``wf_grid``, switching frozen; drawn in
        the order given, with the line styles ``-``, ``--``, ``-``, ``:`` (so that
        PID+DOB and DOB+GSMC show over PID and GSMC) on a symmetric
        logarithmic axis, linear between ±10⁻³ 1/s.
    """
    fig, ax = plt.subplots(figsize=(8, 4.2), layout="tight")
    for s, ls_, lw_ in zip(max_re, ("-", "--", "-", ":"), (3.0, 1.5, 3.0, 1.8)):
        ax.semilogx(wf_grid, max_re[s], ls=ls_, lw=lw_, color=plotting.color(s), label=plotting.label(s))
    ax.axhline(0, color="k", lw=0.8)
    ax.set_yscale("symlog", linthresh=1e-3)
    ax.set_xlabel("differentiator bandwidth $\\omega_f$ [rad/s]")
    ax.set_ylabel("max Re $\\lambda$ of the closed loop [1/s]")
    ax.set_title("Stability of each loop with a state-variable filter (switching frozen)")
    ax.grid(alpha=0.3, which="both"); ax.legend(fontsize=8)
    return fig


def ringing(ring, exact, spans=(("pid+dob", (1.00, 1.25)), ("dob+gsmc", (1.000, 1.010)))):
    """Fig. 11.4: controller output v with a differentiator just above its limit, against exact states.

    Parameters
    ----------
    ring, exact : dict
        Scheme -> SimResult with the differentiator at 1.02 ω_f* (red) and
        with exact states (black).
    spans : sequence of (scheme, (t0, t1))
        The panels, left to right, and their time windows, s.
    """
    fig, ax = plt.subplots(1, len(spans), figsize=(11, 3.6), layout="tight")
    for a, (s, span) in zip(np.atleast_1d(ax), spans):
        r, m = ring[s], (ring[s].t >= span[0]) & (ring[s].t <= span[1])
        a.plot(r.t[m], r.v[m], color="C3", lw=0.8, label="$\\omega_f$ = 1.02 $\\omega_f^*$")
        a.plot(exact[s].t[m], exact[s].v[m], color="k", lw=1.2, label="exact states")
        a.set_title(plotting.label(s)); a.set_xlabel("t [s]"); a.set_ylabel("controller output $v$ [V]")
        a.grid(alpha=0.3)
    fig.legend(*np.atleast_1d(ax)[0].get_legend_handles_labels(), loc="upper center", ncol=2,
               bbox_to_anchor=(0.5, 0.0))
    return fig


def noise_sweep(sigmas, res, window=(1.0, 2.0)):
    """Fig. 11.5: position noise of std σ_n with several estimators.

    Parameters
    ----------
    sigmas : array_like
        Noise standard deviations σ_n, deg.
    res : dict
        (scheme, estimator name) -> dict with ``tv`` and ``vn`` (arrays over
        ``sigmas``: total variation of v, std of the noise part of v) and
        ``clean`` (the run without noise).  PID+DOB's TV goes left (dotted:
        its clean TV over ``window``), every other scheme's ``vn`` right.
    window : (float, float)
        The window of the clean total variation, s.
    """
    fig, ax = plt.subplots(1, 2, figsize=(11, 4), layout="tight")
    for (s, name), d in res.items():
        a = ax[0] if s == "pid+dob" else ax[1]
        a.loglog(sigmas, d["tv"] if s == "pid+dob" else d["vn"], ms=4, label=name, **ESTIMATOR_STYLE[name])
        if s == "pid+dob":
            a.axhline(d["clean"].total_variation(*window), color=ESTIMATOR_STYLE[name]["color"], lw=0.6, ls=":")
    ax[0].set_ylabel("TV($v$) over 1-2 s [V]"); ax[0].set_title("PID+DOB: total variation of $v$ (dotted: no noise)")
    ax[1].set_ylabel("std of the noise part of $v$ [V]"); ax[1].set_title("DOB+GSMC: noise carried into $v$")
    for a in ax:
        a.set_xlabel("position noise std $\\sigma_n$ [deg]"); a.grid(alpha=0.3, which="both"); a.legend(fontsize=7)
    return fig


def bandwidth(facs, bw, alphas, ob, sigma, wf_star, tv_exact, rms_exact):
    """Fig. 11.6: estimator bandwidth against smoothness.

    Parameters
    ----------
    facs : array_like
        ω_f / ω_f* of PID+DOB's differentiator (left).
    bw : dict
        Arrays over ``facs``: ``tv_clean``, ``tv_noisy`` (TV of v without and
        with noise, V) and ``rms`` (RMS error, deg; right axis).
    alphas : array_like
        Scale α of DOB+GSMC's observer poles (right).
    ob : dict
        Arrays over ``alphas``: ``vn`` (std of the noise part of v, V) and
        ``rms`` (RMS error, deg; right axis).
    sigma : float
        The noise std σ_n, deg (legend).
    wf_star : float
        PID+DOB's differentiator limit ω_f*, rad/s (title).
    tv_exact, rms_exact : float
        PID+DOB's TV of v and DOB+GSMC's RMS error with exact states, no noise (dotted).
    """
    fig, ax = plt.subplots(1, 2, figsize=(11, 4), layout="tight")
    ax[0].loglog(facs, bw["tv_clean"], "o-", color="C0", label="TV($v$), no noise")
    ax[0].loglog(facs, bw["tv_noisy"], "s-", color="C3", label=f"TV($v$), $\\sigma_n$ = {sigma:g} deg")
    ax[0].axhline(tv_exact, color="k", ls=":", lw=1, label="exact states, no noise")
    ax[0].set_xlabel("$\\omega_f / \\omega_f^*$"); ax[0].set_ylabel("TV($v$) over 1-2 s [V]")
    ax[0].set_title(f"PID+DOB with a differentiator ($\\omega_f^*$ = {wf_star:.0f} rad/s)")
    t0 = ax[0].twinx()
    t0.semilogx(facs, bw["rms"], "^--", color="C2", ms=4, label="RMS error (right)")
    t0.set_ylabel("RMS error over 1-2 s [deg]", color="C2")
    ax[1].loglog(alphas, ob["vn"], "s-", color="C3", label=f"std of noise part of $v$, $\\sigma_n$ = {sigma:g} deg")
    ax[1].set_xlabel("observer pole scale $\\alpha$ (poles $\\alpha\\cdot$default)")
    ax[1].set_ylabel("std of the noise part of $v$ [V]")
    ax[1].set_title("DOB+GSMC with an observer")
    t1 = ax[1].twinx()
    t1.semilogx(alphas, ob["rms"], "^--", color="C2", ms=4, label="RMS error (right)")
    t1.axhline(rms_exact, color="C2", ls=":", lw=1, label="RMS error, exact states")
    t1.set_ylabel("RMS error, 1-2 s [deg]", color="C2")
    for a, t in zip(ax, (t0, t1)):  # one legend per panel, below it, with the right axis' curves
        a.grid(alpha=0.3, which="both")
        a.legend(*(sum(z, []) for z in zip(a.get_legend_handles_labels(), t.get_legend_handles_labels())),
                 loc="upper center", bbox_to_anchor=(0.5, -0.26), ncol=2, fontsize=9.5)
    return fig


def dhat_noise(r_c, r_n, pred_std):
    """Fig. 11.7: PID+DOB's disturbance estimate d̂ (Eq. (3)) around a friction reversal, and its noise.

    Parameters
    ----------
    r_c, r_n : SimResult
        The same run without and with position noise.
    pred_std : float
        Predicted std of the noise part of d̂, V (dashed ± lines).

    Left: d (the loads of Eq. (2), dashed) and d̂ over 1.2-1.35 s without
    noise; right: d̂(noisy) − d̂(clean) over the 20 ms after 1 s.
    """
    fig, ax = plt.subplots(1, 2, figsize=(11, 3.6), layout="tight")
    m = (r_c.t >= 1.2) & (r_c.t <= 1.35)
    ax[0].plot(r_c.t[m], r_c.d[m], color="k", lw=0.8, ls="--", label="$d$ (loads: friction and linear terms)")
    ax[0].plot(r_c.t[m], r_c.d_hat[m], color="C0", lw=1.2, label="$\\hat d$, no noise")
    ax[0].set_ylabel("disturbance $d$, $\\hat d$ [V]")
    ax[0].set_title("PID+DOB, exact states, no noise: a friction reversal")
    m = (r_c.t >= 1.0) & (r_c.t <= 1.02)
    ax[1].plot(1e3 * (r_c.t[m] - 1.0), (r_n.d_hat - r_c.d_hat)[m], color="C3", lw=0.8,
               label="$\\hat d$(noisy) $-$ $\\hat d$(clean)")
    for sgn_ in (1, -1):
        ax[1].axhline(sgn_ * pred_std, color="k", ls="--", lw=1, label="± predicted std" if sgn_ > 0 else None)
    ax[1].set_ylabel("noise part of $\\hat d$ [V]"); ax[1].set_title("the noise that the DOB adds to $\\hat d$ (20 ms)")
    ax[0].set_xlabel("t [s]"); ax[1].set_xlabel("t − 1 s [ms]"); ax[1].xaxis.set_major_locator(plt.MaxNLocator(5))
    for a in ax:
        a.grid(alpha=0.3); a.legend(loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2)
    return fig
