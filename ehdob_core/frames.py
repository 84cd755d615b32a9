"""Precomputed frames: interactive figures that work in the static book (no kernel).

A reader of the rendered HTML has no Python kernel, so live sliders cannot
re-simulate.  Instead, at build time, :func:`compute_frames` simulates the
paper's scheme (DOB+GSMC, with PID+DOB for comparison) on every point of a
grid — τ × q × a few k presets by default — renders each point to a small PNG
(two panels: tracking error and controller output v), and
:meth:`FrameSet.html` emits ONE self-contained HTML snippet: a container
``<div data-ehdob-frames="N">`` holding one ``<input type="range">`` per grid
axis, the displayed ``<img>``, a ``<span class="ehdob-frame-label">`` with the
current settings, a ``<pre class="ehdob-frame-metrics">`` with the frame's
metrics, the frames as base64 PNG data URIs in a JSON ``<script>`` block, and
a few lines of inline JavaScript that swap them.  No external resource, no CDN.

:meth:`FrameSet.data` returns the settings and metrics of every frame (no
images), so tests can compare the precomputed frames with a direct
:func:`ehdob_core.simulate` call (:func:`frame_simulate_kwargs` gives the exact
arguments).
"""
from __future__ import annotations

import base64
import hashlib
import html
import io
import itertools
import json
import math
from collections import OrderedDict
from dataclasses import dataclass, field

import PIL.Image
from matplotlib.figure import Figure
from matplotlib.backends.backend_agg import FigureCanvasAgg

from . import schemes
from .blas import single_blas_thread
from .errors import check_keywords
from .params import PAPER, PaperParams
from .plotting import SCHEME_COLORS, SCHEME_LABELS, decimate_minmax, nice_limits
from .tuning import DASHBOARD_H, K_PRESETS, relevant_params, resolve_k, run_metrics, try_simulate

__all__ = ["DEFAULT_GRID", "AXIS_INFO", "FrameSet", "compute_frames", "frame_simulate_kwargs",
           "PAGE_BUDGET_BYTES"]

#: The default grid: 5 τ × 5 q × 3 k presets = 75 frames.  τ brackets the
#: paper's 0.015 s by factors 5 each way; q runs from no switching to 4× the
#: paper's 0.5 V; k is the paper's gain and two pole placements.
DEFAULT_GRID: "OrderedDict[str, tuple]" = OrderedDict([
    ("tau", (0.003, 0.006, 0.015, 0.03, 0.06)),
    ("q", (0.0, 0.25, 0.5, 1.0, 2.0)),
    ("k_preset", ("paper", "poles-10", "poles-30")),
])

_K_SHORT = {"paper": "paper's k", "lqr": "LQR, Q = diag(0.1, 0, 0)", "unstable": "k₁ < 0 (unsafe)"}

#: Axis name → (slider caption, value formatter).
#:
#: :meta hide-value:
AXIS_INFO = {
    "tau": ("τ (s)", lambda v: f"{v:g}"),
    "q": ("q (V)", lambda v: f"{v:g}"),
    "k_preset": ("k", lambda v: _K_SHORT.get(v, K_PRESETS[v][0])),
}

#: What the book allows one page to weigh.
PAGE_BUDGET_BYTES = 5_000_000


def frame_simulate_kwargs(settings: dict, *, params: PaperParams = PAPER, h: float = DASHBOARD_H,
                          t_final: float = 2.0, switch: str = "sgn", phi: float | None = None) -> dict:
    """Keyword arguments of :func:`ehdob_core.simulate` for one grid point.

    ``settings`` has keys among ``tau``, ``q``, ``k_preset`` (and any other
    :class:`~ehdob_core.PaperParams` field, e.g. ``amplitude``).
    """
    st = dict(settings)
    preset = st.pop("k_preset", "paper")
    k, _ = resolve_k({"k_preset": preset}, params)
    return dict(t_final=t_final, switch=switch, phi=phi, h=h, params=params.replace(k=k, **st))


@dataclass
class FrameSet:
    """Precomputed frames over a grid (C order: the last axis varies fastest)."""

    axes: "OrderedDict[str, tuple]"
    frames: list = field(default_factory=list)     # dicts, see compute_frames
    scheme: str = "dob+gsmc"
    compare: str | None = "pid+dob"
    options: dict = field(default_factory=dict)

    @property
    def shape(self) -> tuple[int, ...]:
        return tuple(len(v) for v in self.axes.values())

    def index_of(self, **settings) -> int:
        """Flat index of the frame at the given grid values (every axis must be given)."""
        check_keywords("FrameSet.index_of()", settings, self.axes, "grid axis")
        idx = 0
        for name, values in self.axes.items():
            if name not in settings:
                raise ValueError(f"give a value for every grid axis {list(self.axes)}; missing {name!r}")
            matches = [i for i, v in enumerate(values) if v == settings[name]
                       or (isinstance(v, float) and math.isclose(v, settings[name], rel_tol=1e-12))]
            if not matches:
                raise ValueError(f"{name} = {settings[name]!r} is not on the grid {values}")
            idx = idx * len(values) + matches[0]
        return idx

    def frame(self, **settings) -> dict:
        """The frame at the given grid values."""
        return self.frames[self.index_of(**settings)]

    def data(self) -> list[dict]:
        """Settings and metrics of every frame, JSON-serialisable (no images)."""
        keys = ("index", "settings", "ok", "problems", "warnings", "metrics", "compare_metrics", "label", "text")
        return [{k: f[k] for k in keys} for f in self.frames]

    # ---------------------------------------------------------------- HTML
    def html(self, initial: dict | None = None, title: str | None = None) -> str:
        """One self-contained HTML snippet (inline PNGs and JavaScript; no external resources).

        ``initial``: grid values of the frame shown first (default: the grid
        point nearest the paper's τ, q and k).
        """
        if any(f.get("png") is None for f in self.frames):
            raise ValueError("these frames were computed with render=False; no images to embed")
        if initial is None:
            initial = {}
            for name, values in self.axes.items():
                target = {"tau": PAPER.tau, "q": PAPER.q}.get(name)
                if target is None:
                    initial[name] = values[0]
                else:
                    initial[name] = min(values, key=lambda v: abs(math.log((v + 1e-9) / (target + 1e-9))))
        i0 = self.index_of(**initial)
        payload = dict(
            shape=list(self.shape),
            labels=[[AXIS_INFO.get(n, (n, str))[1](v) for v in vals] for n, vals in self.axes.items()],
            frames=[dict(src="data:image/png;base64," + base64.b64encode(f["png"]).decode("ascii"),
                         label=f["label"], metrics=f["text"]) for f in self.frames],
        )
        blob = json.dumps(payload, ensure_ascii=False, separators=(",", ":")).replace("</", "<\\/")
        uid = "ehdob-frames-" + hashlib.sha1(blob.encode("utf8")).hexdigest()[:10]
        f0 = self.frames[i0]
        sliders = []
        for a, (name, values) in enumerate(self.axes.items()):
            cap = AXIS_INFO.get(name, (name, str))[0]
            cur = f0["index"][a]
            lab = payload["labels"][a][cur]
            sliders.append(
                '<label style="display:flex;align-items:center;gap:.5em;margin:.15em 0">'
                f'<span style="min-width:3.5em">{html.escape(cap)}</span>'
                f'<input type="range" class="ehdob-frame-slider" data-axis="{a}" min="0" max="{len(values) - 1}" '
                f'step="1" value="{cur}" aria-label="{html.escape(cap)}" style="width:14em">'
                f'<output class="ehdob-frame-value">{html.escape(lab)}</output></label>')
        cap_title = title or (f"{SCHEME_LABELS[self.scheme]} on the paper's scenario: move the sliders "
                              "(precomputed frames, no kernel needed)")
        src0 = payload["frames"][i0]["src"]
        js = _JS.replace("__ID__", uid)
        return (
            f'<div class="ehdob-frames" id="{uid}" data-ehdob-frames="{len(self.frames)}" '
            'style="border:1px solid #ccc;border-radius:6px;padding:.6em .8em;margin:.5em 0;max-width:640px">'
            f'<div style="font-weight:600;margin-bottom:.3em">{html.escape(cap_title)}</div>'
            f'<div class="ehdob-frame-controls">{"".join(sliders)}</div>'
            f'<img class="ehdob-frame-img" src="{src0}" alt="{html.escape(f0["label"])}" '
            'style="width:100%;height:auto;display:block;margin:.4em 0">'
            f'<div><span class="ehdob-frame-label" style="font-weight:600">{html.escape(f0["label"])}</span></div>'
            f'<pre class="ehdob-frame-metrics" style="font-size:85%;margin:.3em 0 0 0;white-space:pre-wrap">'
            f'{html.escape(f0["text"])}</pre>'
            f'<script type="application/json" class="ehdob-frames-data">{blob}</script>'
            f'<script>{js}</script>'
            '</div>'
        )


_JS = r"""
(function () {
  var root = document.getElementById("__ID__");
  if (!root || root.getAttribute("data-ehdob-ready")) { return; }
  root.setAttribute("data-ehdob-ready", "1");
  var data = JSON.parse(root.querySelector("script.ehdob-frames-data").textContent);
  var sliders = root.querySelectorAll("input.ehdob-frame-slider");
  var values = root.querySelectorAll("output.ehdob-frame-value");
  var img = root.querySelector("img.ehdob-frame-img");
  var label = root.querySelector(".ehdob-frame-label");
  var metrics = root.querySelector(".ehdob-frame-metrics");
  function show() {
    var idx = 0;
    for (var a = 0; a < sliders.length; a++) {
      var i = parseInt(sliders[a].value, 10);
      idx = idx * data.shape[a] + i;
      values[a].textContent = data.labels[a][i];
    }
    var f = data.frames[idx];
    if (img.getAttribute("src") !== f.src) { img.setAttribute("src", f.src); }
    img.setAttribute("alt", f.label);
    label.textContent = f.label;
    metrics.textContent = f.metrics;
    root.setAttribute("data-ehdob-frame-index", String(idx));
  }
  for (var a = 0; a < sliders.length; a++) {
    sliders[a].addEventListener("input", show);
    sliders[a].addEventListener("change", show);
  }
  show();
})();
"""


# ---------------------------------------------------------------------------
# computing and rendering
# ---------------------------------------------------------------------------
def _label(settings: dict) -> str:
    parts = []
    for name, value in settings.items():
        cap, fmt = AXIS_INFO.get(name, (name, str))
        cap = cap.split(" (")[0]
        unit = {"tau": " s", "q": " V"}.get(name, "")
        parts.append(f"{cap} = {fmt(value)}{unit}" if name != "k_preset" else f"k: {fmt(value)}")
    return " · ".join(parts)


def _text(scheme, compare, m, cm, problems, h) -> str:
    if m is None:
        return f"{SCHEME_LABELS[scheme]} not shown: " + "; ".join(problems)
    if m["max_d_tilde"] is not None:
        second = (f"  TV(v) = {m['tv_v']:.4g} V, switching rate = {m['switching_rate']:.4g} /s (h = {h:g} s), "
                  f"max |d̃| = {m['max_d_tilde']:.3g} V")
    else:
        second = f"  TV(v) = {m['tv_v']:.4g} V"
    lines = [f"{SCHEME_LABELS[scheme]}: RMS e = {m['rms_e']:.3f} deg, max |e| = {m['max_e']:.3f} deg, "
             f"RMS e (2nd half) = {m['rms_e_late']:.3f} deg", second]
    if cm is not None:
        same = "same settings" if schemes.get(compare).has_switching_function else "same τ"
        lines.append(f"{SCHEME_LABELS[compare]} ({same}): RMS e = {cm['rms_e']:.3f} deg, "
                     f"max |e| = {cm['max_e']:.3f} deg")
    return "\n".join(lines)


def _safe_run(scheme, kw):
    """(result, problems, warnings) of :func:`ehdob_core.tuning.try_simulate` (the sufficient tests refuse)."""
    entry = try_simulate(scheme, kw)
    return entry["result"], entry["problems"], entry["warnings"]


def compute_frames(grid=None, *, scheme: str = "dob+gsmc", compare: str | None = "pid+dob",
                   params: PaperParams = PAPER, h: float = DASHBOARD_H, t_final: float = 2.0,
                   switch: str = "sgn", phi: float | None = None, render: bool = True, dpi: int = 96,
                   figsize=(7.2, 2.7), max_points: int = 1000, colors: int = 48) -> FrameSet:
    """Simulate (and render) every point of ``grid``.

    Parameters
    ----------
    grid : mapping name → sequence, optional
        Grid axes in slider order; names are ``k_preset`` (keys of
        :data:`ehdob_core.tuning.K_PRESETS`) or :class:`~ehdob_core.PaperParams`
        fields (``tau``, ``q``, ...).  Default :data:`DEFAULT_GRID`.
    scheme, compare : str
        The scheme of the frames and a comparison scheme drawn grey-dashed in
        the error panel (simulated only with the grid values it depends on).
    params, h, t_final, switch, phi :
        As in :func:`ehdob_core.simulate` (``h`` defaults to the dashboard's step).
    render : bool
        Render the PNGs (False: metrics and arrays only, for tests).
    dpi, figsize, max_points, colors :
        Image resolution and size, points per line, PNG palette size (the
        frames are palette PNGs, which keeps a 75-frame page around 2 MB).

    Returns
    -------
    FrameSet
        ``frames[i]`` is a dict with ``index`` (grid indices), ``settings``,
        ``ok``, ``problems``, ``warnings`` (a command beyond the actuator's
        range, shown under the figure), ``metrics`` (:func:`ehdob_core.tuning.run_metrics`
        of ``scheme``), ``compare_metrics``, ``label``, ``text`` (metrics as
        text), ``arrays`` (decimated traces) and ``png`` (bytes or None).
    """
    with single_blas_thread():
        return _compute_frames(grid, scheme=scheme, compare=compare, params=params, h=h, t_final=t_final,
                               switch=switch, phi=phi, render=render, dpi=dpi, figsize=figsize,
                               max_points=max_points, colors=colors)


def _compute_frames(grid, *, scheme, compare, params, h, t_final, switch, phi, render, dpi, figsize,
                    max_points, colors) -> FrameSet:
    axes = OrderedDict((n, tuple(v)) for n, v in (grid or DEFAULT_GRID).items())
    if not axes or any(len(v) == 0 for v in axes.values()):
        raise ValueError("every grid axis needs at least one value")
    fs = FrameSet(axes=axes, scheme=scheme, compare=compare,
                  options=dict(h=h, t_final=t_final, switch=switch, phi=phi, dpi=dpi))
    cmp_cache = {}
    names = list(axes)
    for index in itertools.product(*(range(len(v)) for v in axes.values())):
        settings = {n: axes[n][i] for n, i in zip(names, index)}
        kw = frame_simulate_kwargs(settings, params=params, h=h, t_final=t_final, switch=switch, phi=phi)
        res, problems, warnings = _safe_run(scheme, kw)
        cres = cm = None
        if compare is not None:
            ckw = dict(kw, params=relevant_params(compare, kw["params"], params))
            if not schemes.get(compare).has_switching_function:
                ckw.update(switch="sgn", phi=None)
            ckey = tuple(sorted(ckw.items()))       # only what the comparison scheme depends on
            if ckey not in cmp_cache:
                cmp_cache[ckey] = _safe_run(compare, ckw)[0]
            cres = cmp_cache[ckey]
            cm = run_metrics(cres) if cres is not None else None
        m = run_metrics(res) if res is not None else None
        arrays = {}
        if res is not None:
            arrays["e"] = decimate_minmax(res.t, res.e, max_points)
            arrays["v"] = decimate_minmax(res.t, res.v, max_points)
        if cres is not None:
            arrays["e_cmp"] = decimate_minmax(cres.t, cres.e, max_points)
        text = _text(scheme, compare, m, cm, problems, h) + "".join(f"\n⚠ {w}" for w in warnings)
        fs.frames.append(dict(index=tuple(index), settings=settings, ok=res is not None, problems=problems,
                              warnings=warnings, metrics=m, compare_metrics=cm, label=_label(settings),
                              text=text, arrays=arrays, png=None))
    if render:
        _render_all(fs, dpi=dpi, figsize=figsize, colors=colors)
    return fs


def _render_all(fs: FrameSet, *, dpi, figsize, colors):
    fig = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(fig)
    ax_e, ax_v = fig.subplots(1, 2)
    fig.subplots_adjust(left=0.08, right=0.99, top=0.80, bottom=0.17, wspace=0.25)
    col = SCHEME_COLORS[fs.scheme]
    (l_cmp,) = ax_e.plot([], [], color="0.55", lw=1.0, ls="--",
                         label=SCHEME_LABELS[fs.compare] if fs.compare else "")
    (l_e,) = ax_e.plot([], [], color=col, lw=1.2, label=SCHEME_LABELS[fs.scheme])
    (l_v,) = ax_v.plot([], [], color=col, lw=0.8)
    ax_e.set_title("tracking error e = y_d − y", fontsize=9, y=1.0)
    ax_v.set_title(f"controller output v ({SCHEME_LABELS[fs.scheme]})", fontsize=9, y=1.0)
    ax_e.set_ylabel("e (deg)", fontsize=8.5)
    ax_v.set_ylabel("v (V)", fontsize=8.5)
    for ax in (ax_e, ax_v):
        ax.set_xlabel("t (s)", fontsize=8.5)
        ax.tick_params(labelsize=7.5)
        ax.grid(True, alpha=0.3)
        ax.set_xlim(0, fs.options["t_final"])
        ax.locator_params(nbins=5)
    fig.legend(handles=[l_e, l_cmp] if fs.compare else [l_e], loc="upper left", bbox_to_anchor=(0.0, 1.0),
               ncol=2, fontsize=8, frameon=False, borderaxespad=0.3)
    msg = fig.text(0.5, 0.5, "", ha="center", va="center", color="#b00000", fontsize=8, wrap=True,
                   bbox=dict(facecolor="white", edgecolor="#b00000", boxstyle="round,pad=0.4"))
    # one y-range per k preset (or per frame if k is not a grid axis): within it the
    # eye compares shapes across τ and q; the metrics text gives the numbers
    groups = {}
    kpos = list(fs.axes).index("k_preset") if "k_preset" in fs.axes else None
    for f in fs.frames:
        key = f["index"][kpos] if kpos is not None else f["index"]
        groups.setdefault(key, []).append(f)
    dynamic = [l_e, l_v, l_cmp, msg]
    canvas = fig.canvas
    for key, frames in groups.items():
        lim_e = nice_limits([f["arrays"][n][1] for f in frames for n in ("e", "e_cmp") if n in f["arrays"]])
        lim_v = nice_limits([f["arrays"]["v"][1] for f in frames if "v" in f["arrays"]])
        ax_e.set_ylim(*lim_e)
        ax_v.set_ylim(*lim_v)
        # the axes, ticks and labels are the same for the whole group: draw them once and
        # blit each frame's lines onto a copy of that background
        for a in dynamic:
            a.set_visible(False)
        canvas.draw()
        background = canvas.copy_from_bbox(fig.bbox)
        for a in dynamic:
            a.set_visible(True)
        for f in frames:
            a = f["arrays"]
            for line, name in ((l_e, "e"), (l_v, "v"), (l_cmp, "e_cmp")):
                line.set_data(*a[name]) if name in a else line.set_data([], [])
            msg.set_text("" if f["ok"] else "not shown:\n" + "; ".join(f["problems"])[:200])
            canvas.restore_region(background)
            for artist in (l_cmp, l_e, l_v) + ((msg,) if msg.get_text() else ()):
                fig.draw_artist(artist)
            w, hgt = canvas.get_width_height()
            img = PIL.Image.frombuffer("RGBA", (w, hgt), canvas.buffer_rgba(), "raw", "RGBA", 0, 1)
            img = img.convert("RGB").quantize(colors=colors, method=PIL.Image.Quantize.MEDIANCUT)
            buf = io.BytesIO()
            img.save(buf, format="png", optimize=True)
            f["png"] = buf.getvalue()
