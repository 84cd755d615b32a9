"""Kernel-free sliders: precomputed frames that a reader moves without a Python kernel.

The rendered book has no kernel, so a live slider cannot re-simulate.  At build
time a chapter computes one image per point of a small grid of settings and
:func:`slider_html` packs them into ONE self-contained HTML block:

* one ``<input type="range">`` per grid axis, each with a ``<label>``, a
  visible readout (``<output>``) and ``aria-valuetext`` ("15 ms", value and
  unit), operable with the arrow keys, Home/End and PageUp/PageDown;
* the displayed frame, an ``<img>`` whose ``alt`` text describes that frame;
* an optional per-frame text (plain text or trusted HTML) under the image;
* a polite ``aria-live`` status line that announces the new setting;
* the frames as ``data:`` URIs in a JSON ``<script>`` block and a few lines
  of inline JavaScript that swap them.

No external resource, no CDN: the block works from ``file://``, in a Sphinx /
MyST-NB page and in a trusted Jupyter output.  The container carries the
attribute ``data-ehdob-frames`` (the number of frames), which the browser tests
look for.

Frames are indexed in C order over the axes (the last axis varies fastest), as
:func:`itertools.product` enumerates them.  Identical images are stored once.

:func:`render_grid` drives a matplotlib figure over the grid (one callback per
frame) and encodes each frame with :func:`figure_png` (palette PNG, small) or
:func:`figure_svg`.

A block weighs what its frames weigh: :data:`DEFAULT_BUDGET_BYTES` per block
(about 2.5 MB) keeps a chapter page of one or two sliders under a few MB;
:func:`slider_html` raises :class:`FrameBudgetExceeded` (a ``ValueError``)
naming the size and how to reduce it.

In a live Jupyter session the megabytes of frames are useless (the live
explorer is right there) and would end up in the saved notebook.
:class:`KernelFreeSlider` therefore displays a one-line note instead when it
runs under a Jupyter *server* (:func:`in_live_jupyter`); the book build and
nbval, which run kernels without a server, get the full block.
"""
from __future__ import annotations

import base64
import hashlib
import html as _html
import io
import itertools
import json
import math
import os
import re
from dataclasses import dataclass
from typing import Any, Callable, Iterable, Mapping, Sequence

__all__ = [
    "Axis", "Frame", "FrameBudgetExceeded", "KernelFreeSlider", "DEFAULT_BUDGET_BYTES",
    "slider_html", "render_grid", "figure_png", "figure_svg", "in_live_jupyter", "grid_points",
]

#: What one kernel-free block may weigh (bytes of HTML, frames included).
DEFAULT_BUDGET_BYTES = 2_500_000

#: The image formats a frame may have (MIME type of its data URI).
_MIME = {"png": "image/png", "svg": "image/svg+xml", "jpeg": "image/jpeg", "webp": "image/webp"}


class FrameBudgetExceeded(ValueError):
    """A kernel-free block is heavier than its size budget."""


# ---------------------------------------------------------------------------
# grid description
# ---------------------------------------------------------------------------
@dataclass(frozen=True)
class Axis:
    """One slider of a kernel-free block.

    Parameters
    ----------
    name : str
        Identifier (``"tau"``), used in ``initial`` and in the callback of
        :func:`render_grid`; letters, digits, ``_`` and ``-``.
    label : str
        What the ``<label>`` says (``"τ"``, ``"switching gain q"``).
    values : sequence
        The grid values, in slider order (at least one; no duplicates).
    unit : str
        Unit appended to the readout and to ``aria-valuetext`` (``"ms"``;
        empty for none).  The labels below are given in this unit.
    labels : sequence of str, optional
        Formatted value of every grid point, without the unit (``"15"``).
        Default: ``format(value, "g")`` for numbers, ``str(value)`` otherwise.
    """

    name: str
    label: str
    values: tuple
    unit: str = ""
    labels: tuple | None = None

    def __post_init__(self):
        if not isinstance(self.name, str) or not re.fullmatch(r"[A-Za-z_][A-Za-z0-9_\-]*", self.name):
            raise ValueError(f"Axis name must be an identifier (letters, digits, _ or -), got {self.name!r}")
        if not isinstance(self.label, str) or not self.label.strip():
            raise ValueError(f"Axis {self.name!r}: label must be a non-empty string, got {self.label!r}")
        if not isinstance(self.unit, str):
            raise TypeError(f"Axis {self.name!r}: unit must be a string, got {type(self.unit).__name__}")
        if isinstance(self.values, (str, bytes)) or not isinstance(self.values, Iterable):
            raise TypeError(f"Axis {self.name!r}: values must be a sequence, got {type(self.values).__name__}")
        values = tuple(self.values)
        if not values:
            raise ValueError(f"Axis {self.name!r}: values must hold at least one grid point")
        for i, v in enumerate(values):
            if isinstance(v, float) and not math.isfinite(v):
                raise ValueError(f"Axis {self.name!r}: value #{i} is {v!r}; grid values must be finite")
        if len(set(map(_key, values))) != len(values):
            raise ValueError(f"Axis {self.name!r}: values must be distinct, got {values}")
        object.__setattr__(self, "values", values)
        if self.labels is None:
            labels = tuple(format(v, "g") if _is_number(v) else str(v) for v in values)
        else:
            if isinstance(self.labels, str):
                raise TypeError(f"Axis {self.name!r}: labels must be a sequence of strings, not one string")
            labels = tuple(self.labels)
            if len(labels) != len(values):
                raise ValueError(f"Axis {self.name!r}: {len(labels)} labels for {len(values)} values; "
                                 "give one label per value")
            if not all(isinstance(s, str) for s in labels):
                raise TypeError(f"Axis {self.name!r}: every label must be a string")
        object.__setattr__(self, "labels", labels)

    def __len__(self) -> int:
        return len(self.values)

    def valuetext(self, i: int) -> str:
        """What a screen reader says for grid point ``i``: the label and the unit."""
        return f"{self.labels[i]} {self.unit}".strip()

    def index(self, value) -> int:
        """Position of ``value`` on this axis (floats compared to 1e-12 relative)."""
        for i, v in enumerate(self.values):
            if v == value or (_is_number(v) and _is_number(value)
                              and math.isclose(float(v), float(value), rel_tol=1e-12, abs_tol=0.0)):
                return i
        raise ValueError(f"{self.name} = {value!r} is not on the grid {self.values}")


@dataclass(frozen=True)
class Frame:
    """One precomputed frame.

    Parameters
    ----------
    image : bytes
        The encoded image (PNG, SVG, JPEG or WebP bytes).
    alt : str
        Alternative text of the image: what the frame shows at this setting
        (never a file name).
    text : str, optional
        Plain text shown under the image (escaped; line breaks kept).
    html : str, optional
        Trusted HTML shown under the image instead of ``text`` (e.g. a small
        table of metrics built by the package; never user input).
    format : {"png", "svg", "jpeg", "webp"}
    """

    image: bytes
    alt: str
    text: str | None = None
    html: str | None = None
    format: str = "png"

    def __post_init__(self):
        if not isinstance(self.image, (bytes, bytearray)) or not self.image:
            raise TypeError(f"Frame.image must be non-empty bytes, got {type(self.image).__name__}")
        if self.format not in _MIME:
            raise ValueError(f"Frame.format must be one of {sorted(_MIME)}, got {self.format!r}")
        if not isinstance(self.alt, str) or not self.alt.strip():
            raise ValueError("Frame.alt must describe the frame (a non-empty string)")
        if self.text is not None and self.html is not None:
            raise ValueError("give a Frame either text (escaped) or html (trusted), not both")
        for name in ("text", "html"):
            v = getattr(self, name)
            if v is not None and not isinstance(v, str):
                raise TypeError(f"Frame.{name} must be a string or None, got {type(v).__name__}")

    @property
    def data_uri(self) -> str:
        return f"data:{_MIME[self.format]};base64," + base64.b64encode(bytes(self.image)).decode("ascii")


def grid_points(axes: Sequence[Axis]) -> list[dict]:
    """Every grid point as ``{axis name: value}``, in frame (C) order."""
    axes = _check_axes(axes)
    return [{a.name: v for a, v in zip(axes, combo)} for combo in itertools.product(*(a.values for a in axes))]


# ---------------------------------------------------------------------------
# the HTML block
# ---------------------------------------------------------------------------
_uid_counter = itertools.count()


def _checked_frames(axes, frames, initial, budget_bytes):
    """Validate :func:`slider_html`'s arguments; return axes, frames, grid size, start indices, first frame."""
    axes = _check_axes(axes)
    frames = list(frames)
    n = math.prod(len(a) for a in axes)
    if len(frames) != n:
        shape = " × ".join(str(len(a)) for a in axes)
        raise ValueError(f"frames: the grid {shape} has {n} points but {len(frames)} frames were given")
    for i, f in enumerate(frames):
        if not isinstance(f, Frame):
            raise TypeError(f"frames[{i}] must be a kernel_free.Frame, got {type(f).__name__}")
    if budget_bytes is not None and (isinstance(budget_bytes, bool) or not isinstance(budget_bytes, int)
                                     or budget_bytes <= 0):
        raise ValueError(f"budget_bytes must be a positive integer or None, got {budget_bytes!r}")
    initial = dict(initial or {})
    unknown = set(initial) - {a.name for a in axes}
    if unknown:
        raise ValueError(f"initial: unknown axis {sorted(unknown)}; the axes are {[a.name for a in axes]}")
    start = [a.index(initial[a.name]) if a.name in initial else 0 for a in axes]
    i0 = 0
    for a, i in zip(axes, start):
        i0 = i0 * len(a) + i
    return axes, frames, n, start, i0


def _frames_payload(axes, frames) -> str:
    """The JSON the block's script reads (shapes, readouts, labels, each image once, per-frame alt/text) and the images."""
    # identical images are stored once
    sources, src_of = [], {}
    frame_src = []
    for f in frames:
        uri = f.data_uri
        if uri not in src_of:
            src_of[uri] = len(sources)
            sources.append(uri)
        frame_src.append(src_of[uri])
    payload = dict(
        shape=[len(a) for a in axes],
        valuetext=[[a.valuetext(i) for i in range(len(a))] for a in axes],
        labels=[list(a.labels) for a in axes],
        names=[a.label for a in axes],
        sources=sources,
        frames=[dict(s=s, alt=f.alt, **({"text": f.text} if f.text is not None else {}),
                     **({"html": f.html} if f.html is not None else {}))
                for s, f in zip(frame_src, frames)],
    )
    blob = json.dumps(payload, ensure_ascii=False, separators=(",", ":"))
    # a string may hold "</script>" or "<!--": "\u003c" is the same JSON and no HTML parser sees a tag
    blob = blob.replace("<", "\\u003c")
    return blob, sources


def _controls_html(axes, start, uid) -> str:
    """Label | slider | readout per axis (three grid columns, so the sliders of several axes line up)."""
    esc = _html.escape
    controls = []
    for k, (a, cur) in enumerate(zip(axes, start)):
        sid = f"{uid}-s{k}"
        # label | slider | readout: three grid columns, so the sliders of several axes line up
        controls.append(
            f'<label for="{sid}">{esc(a.label)}{f" ({esc(a.unit)})" if a.unit else ""}</label>'
            f'<input type="range" id="{sid}" class="ehdob-kf-slider ehdob-frame-slider" data-axis="{k}" '
            f'min="0" max="{len(a) - 1}" step="1" value="{cur}" '
            f'aria-valuetext="{esc(a.valuetext(cur))}" style="width:100%;margin:0" '
            'data-lm-suppress-shortcuts="true">'
            f'<output for="{sid}" class="ehdob-kf-value ehdob-frame-value" style="min-width:4.5em;'
            f'font-variant-numeric:tabular-nums">{esc(a.valuetext(cur))}</output>')
    return "".join(controls)


def slider_html(axes: Sequence[Axis], frames: Sequence[Frame], *, title: str | None = None,
                initial: Mapping[str, Any] | None = None, note: str | None = None,
                budget_bytes: int | None = DEFAULT_BUDGET_BYTES, max_width: str = "720px") -> str:
    """One self-contained HTML block: sliders over ``axes`` that swap ``frames``.

    Parameters
    ----------
    axes : sequence of Axis
        The sliders, top to bottom; frame ``i`` belongs to the ``i``-th point of
        :func:`grid_points` (C order, last axis fastest).
    frames : sequence of Frame
        One per grid point: ``len(frames) == prod(len(a) for a in axes)``.
    title : str, optional
        A heading above the sliders (escaped).
    initial : mapping name → value, optional
        The setting shown first (default: the first value of every axis).
    note : str, optional
        A line under the block (escaped), e.g. "Precomputed frames: no kernel needed."
    budget_bytes : int or None
        Size limit of the block; :class:`FrameBudgetExceeded` above it
        (None: no limit).
    max_width : str
        CSS max-width of the block.

    Returns
    -------
    str
        The HTML (one ``<div data-ehdob-frames="N">``).

    Raises
    ------
    ValueError
        Bad axes, wrong number of frames, an ``initial`` value off the grid.
    FrameBudgetExceeded
        The block is heavier than ``budget_bytes``.
    """
    axes, frames, n, start, i0 = _checked_frames(axes, frames, initial, budget_bytes)
    blob, sources = _frames_payload(axes, frames)
    digest = hashlib.sha1(blob.encode("utf8")).hexdigest()[:10]
    uid = f"ehdob-kf-{digest}-{next(_uid_counter)}"
    f0 = frames[i0]
    esc = _html.escape
    controls = _controls_html(axes, start, uid)

    if f0.html is not None:
        body0, body_cls = f0.html, "ehdob-kf-html"
    else:
        body0, body_cls = esc(f0.text or ""), "ehdob-kf-text"
    status0 = ", ".join(f"{a.label} = {a.valuetext(i)}" for a, i in zip(axes, start))
    has_text = any(f.text is not None or f.html is not None for f in frames)
    parts = [
        f'<div class="ehdob-kf ehdob-frames" id="{uid}" data-ehdob-frames="{n}" '
        f'data-ehdob-frame-index="{i0}" role="group" aria-labelledby="{uid}-title" '
        f'style="border:1px solid #ccc;border-radius:6px;padding:.6em .8em;margin:.5em auto .5em 0;text-align:left;'
        f'max-width:{esc(max_width)}">',
        f'<div id="{uid}-title" class="ehdob-kf-title" style="font-weight:600;margin-bottom:.3em">'
        f'{esc(title or "Precomputed figure: move the sliders")}</div>',
        '<div class="ehdob-kf-controls" style="display:grid;grid-template-columns:max-content minmax(6em,22em) '
        f'max-content;gap:.25em .7em;align-items:center;margin:.2em 0">{controls}</div>',
        f'<img class="ehdob-kf-img ehdob-frame-img" src="{frames[i0].data_uri}" alt="{esc(f0.alt)}" '
        'style="width:100%;height:auto;display:block;margin:.4em 0">',
        f'<div class="ehdob-kf-status ehdob-frame-label" role="status" aria-live="polite" aria-atomic="true" '
        f'style="font-weight:600">{esc(status0)}</div>',
    ]
    if has_text:
        parts.append(f'<div class="ehdob-kf-body {body_cls} ehdob-frame-metrics" '
                     'style="font-size:85%;margin:.3em 0 0 0;white-space:pre-wrap;font-family:monospace">'
                     f'{body0}</div>')
    if note:
        parts.append(f'<div class="ehdob-kf-note" style="font-size:80%;color:#555;margin-top:.3em">'
                     f'{esc(note)}</div>')
    parts += [f'<script type="application/json" class="ehdob-kf-data">{blob}</script>',
              f'<script>{_JS.replace("__ID__", uid)}</script>', '</div>']
    out = "".join(parts)
    size = len(out.encode("utf8"))
    if budget_bytes is not None and size > budget_bytes:
        img_bytes = sum(len(s) for s in sources)
        raise FrameBudgetExceeded(
            f"the kernel-free block weighs {size / 1e6:.2f} MB, above its budget of {budget_bytes / 1e6:.2f} MB "
            f"({n} frames, {len(sources)} distinct images averaging {img_bytes / len(sources) / 1e3:.0f} kB as "
            "base64): use fewer grid values, a lower dpi or a smaller figure, fewer PNG colours "
            "(figure_png(colors=...)), or raise budget_bytes")
    return out


# Inline script of a block.  Native range inputs already move with the arrow keys,
# Home/End and PageUp/PageDown in browsers; the keydown handler does it explicitly
# (so PageUp/PageDown jump ~1/5 of the range everywhere) and stops the event there,
# so that a host page's shortcuts (Jupyter's command mode) never take it.
_JS = r"""
(function () {
  var root = document.getElementById("__ID__");
  if (!root || root.getAttribute("data-ehdob-ready")) { return; }
  root.setAttribute("data-ehdob-ready", "1");
  var data = JSON.parse(root.querySelector("script.ehdob-kf-data").textContent);
  var sliders = root.querySelectorAll("input.ehdob-kf-slider");
  var outs = root.querySelectorAll("output.ehdob-kf-value");
  var img = root.querySelector("img.ehdob-kf-img");
  var status = root.querySelector(".ehdob-kf-status");
  var body = root.querySelector(".ehdob-kf-body");
  function show() {
    var idx = 0, said = [];
    for (var a = 0; a < sliders.length; a++) {
      var i = parseInt(sliders[a].value, 10);
      idx = idx * data.shape[a] + i;
      outs[a].textContent = data.valuetext[a][i];
      sliders[a].setAttribute("aria-valuetext", data.valuetext[a][i]);
      said.push(data.names[a] + " = " + data.valuetext[a][i]);
    }
    var f = data.frames[idx], src = data.sources[f.s];
    if (img.getAttribute("src") !== src) { img.setAttribute("src", src); }
    img.setAttribute("alt", f.alt);
    var s = said.join(", ");
    if (status.textContent !== s) { status.textContent = s; }
    if (body) {
      if (f.html !== undefined) { body.innerHTML = f.html; } else { body.textContent = f.text || ""; }
    }
    root.setAttribute("data-ehdob-frame-index", String(idx));
  }
  function onkey(ev) {
    var el = ev.currentTarget, n = parseInt(el.max, 10), v = parseInt(el.value, 10), w = v;
    var page = Math.max(1, Math.round((n + 1) / 5));
    switch (ev.key) {
      case "ArrowRight": case "ArrowUp": w = v + 1; break;
      case "ArrowLeft": case "ArrowDown": w = v - 1; break;
      case "PageUp": w = v + page; break;
      case "PageDown": w = v - page; break;
      case "Home": w = 0; break;
      case "End": w = n; break;
      default: return;
    }
    ev.preventDefault();
    ev.stopPropagation();
    w = Math.min(n, Math.max(0, w));
    if (w !== v) {
      el.value = String(w);
      el.dispatchEvent(new Event("input", {bubbles: true}));
      el.dispatchEvent(new Event("change", {bubbles: true}));
    }
  }
  for (var a = 0; a < sliders.length; a++) {
    sliders[a].addEventListener("input", show);
    sliders[a].addEventListener("change", show);
    sliders[a].addEventListener("keydown", onkey);
  }
  show();
})();
"""


# ---------------------------------------------------------------------------
# display object
# ---------------------------------------------------------------------------
def in_live_jupyter() -> bool:
    """True in a kernel started by a Jupyter server (Notebook 7, JupyterLab).

    A Jupyter server names the session in the kernel's environment
    (``JPY_SESSION_NAME``); the book build (MyST-NB / nbclient) and nbval
    start kernels without a server and do not.  ``EHDOB_KERNEL_FREE=always``
    or ``=never`` overrides the guess (always: show the frames everywhere).
    """
    mode = os.environ.get("EHDOB_KERNEL_FREE", "auto").strip().lower()
    if mode == "always":
        return False
    if mode == "never":
        return True
    return bool(os.environ.get("JPY_SESSION_NAME"))


_LIVE_NOTE = ("The precomputed (kernel-free) version of this figure is shown in the rendered book; "
              "here the live explorer above does the same with any value.")


class KernelFreeSlider:
    """A kernel-free block ready for display.

    Build it with the same arguments as :func:`slider_html`; the HTML is
    produced (and checked against the budget) at once.  Displayed, it gives the
    HTML block and, for outputs that cannot show HTML (a PDF), the first frame
    as a plain image.  In a live Jupyter session (:func:`in_live_jupyter`) it
    displays a one-line note instead of the frames, so no megabytes of frames
    end up in a saved notebook.
    """

    def __init__(self, axes: Sequence[Axis], frames: Sequence[Frame], **kwargs):
        self.axes = _check_axes(axes)
        self.frames = list(frames)
        self.html = slider_html(self.axes, self.frames, **kwargs)
        self.nbytes = len(self.html.encode("utf8"))
        initial = kwargs.get("initial") or {}
        idx = 0
        for a in self.axes:
            idx = idx * len(a) + (a.index(initial[a.name]) if a.name in initial else 0)
        self.initial_index = idx

    def __repr__(self) -> str:
        shape = " × ".join(f"{len(a)} {a.name}" for a in self.axes)
        return f"<KernelFreeSlider: {len(self.frames)} frames ({shape}), {self.nbytes / 1e3:.0f} kB>"

    def _repr_html_(self) -> str:
        if in_live_jupyter():
            return f'<p class="ehdob-kf-live-note" style="font-size:90%;color:#555">{_html.escape(_LIVE_NOTE)}</p>'
        return self.html

    def _repr_mimebundle_(self, include=None, exclude=None):
        """The HTML block, plus the first frame as a plain image for outputs without HTML (the PDF)."""
        if in_live_jupyter():
            return {"text/html": self._repr_html_(), "text/plain": _LIVE_NOTE}
        bundle = {"text/html": self.html, "text/plain": repr(self)}
        f0 = self.frames[self.initial_index]
        if f0.format in ("png", "svg", "jpeg"):
            data = bytes(f0.image)
            bundle[_MIME[f0.format]] = data.decode("utf8") if f0.format == "svg" else data
        return bundle


# ---------------------------------------------------------------------------
# rendering helpers
# ---------------------------------------------------------------------------
def figure_png(fig, *, dpi: float | None = None, colors: int | None = 64) -> bytes:
    """PNG bytes of a matplotlib figure (drawn now).

    ``colors``: quantise to a palette of that many colours (line plots on a
    white background lose nothing visible and weigh 3-4× less); None keeps
    full RGB.  The figure's own size is used (no tight bbox), so every frame of
    a grid has the same pixel size.
    """
    import PIL.Image

    if dpi is not None:
        fig.set_dpi(dpi)
    canvas = fig.canvas
    if not hasattr(canvas, "buffer_rgba"):          # a bare Figure(): draw it with Agg
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        canvas = FigureCanvasAgg(fig)
    canvas.draw()
    w, h = canvas.get_width_height(physical=True)
    img = PIL.Image.frombuffer("RGBA", (w, h), canvas.buffer_rgba(), "raw", "RGBA", 0, 1).convert("RGB")
    if colors is not None:
        if isinstance(colors, bool) or not isinstance(colors, int) or not 2 <= colors <= 256:
            raise ValueError(f"colors must be an integer in 2..256 or None, got {colors!r}")
        img = img.quantize(colors=colors, method=PIL.Image.Quantize.MEDIANCUT)
    buf = io.BytesIO()
    img.save(buf, format="png", optimize=True)
    return buf.getvalue()


def figure_svg(fig) -> bytes:
    """SVG bytes of a matplotlib figure (text as paths, no metadata date)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="svg", metadata={"Date": None})
    return buf.getvalue()


def render_grid(axes: Sequence[Axis], fig, draw: Callable[..., Any], *, format: str = "png",
                dpi: float | None = None, colors: int | None = 64) -> list[Frame]:
    """Render one frame per grid point by calling ``draw(**point)`` on ``fig``.

    Parameters
    ----------
    axes : sequence of Axis
    fig : matplotlib.figure.Figure
        Created once by the caller; ``draw`` updates its artists.
    draw : callable
        ``draw(**{axis name: value})`` updates the figure and returns either
        the alt text (str) or a dict with ``alt`` and optionally ``text`` or
        ``html``.
    format : {"png", "svg"}
    dpi, colors :
        As in :func:`figure_png`.
    """
    if format not in ("png", "svg"):
        raise ValueError(f"format must be 'png' or 'svg', got {format!r}")
    frames = []
    for point in grid_points(axes):
        out = draw(**point)
        info = {"alt": out} if isinstance(out, str) else dict(out)
        image = figure_png(fig, dpi=dpi, colors=colors) if format == "png" else figure_svg(fig)
        frames.append(Frame(image=image, format=format, **info))
    return frames


# ---------------------------------------------------------------------------
def _check_axes(axes) -> tuple[Axis, ...]:
    if isinstance(axes, Axis):
        axes = (axes,)
    axes = tuple(axes)
    if not axes:
        raise ValueError("axes: a kernel-free slider needs at least one Axis")
    for i, a in enumerate(axes):
        if not isinstance(a, Axis):
            raise TypeError(f"axes[{i}] must be a kernel_free.Axis, got {type(a).__name__}")
    names = [a.name for a in axes]
    if len(set(names)) != len(names):
        raise ValueError(f"axes: axis names must be distinct, got {names}")
    return axes


def _is_number(v) -> bool:
    if isinstance(v, bool):
        return False
    if isinstance(v, (int, float)):
        return True
    return type(v).__module__ == "numpy" and getattr(getattr(v, "dtype", None), "kind", "O") in "iuf"


def _key(v):
    return float(f"{float(v):.12g}") if _is_number(v) else v
