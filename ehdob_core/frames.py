"""Precomputed frames: the figure of the interactive-tuning chapter that works in the static book (no kernel).

A reader of the rendered HTML has no Python kernel, so live sliders cannot
re-simulate.  Instead, at build time, :func:`compute_frames` simulates the
paper's scheme (DOB+GSMC, with PID+DOB for comparison) on every point of a
grid — τ × q × a few k presets, the grid of :func:`ehdob_core.sliders.frame_values`
(the live dashboard's sliders have the same positions and readouts) — and
renders each point to a small PNG (two panels: tracking error and controller
output v, with the actuator range ±v_max).  :meth:`FrameSet.kernel_free_slider`
packs them into a :class:`ehdob_core.kernel_free.KernelFreeSlider` (one
self-contained HTML block: a slider per grid axis, the frame's image with its
own alt text, the frame's metrics, an amber box when a setting commands more
than the actuator can give); in a live Jupyter session the block shows a
one-line note instead, so no frames end up in a saved notebook.

:meth:`FrameSet.data` returns the settings and metrics of every frame (no
images), so tests can compare the precomputed frames with a direct
:func:`ehdob_core.simulate` call (:func:`frame_simulate_kwargs` gives the exact
arguments).
"""
from __future__ import annotations

import html
import io
import itertools
import math
from collections import OrderedDict
from dataclasses import dataclass, field

import PIL.Image
from matplotlib.figure import Figure
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.transforms import blended_transform_factory

from . import kernel_free, schemes, sliders
from .blas import single_blas_thread
from .errors import check_keywords
from .params import PAPER, PaperParams
from .plotting import ACTUATOR_COLOR, SCHEME_COLORS, SCHEME_LABELS, decimate_minmax, nice_limits
from .tuning import DASHBOARD_H, relevant_params, resolve_k, run_metrics, try_simulate

__all__ = ["DEFAULT_GRID", "AXIS_INFO", "FrameSet", "TuningFrames", "compute_frames", "frame_simulate_kwargs",
           "PAGE_BUDGET_BYTES"]

#: The default grid: 5 τ × 5 q × 3 k presets = 75 frames, picked from the frame grids of
#: :mod:`ehdob_core.sliders` (so every frame is a position of the live sliders and the
#: paper's τ and q are on the grid); k is the paper's gain and two pole placements.
DEFAULT_GRID: "OrderedDict[str, tuple]" = OrderedDict([
    ("tau", sliders.frame_values("tau", 5)),
    ("q", sliders.frame_values("q", 5)),
    ("k_preset", sliders.frame_values("k_preset")),
])


class _AxisInfo(dict):
    """name → (slider caption, value formatter), from :mod:`ehdob_core.sliders`."""

    def __missing__(self, name):
        sp = sliders.spec(name)
        return (sp.description, lambda v, sp=sp: sp.format(v, unit=False))

    def get(self, name, default=None):
        try:
            return self[name]
        except ValueError:
            return default


#: Axis name → (slider caption, value formatter): the live sliders' (:func:`ehdob_core.sliders.spec`).
#:
#: :meta hide-value:
AXIS_INFO = _AxisInfo()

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
        keys = ("index", "settings", "ok", "problems", "warnings", "metrics", "compare_metrics", "label", "text",
                "alt")
        return [{k: f[k] for k in keys} for f in self.frames]

    # ---------------------------------------------------------------- display
    def kf_axes(self) -> list:
        """The grid axes as :class:`ehdob_core.kernel_free.Axis` (the live sliders' caption, unit, readout)."""
        return [_axis(name, values) for name, values in self.axes.items()]

    def default_initial(self) -> dict:
        """The grid point nearest the paper's τ and q (and the first k), shown first."""
        initial = {}
        for name, values in self.axes.items():
            target = {"tau": PAPER.tau, "q": PAPER.q}.get(name)
            if target is None:
                initial[name] = values[0]
            else:
                initial[name] = min(values, key=lambda v: abs(math.log((v + 1e-9) / (target + 1e-9))))
        return initial

    def kernel_free_slider(self, initial: dict | None = None, title: str | None = None,
                           budget_bytes: int = PAGE_BUDGET_BYTES) -> "TuningFrames":
        """The frames as one kernel-free block (:class:`TuningFrames`, a :class:`~ehdob_core.kernel_free.KernelFreeSlider`).

        ``initial``: grid values of the frame shown first (default
        :meth:`default_initial`).  Each frame carries its own alt text and, under
        the image, its metrics and (amber) the actuator warnings.
        """
        if any(f.get("png") is None for f in self.frames):
            raise ValueError("these frames were computed with render=False; no images to embed")
        initial = self.default_initial() if initial is None else dict(initial)
        self.index_of(**initial)                        # every axis given, every value on the grid
        kf_frames = [kernel_free.Frame(f["png"], alt=f["alt"], html=f["html"]) for f in self.frames]
        cap_title = title or (f"{SCHEME_LABELS[self.scheme]} on the paper's scenario: move the sliders "
                              "(precomputed frames, no kernel needed)")
        return TuningFrames(self.kf_axes(), kf_frames, title=cap_title, initial=initial,
                            note="Precomputed frames: no kernel needed. In Jupyter, the live dashboard of this "
                                 "chapter responds to any setting.", budget_bytes=budget_bytes)

    def html(self, initial: dict | None = None, title: str | None = None) -> str:
        """The HTML of :meth:`kernel_free_slider` (one self-contained block; no external resources)."""
        return self.kernel_free_slider(initial=initial, title=title).html

    def _repr_mimebundle_(self, include=None, exclude=None):
        return self.kernel_free_slider()._repr_mimebundle_(include, exclude)


class TuningFrames(kernel_free.KernelFreeSlider):
    """The kernel-free block of the tuning frames; in a live Jupyter session a note that points at the dashboard."""

    live_note = ("The precomputed (kernel-free) version of this figure is shown in the rendered book; here the "
                 "live dashboard further down does the same with any setting.")

    def _repr_html_(self) -> str:
        if kernel_free.in_live_jupyter():
            return (f'<p class="ehdob-kf-live-note" style="font-size:90%;color:#4a4a4a">'
                    f'{html.escape(self.live_note)}</p>')
        return self.html

    def _repr_mimebundle_(self, include=None, exclude=None):
        if kernel_free.in_live_jupyter():
            return {"text/html": self._repr_html_(), "text/plain": self.live_note}
        return super()._repr_mimebundle_(include, exclude)


def _axis(name: str, values) -> kernel_free.Axis:
    try:
        return sliders.frame_axis(name, values)
    except ValueError:                     # a PaperParams field without a slider spec
        return kernel_free.Axis(name=name, label=name, values=tuple(values))


# ---------------------------------------------------------------------------
# computing and rendering
# ---------------------------------------------------------------------------
def _label(settings: dict) -> str:
    """The settings as the kernel-free status line says them ("τ = 15 ms, switching gain q = 0.5 V, k = …")."""
    parts = []
    for name, value in settings.items():
        ax = _axis(name, (value,))
        parts.append(f"{ax.label} = {ax.valuetext(0)}")
    return ", ".join(parts)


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


_WARN_STYLE = (f"border-left:5px solid #d97706;background:#fff7e6;color:#5c3b00;padding:2px 8px;"
               "margin:.3em 0 0 0;font-family:inherit")
_PROBLEM_STYLE = "border-left:5px solid #b00020;background:#fdecee;color:#5c0010;padding:2px 8px;margin:.3em 0 0 0"


def _body_html(text: str, warnings: list, ok: bool) -> str:
    """The text under a frame as trusted HTML: the metrics, then one amber line per actuator warning.

    Its ``textContent`` is the frame's ``text`` (``metrics`` + ``"\\n⚠ " + warning`` per warning).
    """
    style = "" if ok else f' style="{_PROBLEM_STYLE}"'
    body = f'<span class="ehdob-frame-text"{style}>{html.escape(text)}</span>'
    for w in warnings:
        body += f'\n<span class="ehdob-frame-warning" style="display:block;{_WARN_STYLE}">{html.escape("⚠ " + w)}</span>'
    return body


def _alt(scheme, compare, settings, m, cm, problems, v_max) -> str:
    where = _label(settings)
    if m is None:
        return (f"Two time plots over the window for {SCHEME_LABELS[scheme]} at {where}: not simulated, "
                f"a message says why ({'; '.join(problems)[:160]}).")
    beyond = (f", beyond the actuator range ±{v_max:g} V" if m["max_v"] > v_max else
              f", within the actuator range ±{v_max:g} V")
    cmp_txt = "" if cm is None else f", with {SCHEME_LABELS[compare]} dashed (RMS {cm['rms_e']:.3g} deg)"
    return (f"Two time plots for {SCHEME_LABELS[scheme]} at {where}. Left: the tracking error, RMS "
            f"{m['rms_e']:.3g} deg, largest {m['max_e']:.3g} deg{cmp_txt}. Right: the controller output v, "
            f"up to {m['max_v']:.3g} V{beyond}.")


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
        main = _text(scheme, compare, m, cm, problems, h)
        text = main + "".join(f"\n⚠ {w}" for w in warnings)
        fs.frames.append(dict(index=tuple(index), settings=settings, ok=res is not None, problems=problems,
                              warnings=warnings, metrics=m, compare_metrics=cm, label=_label(settings),
                              text=text, html=_body_html(main, warnings, res is not None),
                              alt=_alt(scheme, compare, settings, m, cm, problems, kw["params"].v_max),
                              arrays=arrays, png=None))
    if render:
        _render_all(fs, dpi=dpi, figsize=figsize, colors=colors, v_max=params.v_max)
    return fs


def _render_all(fs: FrameSet, *, dpi, figsize, colors, v_max):
    fig = Figure(figsize=figsize, dpi=dpi)
    FigureCanvasAgg(fig)
    ax_e, ax_v = fig.subplots(1, 2)
    fig.subplots_adjust(left=0.08, right=0.99, top=0.80, bottom=0.17, wspace=0.25)
    col = SCHEME_COLORS[fs.scheme]
    (l_cmp,) = ax_e.plot([], [], color="0.55", lw=1.0, ls="--",
                         label=SCHEME_LABELS[fs.compare] if fs.compare else "")
    (l_e,) = ax_e.plot([], [], color=col, lw=1.2, label=SCHEME_LABELS[fs.scheme])
    (l_v,) = ax_v.plot([], [], color=col, lw=0.8)
    ax_e.set_title(r"tracking error $e = y_d - y$", fontsize=9, y=1.0)
    ax_v.set_title(f"controller output v ({SCHEME_LABELS[fs.scheme]})", fontsize=9, y=1.0)
    ax_e.set_ylabel("e (deg)", fontsize=8.5)
    ax_v.set_ylabel("v (V)", fontsize=8.5)
    # the actuator range ±v_max (the book's assumption, PaperParams.v_max): amber, in view whenever v leaves it
    for sign in (1, -1):
        ax_v.axhline(sign * v_max, color=ACTUATOR_COLOR, lw=1.0, ls="--")
    on_line = blended_transform_factory(ax_v.transAxes, ax_v.transData)     # x in axes, y in volts
    ax_v.text(0.99, v_max, f"actuator range ±{v_max:g} V", transform=on_line, ha="right", va="bottom",
              fontsize=7.5, color=ACTUATOR_COLOR, clip_on=True)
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
