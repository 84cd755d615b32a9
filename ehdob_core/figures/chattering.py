"""Figures of the chattering-versus-accuracy chapter (``notebooks/09-chattering-vs-accuracy``), Figs. 10.1-10.3.

The chapter sweeps the boundary-layer width φ of ``sat(s/φ)`` in DOB+GSMC
(Eq. (10) with the relay replaced by the saturation) and measures, over
1-2 s, the RMS tracking error (accuracy) and the total variation of v
(chattering); these functions draw those numbers.

The ``curve`` and ``refs`` arguments are the chapter's: ``curve[name]`` an
array of shape (len(phis), 2) of (RMS error, TV of v) per layer width of
scenario ``name``, ``refs[name]`` a dict ``"sgn"``, ``"eq"``, ``"q = 0"`` ->
(RMS error, TV of v) of the relay, ideal sliding and no switching.
"""
from __future__ import annotations

import numpy as np
import matplotlib.pyplot as plt

__all__ = ["PHI_LABEL", "REFERENCE_STYLE", "phi_sweep", "tradeoff", "digital_layer"]

#: Axis label of the layer width φ (the unit of s is the degree).
PHI_LABEL = "boundary-layer width $\\varphi$ [deg] (the unit of $s$)"
#: Colour and marker of the reference runs: the relay, ideal sliding, no switching.
REFERENCE_STYLE = {"sgn": ("k", "o"), "eq": ("C2", "D"), "q = 0": ("C3", "s")}
#: Layer widths labelled in Fig. 10.2, with their label offsets (points).
_OFFSETS = {1e-4: (-12, 22), 1e-2: (-70, 16), 1.0: (110, 6), 1e2: (45, 16), 1e4: (30, 24)}


def phi_sweep(phis, curve, refs, phi_tau):
    """Fig. 10.1: total variation of v (top) and RMS error relative to the relay's (bottom) against φ.

    Parameters
    ----------
    phis : array_like
        Layer widths φ, deg (logarithmic axis).
    curve, refs : dict
        The sweep of scenarios A (solid, C0) and B (dashed, C1) and their
        reference runs (horizontal lines; see the module's docstring).
    phi_tau : float
        φ_τ = c b_n q τ, deg (dotted vertical line): the layer whose time
        constant equals the DOB's τ.
    """
    fig, ax = plt.subplots(2, 1, figsize=(10, 7.5), sharex=True, layout="tight")
    for name, ls_, col in (("A", "-", "C0"), ("B", "--", "C1")):
        rms_, tv_ = np.asarray(curve[name]).T
        r_sgn = refs[name]["sgn"][0]
        ax[0].loglog(phis, tv_, ls_, marker=".", color=col, label=f"sat, scenario {name}")
        ax[1].semilogx(phis, rms_ / r_sgn, ls_, marker=".", color=col, label=f"sat, scenario {name}")
        for lab, (r_, t_v) in refs[name].items():
            c_ = REFERENCE_STYLE[lab][0]
            ax[0].axhline(t_v, color=c_, ls=ls_, lw=0.7, label=f"{lab} ({name})")
            ax[1].axhline(r_ / r_sgn, color=c_, ls=ls_, lw=0.7)
    for a in ax:
        a.axvline(phi_tau, color="0.5", ls=":", lw=1)
        a.grid(alpha=0.3, which="both")
    ax[1].set_xlabel(PHI_LABEL + "; dotted: $\\varphi_\\tau$")
    ax[0].set_ylabel("total variation of v, 1-2 s [V]"); ax[0].set_title("chattering")
    ax[1].set_ylabel("RMS error / RMS error with sgn"); ax[1].set_title("accuracy (1-2 s)")
    for a in ax:  # legends right of the axes, clear of the reference lines
        a.legend(fontsize=9.5, loc="upper left", bbox_to_anchor=(1.01, 1.0))
    return fig


def tradeoff(phis, curve, refs):
    """Fig. 10.2: RMS error against total variation of v (1-2 s), scenario A (top) and B (bottom).

    Parameters
    ----------
    phis : array_like
        Layer widths φ, deg; the widths nearest 10⁻⁴, 10⁻², 1, 10² and 10⁴ are labelled.
    curve, refs : dict
        The sweep and its reference runs (markers), see the module's docstring.
    """
    phis = np.asarray(phis)
    fig, ax = plt.subplots(2, 1, figsize=(9, 8), layout="tight")
    for a, name in zip(ax, ("A", "B")):
        rms_, tv_ = np.asarray(curve[name]).T
        a.semilogx(tv_, rms_, "-", marker=".", color="C0", label="sat($s/\\varphi$)")
        for f, off in _OFFSETS.items():
            i = int(np.argmin(np.abs(np.log10(phis / f))))
            a.annotate(f"$\\varphi = 10^{{{np.log10(phis[i]):.0f}}}$", (tv_[i], rms_[i]), fontsize=8, xytext=off,
                       textcoords="offset points", arrowprops=dict(arrowstyle="-", lw=0.6, color="0.4"))
        for lab, (r_, t_v) in refs[name].items():
            c_, m_ = REFERENCE_STYLE[lab]
            a.plot(t_v, r_, m_, color=c_, ms=8, mfc="none", mew=1.5, label=lab)
        a.set_xlabel("total variation of v, 1-2 s [V] (chattering)"); a.set_ylabel("RMS tracking error, 1-2 s [deg]")
        a.set_title(f"trade-off, scenario {name}"); a.grid(alpha=0.3, which="both"); a.legend(fontsize=7)
    return fig


def digital_layer(dig, phis, curve):
    """Fig. 10.3: total variation of v (1-2 s) against φ for a digital DOB+GSMC, one panel per scenario.

    Parameters
    ----------
    dig : dict
        Scenario name -> dict with ``Ts`` (s), ``grid`` (layer widths, deg),
        ``vals`` (array (len(grid), 2) of RMS error and TV of v), ``sgn``
        ((RMS, TV) of the digital relay, black line) and ``phi_c`` (the
        critical layer width from the spectral radius inside the layer, deg;
        dashed line).
    phis, curve : array_like, dict
        The continuous-time sweep (grey), as in :func:`phi_sweep`.
    """
    fig, ax = plt.subplots(2, 1, figsize=(9, 7.5), layout="tight")
    for a, name in zip(ax, dig):
        d = dig[name]
        a.loglog(d["grid"], d["vals"][:, 1], "o-", ms=3, label=f"sat, digital, $T_s$ = {d['Ts'] * 1e3:g} ms")
        a.loglog(phis, np.asarray(curve[name])[:, 1], "-", color="0.6", lw=1, label="sat, continuous time")
        a.axhline(d["sgn"][1], color="k", lw=0.8, label="sgn, digital")
        a.axvline(d["phi_c"], color="C3", ls="--", lw=0.8, label="critical layer $\\varphi_c$")
        a.set_xlabel(PHI_LABEL); a.set_ylabel("total variation of v, 1-2 s [V]")
        a.set_title(f"scenario {name}"); a.grid(alpha=0.3, which="both"); a.legend(fontsize=7)
    return fig
