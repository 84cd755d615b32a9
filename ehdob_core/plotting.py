"""Plotting helpers shared by the figures, the dashboard, the frames and the chapters.

Colours, line styles and labels come from the scheme registry
(:mod:`ehdob_core.schemes`), so a scheme looks the same in every figure;
:func:`decimate_minmax` is the one decimator (it keeps every bucket's extremes,
so a chattering relay is drawn as the band it is); :func:`nice_limits` rounds
axis limits to ticks.
"""
from __future__ import annotations

import math

import numpy as np
from matplotlib.ticker import MaxNLocator

from . import schemes

__all__ = ["SCHEME_LABELS", "SCHEME_COLORS", "ACTUATOR_COLOR", "label", "color", "style", "decimate_minmax",
           "nice_limits"]

#: Printed name of every scheme (from the registry).
SCHEME_LABELS: dict[str, str] = {name: s.label for name, s in schemes.REGISTRY.items()}
#: Colour of every scheme (from the registry: Okabe-Ito).
SCHEME_COLORS: dict[str, str] = {name: s.color for name, s in schemes.REGISTRY.items()}
label = schemes.label
style = schemes.style
#: Amber of the actuator range ±v_max and of its warnings in the dashboard and the frames
#: (5:1 against white, so it reads as text too).
ACTUATOR_COLOR = "#b45309"


def color(name: str) -> str:
    """The colour of a scheme in every figure of the book."""
    return schemes.get(name).color


def decimate_minmax(t, x, max_points: int = 2000):
    """Reduce a trace to ≤ ``max_points`` points, keeping each bucket's min and max.

    Plain striding would alias a chattering relay into a smooth-looking curve;
    keeping the extremes of every bucket draws the chattering band as it is.
    Returns ``(t, x)`` (the inputs themselves when already short enough).
    """
    t = np.asarray(t)
    x = np.asarray(x)
    n = x.size
    if n <= max_points:
        return t, x
    nb = max(1, max_points // 2)
    size = int(math.ceil(n / nb))
    nb = int(math.ceil(n / size))
    pad = nb * size - n
    xp = np.concatenate([x, np.full(pad, x[-1])]).reshape(nb, size)
    tp = np.concatenate([t, np.full(pad, t[-1])]).reshape(nb, size)
    imin, imax = xp.argmin(axis=1), xp.argmax(axis=1)
    first = np.minimum(imin, imax)
    second = np.maximum(imin, imax)
    rows = np.arange(nb)
    td = np.empty(2 * nb)
    xd = np.empty(2 * nb)
    td[0::2], td[1::2] = tp[rows, first], tp[rows, second]
    xd[0::2], xd[1::2] = xp[rows, first], xp[rows, second]
    return td, xd


def nice_limits(arrays, nbins: int = 5, margin: float = 0.02) -> tuple[float, float]:
    """Round y-limits enclosing every array (tick-aligned, as matplotlib's ``round_numbers``)."""
    finite = [np.asarray(a)[np.isfinite(a)] for a in arrays if np.size(a)]
    finite = [a for a in finite if a.size]
    if not finite:
        return -1.0, 1.0
    lo = float(min(a.min() for a in finite))
    hi = float(max(a.max() for a in finite))
    span = hi - lo
    if span <= 1e-12 * max(1.0, abs(lo), abs(hi)):
        pad = max(abs(lo) * 0.1, 1e-3)
        lo, hi = lo - pad, hi + pad
    else:
        lo, hi = lo - margin * span, hi + margin * span
    ticks = MaxNLocator(nbins=nbins).tick_values(lo, hi)
    return float(min(ticks[0], lo)), float(max(ticks[-1], hi))
