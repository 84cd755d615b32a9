"""Plotting helpers shared by the figures, the dashboard, the frames and the chapters.

Colours, line styles and labels come from the scheme registry
(:mod:`ehdob_core.schemes`), so a scheme looks the same in every figure;
:func:`decimate_minmax` is the one decimator (it keeps every bucket's extremes,
so a chattering relay is drawn as the band it is); :func:`nice_limits` rounds
axis limits to ticks.
"""
from __future__ import annotations

import math
from collections import OrderedDict

import numpy as np
from matplotlib.ticker import MaxNLocator

from . import schemes

__all__ = ["SCHEME_LABELS", "SCHEME_COLORS", "ACTUATOR_COLOR", "label", "color", "style", "decimate_minmax",
           "nice_limits", "TextStamps", "TextPixels"]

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


class TextStamps:
    """Pixels of texts that never change, rasterised once and stamped onto every later full draw.

    A live figure blits its lines onto a cached background; when an axis
    limit changes, the background must be drawn again, and most of a full
    matplotlib draw is spent laying out and rasterising the glyphs of texts
    that did not change at all (titles, legends: 60-70 % of a full draw of the
    chapters' explorers, measured).  ``TextStamps`` keeps the pixels of such
    texts: :meth:`full_draw` draws the canvas with them hidden and copies the
    kept pixels back, so a new background costs the ticks and the grid only.

    The texts must not move, and what lies behind them must not change with
    the axis limits (the figure's background above the axes, an opaque
    legend frame); the first :meth:`full_draw` keeps their pixels.  ``key``
    names a variant of the static texts (e.g. which schemes a legend lists):
    each key keeps its own pixels.  One guard: should a tick label of the new
    limits reach into a kept text (a long label next to an axis label), that
    draw is done again the plain way, so the picture is never wrong.

    Parameters
    ----------
    canvas : FigureCanvasAgg
        The figure's canvas.
    """

    def __init__(self, canvas):
        self.canvas = canvas
        #: (key, canvas size) -> ({id(artist): (box, pixels) or None}, tick labels inside the boxes then)
        self._kept: dict = {}

    def full_draw(self, artists, key=None) -> None:
        """``canvas.draw()``; ``artists`` drawn from their kept pixels after the first time (per ``key``)."""
        artists = [a for a in artists if a is not None and a.get_visible()]
        size = self.canvas.get_width_height(physical=True)
        kept = self._kept.get((key, size))
        if kept is None or set(kept[0]) != {id(a) for a in artists}:
            self.canvas.draw()
            renderer = self.canvas.get_renderer()
            fig_box = self.canvas.figure.bbox
            regions = {}
            for a in artists:
                box = a.get_window_extent(renderer).padded(1)      # the glyphs' antialiased edge
                box = type(box).intersection(box, fig_box)
                regions[id(a)] = None if box is None else (box, self.canvas.copy_from_bbox(box))
            # tick labels already inside a kept box (kept with it): harmless while they stay as they are
            self._kept[(key, size)] = (regions, self._tick_labels_in(regions))
            return
        regions, touching = kept
        for a in artists:
            a.set_visible(False)
        try:
            self.canvas.draw()
        finally:
            for a in artists:
                a.set_visible(True)
        if not self._tick_labels_in(regions) <= touching:
            self.canvas.draw()                   # a new tick label under a kept text: draw everything
            return
        for kept_text in regions.values():
            if kept_text is not None:
                self.canvas.restore_region(kept_text[1])

    def _tick_labels_in(self, regions) -> set:
        """(text, rounded extent) of every drawn tick label that overlaps a kept text's box (display pixels)."""
        boxes = [r[0] for r in regions.values() if r is not None]
        renderer = self.canvas.get_renderer()
        px_per_pt = self.canvas.figure.dpi / 72
        found = set()
        for ax in self.canvas.figure.axes:
            for lab in (*ax.get_xticklabels(), *ax.get_yticklabels()):
                if not (lab.get_visible() and lab.get_text()):
                    continue
                # a cheap bound first (no layout): no glyph is wider than 1.2 em or reaches 2 em from the anchor
                em = lab.get_fontsize() * px_per_pt
                x, y = lab.get_transform().transform(lab.get_position())
                r = max(1.2 * em * len(lab.get_text()), 2 * em) + 2
                if not any(b.x0 - r < x < b.x1 + r and b.y0 - r < y < b.y1 + r for b in boxes):
                    continue
                e = lab.get_window_extent(renderer)
                if any(e.overlaps(b) for b in boxes):
                    found.add((lab.get_text(), tuple(np.round(e.bounds, 3))))
        return found

    def restore(self, artist, key=None) -> bool:
        """Copy back the kept pixels of one ``artist`` (kept by a :meth:`full_draw` with ``key``).

        For a partial redraw that erased the area of a kept text: the caller
        draws the rest with the artist hidden, then stamps it.  False (nothing
        done) when no pixels of it are kept.
        """
        kept = self._kept.get((key, self.canvas.get_width_height(physical=True)))
        found = kept[0].get(id(artist)) if kept is not None else None
        if found is None:
            return False
        self.canvas.restore_region(found[1])
        return True

    def clear(self) -> None:
        """Forget the kept pixels (after the figure's layout, size or static texts changed)."""
        self._kept.clear()


class TextPixels:
    """Texts drawn onto a blitted background, their pixels reused while the text and what lies behind are the same.

    A live figure restores its cached background and draws its lines and
    status texts on it at every update.  A text's glyphs cost about 0.15 ms
    each to lay out and rasterise (the dashboard's amber actuator warning,
    three lines of 50 characters: 15-25 ms of a 100 ms update, measured);
    :meth:`draw` keeps, per text, string and position, the pixels behind it
    and the pixels with it drawn.  When the pixels behind are the same again
    (compared exactly), the kept result is copied back: the very pixels the
    renderer would draw, so the picture is never different.  Otherwise the
    text is drawn and kept anew.

    Parameters
    ----------
    canvas : FigureCanvasAgg
        The figure's canvas.
    size : int
        How many texts' pixels are kept (least recently used dropped first).
    """

    def __init__(self, canvas, size: int = 32):
        self.canvas = canvas
        self.size = int(size)
        self._kept: OrderedDict = OrderedDict()
        self.hits = self.misses = 0

    def draw(self, artist) -> None:
        """Draw the text ``artist`` on the canvas as it is now (from kept pixels when they apply)."""
        canvas = self.canvas
        fig = canvas.figure
        box = artist.get_window_extent(canvas.get_renderer()).padded(2)     # the glyphs' antialiased edge
        w, h = canvas.get_width_height(physical=True)
        x0, y0 = max(0, math.floor(box.x0)), max(0, math.floor(box.y0))
        x1, y1 = min(w, math.ceil(box.x1)), min(h, math.ceil(box.y1))
        if x1 <= x0 or y1 <= y0:
            return
        key = (id(artist), artist.get_text(), (x0, y0, x1, y1), (w, h), str(artist.get_color()),
               artist.get_fontsize(), artist.get_rotation())
        pixels = np.asarray(canvas.buffer_rgba())[h - y1:h - y0, x0:x1]      # rows from the top
        kept = self._kept.get(key)
        if kept is not None and np.array_equal(kept[0], pixels):
            pixels[...] = kept[1]
            self._kept.move_to_end(key)
            self.hits += 1
            return
        behind = pixels.copy()
        fig.draw_artist(artist)
        self._kept[key] = (behind, pixels.copy())
        self._kept.move_to_end(key)
        while len(self._kept) > self.size:
            self._kept.popitem(last=False)
        self.misses += 1

    def clear(self) -> None:
        """Forget every kept text."""
        self._kept.clear()
