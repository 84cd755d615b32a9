"""An ipywidgets dashboard for tuning τ, q, k, φ, the reference and the scheme set.

:class:`TuningDashboard` simulates the selected schemes with
:func:`ehdob_core.simulate` and draws, in one matplotlib figure whose four axes
are created once and updated in place (``Line2D.set_data``):

* the tracking error e = y_d − y,
* the controller output v (Eq. (19): v = u − d̂ with a DOB),
* the equivalent disturbance d against its estimate d̂ (DOB schemes),
* the switching function s of Eq. (9) (GSMC schemes),

plus a metrics table (RMS and max of e, total variation of v, switching rate,
max |d̃| against q, ‖QΔ‖∞) and a status line.

The update logic is the plain method :meth:`TuningDashboard.update`; it needs
no display (the figure is a bare :class:`matplotlib.figure.Figure` on the Agg
canvas, rendered to PNG bytes), so tests and ``benchmarks/bench_dashboard.py``
drive it headless.  The widgets (built on first display, or by :attr:`ui`)
only read their values into :meth:`update` and show its PNG in an
``ipywidgets.Image``: re-encoding one PNG per update is the fastest redraw that
works the same in classic Jupyter, JupyterLab and the static book (where the
widgets render from their embedded state but no longer respond: there is no
kernel).

Settings the theory says are unsafe never produce a blown-up plot, and never
raise out of a widget callback: the scheme concerned is left out of the plot
and the status says why —

* DOB schemes: the small-gain test of the inner loop fails,
  ‖QΔ‖∞ ≥ 1 (:func:`ehdob_core.dob.small_gain_margin`) — increase τ or reduce
  the model error;
* GSMC schemes: Theorem 1's condition (1) fails, A_n − b_n k not Hurwitz
  (:func:`ehdob_core.gsmc.check_theorem1`);
* any scheme: the simulator rejects the settings (``ValueError``, e.g. a
  sample time Ts too long for the gains, or a bad parameter) or the run
  diverges (:class:`ehdob_core.SimulationDiverged`).

These are the findings of the one check path, :func:`ehdob_core.checks.check`,
which :func:`ehdob_core.tuning.try_simulate` runs through
:func:`ehdob_core.simulate`.  ``force=True`` only notes a failed *sufficient*
test (the small-gain test) instead of refusing the run (the simulator's own
checks remain), to show that a failed sufficient condition need not mean
instability.

The settings, k presets, metrics and ``try_simulate`` live in
:mod:`ehdob_core.tuning` (no widgets), the colours, labels, limits and the
decimator in :mod:`ehdob_core.plotting`; this module holds the figure
(:class:`DashboardView`), the HTML views and the widgets.

Integration step: the dashboard simulates with ``h = 1e-4`` s by default
(:data:`DASHBOARD_H`, fixed here so that the dashboard stays fast whatever the
simulator's default :data:`ehdob_core.simulate.DEFAULT_H` becomes).  The loop is
discretised exactly between switching instants, so e, v, d, d̂ and s hardly
depend on h; the chattering measures of a relay (total variation of v,
switching rate) do — with ``switch="sgn"`` the relay switches at the step rate
— and are reported with the step they were computed at.
"""

from __future__ import annotations

import html
import io
import time
import traceback
from collections import OrderedDict

import numpy as np
import PIL.Image
from matplotlib.figure import Figure
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.lines import Line2D
from matplotlib.patches import Rectangle
from matplotlib.text import Text
from matplotlib.transforms import Bbox, IdentityTransform, blended_transform_factory

from . import kernel_free, schemes, sliders
from .options import check_keywords
from .params import PAPER, PaperParams
from .plotting import (ACTUATOR_COLOR, SCHEME_COLORS, SCHEME_LABELS, TextPixels, TextStamps, decimate_minmax,
                       nice_limits)
from .simulate import DEFAULT_H, SCHEMES, simulate, single_blas_thread
from .tuning import (DASHBOARD_H, DEFAULT_SETTINGS, K_PRESETS, UNSTABLE_K, format_pole, invalid_setting,
                     poles_from_settings, relevant_params, resolve_k, run_metrics, safety_problems,
                     settings_params, sliding_poles, try_simulate)

__all__ = [
    "DASHBOARD_H", "DEFAULT_SETTINGS", "K_PRESETS", "SCHEME_LABELS", "SCHEME_COLORS", "TuningDashboard",
    "DashboardView", "decimate_minmax", "run_metrics", "resolve_k", "poles_from_settings", "safety_problems",
    "single_blas_thread", "UNSTABLE_K", "settings_text", "status_html", "metrics_html",
]


def _fmt(x, fmt: str = "g") -> str:
    """``format(float(x), fmt)``, or ``repr(x)`` for a value that is not a number."""
    try:
        return format(float(x), fmt)
    except (TypeError, ValueError):
        return repr(x)


# ---------------------------------------------------------------------------
# the figure
# ---------------------------------------------------------------------------
class DashboardView:
    """The dashboard's figure: four axes built once, lines updated in place, PNG by blitting.

    ``lines[scheme][signal]`` are the :class:`~matplotlib.lines.Line2D` of
    each scheme; :meth:`draw` updates them and returns the PNG bytes;
    ``full_redraws`` counts the full renders, ``partial_redraws`` the
    backgrounds made by drawing again only the axes whose limits changed (the
    rest are blits).
    """

    # mathtext, not combining characters: the figure font draws "d̂" as a plain d
    _TITLES = dict(e=r"tracking error $e = y_d - y$", v=r"controller output $v$",
                   d=r"disturbance $d$ (solid) and estimate $\hat d$ (dashed)", s=r"switching function $s$, Eq. (9)")
    _YLABELS = dict(e=r"$e$ (deg)", v=r"$v$ (V)", d=r"$d$, $\hat d$ (V)", s="s (deg)")
    _HINTS = dict(d="no DOB scheme shown", s="no GSMC scheme shown", e="nothing to show", v="nothing to show")
    #: y-limit hysteresis: the limits stay while the data fill at least this share of them (a slider move
    #: then reuses the cached background: a blit instead of a full draw, whose text costs most of an update)
    KEEP_FILL = 0.3
    #: headroom (share of the data's span) added when the data outgrow the limits
    GROW_MARGIN = 0.25
    #: rendered backgrounds kept (keyed by limits, window and shown schemes): moving a slider back and forth
    #: finds its earlier background again
    BACKGROUNDS = 8

    def __init__(self, figsize=(9.6, 6.4), dpi: int = 72, png_compress_level: int = 1, v_max: float = PAPER.v_max):
        fig = Figure(figsize=figsize, dpi=dpi)
        FigureCanvasAgg(fig)
        axs = fig.subplots(2, 2, sharex=True)
        fig.subplots_adjust(left=0.08, right=0.985, top=0.89, bottom=0.13, hspace=0.3, wspace=0.22)
        self.fig, self.dpi, self.png_compress_level = fig, dpi, int(png_compress_level)
        self.axes = dict(e=axs[0, 0], v=axs[0, 1], d=axs[1, 0], s=axs[1, 1])
        # Fixed title/label positions and few ticks: matplotlib's automatic title and
        # label placement measures every tick label on every draw, and text is most
        # of the cost of a redraw.
        for key, ax in self.axes.items():
            ax.set_title(self._TITLES[key], fontsize=10, y=1.0)
            ax.set_ylabel(self._YLABELS[key])
            ax.yaxis.set_label_coords(-0.1, 0.5)
            ax.locator_params(nbins=5)
            ax.tick_params(labelsize=8.5)
            ax.grid(True, alpha=0.3)
        for key in ("d", "s"):
            self.axes[key].set_xlabel("t (s)")
            self.axes[key].xaxis.set_label_coords(0.5, -0.11)
        # the actuator range ±v_max (PaperParams.v_max, the book's assumption), in view whenever v leaves it
        ax_v = self.axes["v"]
        for sign in (1, -1):
            ax_v.axhline(sign * v_max, color=ACTUATOR_COLOR, lw=1.0, ls="--")
        ax_v.text(0.99, v_max, f"actuator range ±{v_max:g} V", ha="right", va="bottom", fontsize=8,
                  color=ACTUATOR_COLOR, clip_on=True, transform=blended_transform_factory(ax_v.transAxes,
                                                                                         ax_v.transData))
        self.lines = {sch: self._scheme_lines(sch) for sch in SCHEMES}
        self._empty_text = {key: ax.text(0.5, 0.5, "", transform=ax.transAxes, ha="center", va="center",
                                         color="0.4", fontsize=9) for key, ax in self.axes.items()}
        self._legend_handles = {sch: Line2D([], [], color=SCHEME_COLORS[sch], lw=2) for sch in SCHEMES}
        self._legend = None
        self._warn_text = fig.text(0.01, 0.005, "", ha="left", va="bottom", fontsize=8, color="#b00000")
        self._actuator_text = fig.text(0.99, 0.005, "", ha="right", va="bottom", fontsize=8, color=ACTUATOR_COLOR)
        self._dyn_texts = [self._warn_text, self._actuator_text, *self._empty_text.values()]
        self._bg = self._bg_key = None
        self._bgs: OrderedDict = OrderedDict()
        self._legend_for: tuple | None = None
        self._stamps = TextStamps(fig.canvas)
        self._text_pixels = TextPixels(fig.canvas)
        self._ax_boxes = None             # each axes' area (tight bbox) in the current background
        self.full_redraws = 0
        self.partial_redraws = 0          # backgrounds made by drawing only the axes whose limits changed

    def _scheme_lines(self, sch) -> dict:
        col, info = SCHEME_COLORS[sch], schemes.get(sch)
        lines = dict(e=self.axes["e"].plot([], [], color=col, lw=1.1)[0],
                     v=self.axes["v"].plot([], [], color=col, lw=0.8)[0])
        if info.has_dob:
            lines["d"] = self.axes["d"].plot([], [], color=col, lw=1.1)[0]
            lines["d_hat"] = self.axes["d"].plot([], [], color=col, lw=1.1, ls="--")[0]
        if info.has_switching_function:
            lines["s"] = self.axes["s"].plot([], [], color=col, lw=0.9)[0]
        return lines

    def _set_lines(self, shown, entries) -> dict:
        """Put the decimated traces of the shown schemes on their lines; the y-data per axis."""
        data = {key: [] for key in self.axes}
        for sch, L in self.lines.items():
            arr = entries[sch]["arrays"] if sch in shown else None
            for name, line in L.items():
                if arr is not None and name in arr:
                    line.set_data(*arr[name])
                    data["d" if name == "d_hat" else name].append(arr[name][1])
                else:
                    line.set_data([], [])
        return data

    def _set_limits(self, data, T) -> list:
        limits = []
        for key, ax in self.axes.items():
            lo, hi = nice_limits(data[key])
            plo, phi_ = ax.get_ylim()
            # hysteresis: keep the current limits while the data fill most of them,
            # so small slider moves reuse the cached background
            if self._bg is not None and plo <= lo and hi <= phi_ and (hi - lo) >= self.KEEP_FILL * (phi_ - plo):
                lo, hi = plo, phi_
            elif self._bg is not None and (lo < plo or hi > phi_):
                lo, hi = nice_limits(data[key], margin=self.GROW_MARGIN)     # growing: leave headroom
            if ax.get_xlim() != (0.0, T):
                ax.set_xlim(0.0, T)
            if (lo, hi) != (plo, phi_):
                ax.set_ylim(lo, hi)
            limits.append((lo, hi))
        return limits

    def draw(self, T: float, entries: dict, problems: dict, actuator: dict | None = None) -> bytes:
        """Update the lines in place and render the PNG (``entries``: scheme → try_simulate entry).

        ``actuator``: scheme → peak |v| of the shown schemes whose command goes
        beyond ±v_max; listed in amber under the figure.

        The static part of the figure (axes, ticks, labels, titles, legend) is
        rendered once and cached; while the rounded axis limits and the set of
        shown schemes stay the same, an update only restores that background and
        draws the lines and the two status texts on it (blitting).  Text is most
        of the cost of a full matplotlib draw.
        """
        shown = [s for s in SCHEMES if s in entries and entries[s]["ok"]]
        limits = self._set_limits(self._set_lines(shown, entries), T)
        need = dict(d=[s for s in shown if schemes.get(s).has_dob], e=shown, v=shown,
                    s=[s for s in shown if schemes.get(s).has_switching_function])
        for key, txt in self._empty_text.items():
            txt.set_text("" if need[key] else self._HINTS[key])
        warn = [f"{SCHEME_LABELS.get(s, s)} not shown: {msgs[0][:110]}" for s, msgs in problems.items()]
        self._warn_text.set_text("\n".join(warn[:3]))
        self._actuator_text.set_text("\n".join(
            f"⚠ {SCHEME_LABELS.get(s, s)}: |v| up to {v:.3g} V, beyond the actuator range"
            for s, v in list((actuator or {}).items())[:3]))
        self._render((tuple(limits), T, tuple(shown)), shown)
        return self._png()

    def _render(self, bg_key, shown):
        canvas = self.fig.canvas
        dynamic = [ln for L in self.lines.values() for ln in L.values()] + self._dyn_texts
        if (self._bg is None or self._bg_key != bg_key) and bg_key in self._bgs:
            self._bgs.move_to_end(bg_key)
            (self._bg, boxes), self._bg_key = self._bgs[bg_key], bg_key
            self._ax_boxes = dict(boxes)
            self._set_legend(shown)          # the figure's own state matches the restored picture
        if self._bg is None or self._bg_key != bg_key:
            for a in dynamic:
                a.set_visible(False)
            try:
                if not self._redraw_changed_axes(bg_key):
                    self._full_draw(shown)
            finally:
                for a in dynamic:
                    a.set_visible(True)
            self._bg, self._bg_key = canvas.copy_from_bbox(self.fig.bbox), bg_key
            self._bgs[bg_key] = (self._bg, dict(self._ax_boxes))
            while len(self._bgs) > self.BACKGROUNDS:
                self._bgs.popitem(last=False)
        else:
            canvas.restore_region(self._bg)
        for a in dynamic:
            if not isinstance(a, Text):
                self.fig.draw_artist(a)
            elif a.get_text():
                self._text_pixels.draw(a)        # the status texts: kept pixels while they read the same

    def _full_draw(self, shown) -> None:
        self._set_legend(shown)
        # the titles (mathtext) and the legend's labels from their kept pixels: they never move (not the
        # axis labels: new tick labels come within a pixel of them, and the stamps would fall back)
        static = [ax.title for ax in self.axes.values()] + (self._legend.get_texts() if self._legend else [])
        self._stamps.full_draw(static, key=tuple(shown))
        renderer = self.fig.canvas.get_renderer()
        self._ax_boxes = {key: ax.get_tightbbox(renderer) for key, ax in self.axes.items()}
        self.full_redraws += 1

    def _redraw_changed_axes(self, bg_key) -> bool:
        """Same window and schemes, new y-limits on some axes: draw only those axes again, on the background.

        A slider move usually changes one axis (the switching function's, most
        often): erasing that axes' area and drawing it alone costs about a
        quarter of a full draw.  Returns False (a full draw is needed) when the
        window or the schemes changed, when every axis changed, or when an
        axes' old or new area would touch another axes or the legend.
        """
        old = self._bg_key
        if self._bg is None or old is None or old[1:] != bg_key[1:] or self._ax_boxes is None:
            return False
        changed = [key for key, lo, ln in zip(self.axes, old[0], bg_key[0]) if lo != ln]
        if not changed or len(changed) == len(self.axes):
            return False
        renderer = self.fig.canvas.get_renderer()
        new_boxes = {key: self.axes[key].get_tightbbox(renderer) for key in changed}
        areas = {key: Bbox.union([self._ax_boxes[key], new_boxes[key]]).padded(2) for key in changed}
        others = [self._ax_boxes[k] for k in self.axes if k not in changed]
        if self._legend is not None:
            others.append(self._legend.get_window_extent(renderer))
        if any(a.overlaps(o) for a in areas.values() for o in others) or \
                any(a.overlaps(b) for k, a in areas.items() for m, b in areas.items() if k < m):
            return False
        self.fig.canvas.restore_region(self._bg)
        for key in changed:
            a = areas[key]
            eraser = Rectangle((a.x0, a.y0), a.width, a.height, transform=IdentityTransform(),
                               facecolor=self.fig.get_facecolor(), edgecolor="none", antialiased=False)
            eraser.set_figure(self.fig)
            eraser.draw(renderer)
            title = self.axes[key].title           # mathtext: stamped from its kept pixels when it can be
            title.set_visible(False)
            try:
                self.fig.draw_artist(self.axes[key])
            finally:
                title.set_visible(True)
            if not self._stamps.restore(title, key=bg_key[2]):
                self.fig.draw_artist(title)
        self._ax_boxes.update(new_boxes)
        self.partial_redraws += 1
        return True

    def _set_legend(self, shown) -> None:
        if self._legend is not None and self._legend_for == tuple(shown):
            return
        if self._legend is not None:
            self._legend.remove()
            self._legend = None
        if shown:
            self._legend = self.fig.legend([self._legend_handles[s] for s in shown],
                                           [SCHEME_LABELS[s] for s in shown], loc="upper center",
                                           bbox_to_anchor=(0.5, 1.0), ncol=len(shown), fontsize=9,
                                           borderaxespad=0.2, frameon=False)
        self._legend_for = tuple(shown)

    def book_png(self, dpi: float = 110) -> bytes:
        """The current figure fully drawn at ``dpi`` (for a static page: sharper than the live 72 dpi)."""
        buf = io.BytesIO()
        self.fig.savefig(buf, format="png", dpi=dpi)
        self._bg = self._bg_key = None           # savefig redrew the canvas: the next update draws in full
        self._bgs.clear()
        self._stamps.clear()
        self._text_pixels.clear()
        self._ax_boxes = None
        return buf.getvalue()

    def _png(self) -> bytes:
        w, h = self.fig.canvas.get_width_height()
        img = PIL.Image.frombuffer("RGBA", (w, h), self.fig.canvas.buffer_rgba(), "raw", "RGBA", 0, 1)
        buf = io.BytesIO()
        img.convert("RGB").save(buf, format="png", compress_level=self.png_compress_level)
        return buf.getvalue()


# ---------------------------------------------------------------------------
# HTML views
# ---------------------------------------------------------------------------
def settings_text(st: dict) -> str:
    """One line summarising the settings that shape the plot."""
    def g(name, fmt="g"):
        return _fmt(st[name], fmt)
    tsd = "continuous controller" if st["Ts"] is None else f"Ts = {g('Ts')} s"
    sw = st["switch"] if st["switch"] != "sat" else f"sat, φ = {g('phi', '.3g')}"
    return (f"τ = {g('tau', '.4g')} s, q = {g('q', '.3g')} V, switch = {sw}, {tsd}, reference "
            f"{g('amplitude')} deg at {g('frequency')} Hz, window {g('t_final')} s, h = {g('h')} s")


def _status_box(out: dict) -> str:
    if out["problems"]:
        items = "".join(f"<li><b>{html.escape(SCHEME_LABELS.get(s, s))}</b>: {html.escape(m)}</li>"
                        for s, msgs in out["problems"].items() for m in msgs)
        return ('<div class="ehdob-dash-warning" style="border-left:5px solid #d97706;background:#fff7e6;'
                'padding:6px 10px;margin:4px 0;color:#5c3b00">'
                '<b>&#9888; Unsafe or invalid settings: these schemes are not plotted.</b>'
                f'<ul style="margin:4px 0 0 0">{items}</ul></div>')
    if out.get("k") is None:
        return '<div class="ehdob-dash-ok" style="color:#4a4a4a">no scheme selected</div>'
    poles = ", ".join(format_pole(complex(p)) for p in np.sort_complex(out["sliding_poles"]))
    return (_actuator_box(out) + '<div class="ehdob-dash-ok" style="border-left:5px solid #2e7d32;background:#eef7ee;'
            'padding:6px 10px;margin:4px 0;color:#1b4d1e">'
            f'&#10003; {html.escape(out["message"])}. k = [{", ".join(f"{x:.4g}" for x in out["k"])}] '
            f'({html.escape(out["k_label"])}); sliding poles eig(A<sub>n</sub> − b<sub>n</sub>k): {poles}'
            f' &nbsp;<span style="color:#4a4a4a" data-update-ms="{out["timing"].get("total", 0) * 1e3:.1f}">'
            f'({out["timing"].get("total", 0) * 1e3:.0f} ms)</span></div>')


def _actuator_box(out: dict) -> str:
    """An amber box for the schemes that are plotted but command more than the actuator can give."""
    items = "".join(f"<li><b>{html.escape(SCHEME_LABELS.get(s, s))}</b>: {html.escape(m)}</li>"
                    for s, msgs in out.get("warnings", {}).items() for m in msgs)
    if not items:
        return ""
    return ('<div class="ehdob-dash-actuator" style="border-left:5px solid #d97706;background:#fff7e6;'
            'padding:6px 10px;margin:4px 0;color:#5c3b00"><b>&#9888; Beyond the actuator: plotted, but a real '
            f'servo valve could not follow.</b><ul style="margin:4px 0 0 0">{items}</ul></div>')


def status_html(out: dict) -> str:
    """The status line of an update (:meth:`TuningDashboard.update`) as HTML: a warning box when something is not shown."""
    text = html.escape(settings_text(out["settings"]))
    return f'<div class="ehdob-dash-settings" style="color:#444">{text}</div>' + _status_box(out)


def _metrics_row(name, m, sg_txt, q, cell) -> str:
    dt = "—" if m["max_d_tilde"] is None else f"{m['max_d_tilde']:.3g} vs {q:.3g}"
    vals = [f"{m['rms_e']:.4g}", f"{m['max_e']:.4g}", f"{m['rms_e_late']:.4g}", f"{m['tv_v']:.4g}",
            f"{m['max_v']:.4g}", f"{m['switching_rate']:.4g}", dt, sg_txt]
    return f"<tr><td style='padding:2px 8px'>{name}</td>" + "".join(f"<td {cell}>{v}</td>" for v in vals) + "</tr>"


def metrics_html(out: dict) -> str:
    """The metrics table of an update (one row per selected scheme) and the notes, as HTML."""
    st = out["settings"]
    cell = 'style="padding:2px 8px;text-align:right"'
    head = ("<tr><th style='text-align:left'>scheme</th><th>RMS e (deg)</th><th>max |e| (deg)</th>"
            "<th>RMS e, 2nd half (deg)</th><th>TV(v) (V)</th><th>max |v| (V)</th>"
            "<th>switching rate (1/s)</th><th>max |d̃| (V) vs q</th><th>‖QΔ‖<sub>∞</sub></th></tr>")
    rows, notes = [], []
    for sch in st["schemes"]:
        name = html.escape(SCHEME_LABELS.get(sch, sch))
        m, sg = out["metrics"].get(sch), out["small_gain"].get(sch)
        sg_txt = "—" if sg is None else f"{sg:.3f}"
        notes += [f"<li><b>{name}</b>: {html.escape(n)}</li>" for n in out["notes"].get(sch, [])]
        if m is None:
            why = "; ".join(out["problems"].get(sch, ["not simulated"]))
            rows.append(f'<tr style="color:#a33"><td>{name}</td><td colspan="7" style="padding:2px 8px">'
                        f'not shown: {html.escape(why[:140])}</td><td {cell}>{sg_txt}</td></tr>')
        else:
            rows.append(_metrics_row(name, m, sg_txt, st["q"], cell))
    ts_note = "" if st["Ts"] is None else f" with the controller sampled at Ts = {_fmt(st['Ts'])} s"
    notes_html = f'<ul style="font-size:85%;margin:4px 0">{"".join(notes)}</ul>' if notes else ""
    return ('<table class="ehdob-dash-metrics" style="border-collapse:collapse;font-size:90%">'
            f"{head}{''.join(rows)}</table>{notes_html}"
            f'<div style="font-size:80%;color:#4a4a4a">chattering measures (TV, switching rate) computed '
            f'at the integration step h = {_fmt(st["h"])} s{ts_note}; with switch = sgn they scale with 1/h. '
            "Theorem 1 asks q &gt; |d̃| (condition (2)).</div>")


# ---------------------------------------------------------------------------
# the widgets (built on first display)
# ---------------------------------------------------------------------------
#: Width of a control (caption included: ``sliders.widget`` gives the caption the room it needs).
_CONTROL_WIDTH = "440px"


def _gsmc_controls(W, st) -> dict:
    """Controls of the GSMC tab: q, the k preset and its pole / LQR / manual settings, switch, φ.

    Every slider and drop-down with a spec in :mod:`ehdob_core.sliders` is built from it (one source
    for ranges, positions, readouts and units); only the manual k entries and the switch have none.
    """
    names = ("q", "pole_omega", "pole_zeta", "pole_p3", "lqr_q1", "lqr_q2", "lqr_q3", "lqr_r", "phi")
    w = {name: sliders.widget(name, st[name], width=_CONTROL_WIDTH) for name in names}
    w["k_preset"] = sliders.widget("k_preset", st["k_preset"], width="520px")
    for i in (1, 2, 3):
        w[f"k{i}"] = W.FloatText(value=st[f"k{i}"], description=f"k{i}", layout=W.Layout(width="200px"),
                                 style={"description_width": "30px"})
    w["switch"] = W.ToggleButtons(options=[("sgn", "sgn"), ("sat(s/φ)", "sat"), ("eq (ideal)", "eq")],
                                  value=st["switch"], description="switch", style={"description_width": "initial"})
    return w


def _h_label(h: float) -> str:
    text = f"{h * 1e3:g} ms" if h >= 1e-4 else f"{h * 1e6:g} µs"
    return text + (" (simulator default)" if h == DEFAULT_H else "")


def _scenario_controls(W, st) -> dict:
    """τ, the reference, the window, the sample time, the step and the actual plant (specs of :mod:`ehdob_core.sliders`)."""
    names = ("tau", "amplitude", "frequency", "t_final", "Ts", "K_a", "omega_h", "xi_h")
    w = {name: sliders.widget(name, st[name], width=_CONTROL_WIDTH) for name in names}
    steps = sorted({DASHBOARD_H, DEFAULT_H, 2e-5, float(st["h"])}, reverse=True)
    w["h"] = W.Dropdown(options=[(_h_label(h), h) for h in steps], value=float(st["h"]),
                        description="integration step h", style={"description_width": "initial"},
                        layout=W.Layout(width=_CONTROL_WIDTH))
    w["force"] = W.Checkbox(value=bool(st["force"]), description="simulate even if a sufficient test fails",
                            indent=False, layout=W.Layout(width=_CONTROL_WIDTH))
    return w


def _tabs(W, w, boxes):
    """The four tabs: GSMC, DOB, reference, model error."""
    gsmc_box = W.VBox([w["q"], w["k_preset"], boxes["poles"], boxes["lqr"], boxes["manual"], w["switch"], w["phi"]])
    dob_box = W.VBox([w["tau"], W.HTML("<small>robustness of the inner loop: small-gain test "
                                       "‖QΔ‖<sub>∞</sub> &lt; 1 with "
                                       "Δ = (G<sub>p</sub> − G<sub>n</sub>)/G<sub>n</sub></small>")])
    scen_box = W.VBox([w["amplitude"], w["frequency"], w["t_final"], w["Ts"], w["h"]])
    plant_box = W.VBox([W.HTML("<small>the actual plant of Eq. (1); the nominal model (Eq. (6)) stays "
                               "the paper's, so these set the model error Δ</small>"),
                        w["K_a"], w["omega_h"], w["xi_h"], w["force"]])
    tabs = W.Tab(children=[gsmc_box, dob_box, scen_box, plant_box])
    for i, title in enumerate(["GSMC", "DOB", "reference", "model error"]):
        tabs.set_title(i, title)
    return tabs


# ---------------------------------------------------------------------------
# the dashboard
# ---------------------------------------------------------------------------
class TuningDashboard:
    """Sliders for τ, q, k, φ, switch, schemes and reference; plots and metrics.

    Parameters
    ----------
    params : PaperParams
        Base parameters (default the paper's); the settings override τ, q, k,
        the reference and the actual plant.
    max_points : int
        Points per plotted line after min/max decimation (default 800: 400
        min/max pairs, more than the ~300 pixel columns of an axes at 72 dpi
        and ~450 at the static page's 110 dpi, so a chattering band stays a band).
    figsize, dpi :
        Size of the rendered figure (inches, dots per inch).
    cache_size : int
        Simulations remembered (per scheme and the settings it depends on), so
        moving τ does not re-simulate PID or GSMC, and returning to a setting
        is instant.  0 disables the cache.
    **settings :
        Initial values of :data:`DEFAULT_SETTINGS`.

    Examples
    --------
    Headless (no display needed)::

        dash = TuningDashboard()
        out = dash.update(tau=0.03, q=1.0)
        out["status"], out["metrics"]["dob+gsmc"]["rms_e"]

    In Jupyter, end a cell with ``dash`` (or ``display(dash)``) to get the widgets.
    """

    settings_text = staticmethod(settings_text)
    status_html = staticmethod(status_html)
    metrics_html = staticmethod(metrics_html)

    def __init__(self, params: PaperParams = PAPER, *, max_points: int = 800, figsize=(9.6, 6.4),
                 dpi: int = 72, cache_size: int = 64, png_compress_level: int = 1, **settings):
        check_keywords("TuningDashboard()", settings, DEFAULT_SETTINGS, "setting")
        self.params = params
        self.settings = dict(DEFAULT_SETTINGS, **settings)
        self.max_points, self.dpi, self.cache_size = int(max_points), dpi, int(cache_size)
        self.view = DashboardView(figsize, dpi, png_compress_level, v_max=params.v_max)
        self._cache: OrderedDict = OrderedDict()
        self._ui = None
        self._busy = False
        self._rejected: list = []
        self.png: bytes = b""
        self.last: dict | None = None

    # the figure, for callers of earlier versions
    fig = property(lambda self: self.view.fig, doc="The matplotlib figure (Agg canvas).")
    lines = property(lambda self: self.view.lines, doc="scheme → signal → Line2D.")
    full_redraws = property(lambda self: self.view.full_redraws, doc="Full renders so far (the rest are blits).")
    partial_redraws = property(lambda self: self.view.partial_redraws,
                               doc="Backgrounds made by drawing only the axes whose limits changed.")

    # ---------------------------------------------------------------- core
    def _settings_with(self, settings: dict) -> dict:
        check_keywords("TuningDashboard.update()", settings, DEFAULT_SETTINGS, "setting")
        st = dict(self.settings)
        self._rejected = []
        for name, val in settings.items():
            why = invalid_setting(name, val)
            if why:                          # keep the previous value, report it (never raise)
                self._rejected.append(f"setting {name} {why}, got {val!r}; kept {st[name]!r}")
            else:
                st[name] = (val,) if name == "schemes" and isinstance(val, str) else val
        st["schemes"] = tuple(st["schemes"])
        st["Ts"] = None if st["Ts"] in (None, 0, 0.0) else st["Ts"]
        return st

    def simulate_kwargs(self, scheme: str, settings: dict | None = None) -> dict:
        """The keyword arguments of :func:`ehdob_core.simulate` the dashboard uses for ``scheme``.

        (The equivalent direct call is ``simulate(scheme, **kw)``; tests compare
        its metrics with the dashboard's.)
        """
        st = self._settings_with(settings or {})
        return self._sim_kwargs(scheme, settings_params(st, self.params), st)

    def _sim_kwargs(self, scheme, params, st) -> dict:
        has_s = schemes.get(scheme).has_switching_function
        switch = st["switch"] if has_s else "sgn"
        return dict(t_final=float(st["t_final"]), Ts=st["Ts"], switch=switch,
                    phi=float(st["phi"]) if (has_s and switch == "sat") else None,
                    h=float(st["h"]), params=relevant_params(scheme, params, self.params))

    def _run(self, scheme: str, params: PaperParams, st: dict) -> dict:
        """Simulate one scheme (or fetch it from the cache): dict(ok, problems, notes, metrics, arrays, small_gain)."""
        kw = self._sim_kwargs(scheme, params, st)
        key = (scheme, bool(st["force"]), tuple(sorted((n, v) for n, v in kw.items())))
        if key in self._cache:
            self._cache.move_to_end(key)
            return self._cache[key]
        entry = try_simulate(scheme, kw, force=bool(st["force"]), simulate=simulate)
        res = entry.pop("result")
        entry["arrays"] = self._decimated(res) if res is not None else None
        if self.cache_size > 0:
            self._cache[key] = entry
            while len(self._cache) > self.cache_size:
                self._cache.popitem(last=False)
        return entry

    def _decimated(self, res) -> dict:
        names = ["e", "v", "d"] + (["d_hat"] if res.d_hat is not None else []) + (["s"] if res.s is not None else [])
        return {name: decimate_minmax(res.t, getattr(res, name), self.max_points) for name in names}

    def update(self, **settings) -> dict:
        """Apply ``settings`` (keys of :data:`DEFAULT_SETTINGS`), simulate, redraw; never needs a display.

        Returns
        -------
        dict
            ``status`` ("ok" or "warning"), ``message`` (plain text, one line
            per problem), ``problems`` (scheme → list of reasons it is not
            shown), ``notes`` (scheme → remarks), ``metrics`` (scheme →
            :func:`run_metrics` dict, for the schemes shown), ``small_gain``
            (scheme → ‖QΔ‖∞ for DOB schemes), ``k`` and ``k_label``,
            ``sliding_poles`` (eig of A_n − b_n k), ``settings`` (all, after
            the update), ``timing`` (s: ``simulate``, ``draw``, ``total``).

        Raises
        ------
        TypeError
            Only for an unknown setting *name* (a programming error; with the
            closest valid names).  Unsafe or invalid *values* give
            ``status="warning"`` and a message.
        """
        with single_blas_thread():
            return self._update(settings)

    def _simulate_all(self, st, out) -> dict:
        """Run every selected scheme; fill ``out`` (problems, notes, metrics, k, poles); the entries."""
        entries = {}
        try:
            bad = [s for s in st["schemes"] if s not in SCHEMES]
            if bad:
                raise ValueError(f"unknown scheme(s) {bad}; valid: {', '.join(SCHEMES)}")
            k, k_label = resolve_k(st, self.params)
            params = settings_params(st, self.params)
        except (ValueError, TypeError, np.linalg.LinAlgError) as ex:
            for sch in st["schemes"] or ("all",):
                out["problems"][sch] = [f"invalid settings: {ex}"]
            return entries
        out.update(k=k, k_label=k_label, sliding_poles=sliding_poles(params))
        for sch in st["schemes"]:
            entries[sch] = entry = self._run(sch, params, st)
            for name in ("problems", "notes", "warnings"):
                if entry[name]:
                    out[name][sch] = list(entry[name])
            if entry["ok"]:
                out["metrics"][sch] = dict(entry["metrics"])
            if entry["small_gain"] is not None:
                out["small_gain"][sch] = entry["small_gain"]
        return entries

    def _update(self, settings: dict) -> dict:
        t0 = time.perf_counter()
        st = self._settings_with(settings)
        self.settings = st
        out = dict(status="ok", message="", problems={}, notes={}, warnings={}, metrics={}, small_gain={}, k=None,
                   k_label="", sliding_poles=None, settings=dict(st), timing={})
        entries = self._simulate_all(st, out)
        t1 = time.perf_counter()
        if out["problems"] or self._rejected:
            out["status"] = "warning"
            out["message"] = "\n".join(self._rejected + [f"{SCHEME_LABELS.get(s, s)} not shown: {msg}"
                                                         for s, msgs in out["problems"].items() for msg in msgs])
        elif not st["schemes"]:
            out["message"] = "no scheme selected"
        else:
            out["message"] = "all selected schemes simulated; no stability test failed"
        T = float(st["t_final"])
        beyond = {sch: m["max_v"] for sch, m in out["metrics"].items() if sch in out["warnings"]}
        self.png = self.view.draw(T if np.isfinite(T) and T > 0 else DEFAULT_SETTINGS["t_final"], entries,
                                  out["problems"], beyond)
        out["timing"] = dict(simulate=t1 - t0, draw=time.perf_counter() - t1, total=time.perf_counter() - t0)
        self.last = out
        if self._ui is not None:
            self._show(out)
        return out

    # ---------------------------------------------------------------- widgets
    @property
    def ui(self):
        """The ipywidgets layout (built on first use; then shows the current update)."""
        if self._ui is None:
            self._build_ui()
            self._on_change()
        return self._ui

    def _ipython_display_(self):
        """Live widgets in a Jupyter server; elsewhere (the book build, nbval) the figure as a picture.

        A static page cannot run the dashboard (no kernel), and ipywidgets' image has no alt
        text: the book shows the figure at the current settings as a plain PNG, which the
        chapter's cell declares as a numbered figure with caption and alt text.
        """
        from IPython.display import Image, display

        if kernel_free.in_live_jupyter():
            display(self.ui)
            display(sliders.live_page_fix())
        else:
            display(Image(self.book_png(), format="png"))

    def book_png(self, dpi: float = 110) -> bytes:
        """The figure at the current settings (updated first if needed) as a PNG at ``dpi``, for a static page."""
        if self.last is None:
            self.update()
        return self.view.book_png(dpi)

    def _build_ui(self):
        import ipywidgets as W

        st = self.settings               # sliders.widget: continuous_update=False (every change re-simulates)
        self._w = w = {**_gsmc_controls(W, st), **_scenario_controls(W, st)}
        self._scheme_boxes = {s: W.ToggleButton(value=s in st["schemes"], description=SCHEME_LABELS[s],
                                                layout=W.Layout(width="110px")) for s in SCHEMES}
        for s, b in self._scheme_boxes.items():
            b.style.text_color = SCHEME_COLORS[s]
        self._pole_box = W.VBox([w["pole_omega"], w["pole_zeta"], w["pole_p3"]])
        self._lqr_box = W.VBox([w["lqr_q1"], w["lqr_q2"], w["lqr_q3"], w["lqr_r"]])
        self._manual_box = W.HBox([w["k1"], w["k2"], w["k3"]])
        tabs = _tabs(W, w, dict(poles=self._pole_box, lqr=self._lqr_box, manual=self._manual_box))
        self._status, self._metrics = W.HTML(), W.HTML()
        px = f"{self.fig.get_figwidth() * self.dpi:.0f}px"
        self._image = W.Image(format="png", layout=W.Layout(width="100%", max_width=px))
        reset = W.Button(description="reset to the paper", layout=W.Layout(width="170px"))
        reset.on_click(self._reset)
        top = W.HBox([W.Label("schemes:"), *self._scheme_boxes.values(), reset])
        self._ui = W.VBox([top, tabs, self._status, self._image, self._metrics], layout=W.Layout(width="100%"))
        for widget in list(w.values()) + list(self._scheme_boxes.values()):
            widget.observe(self._on_change, names="value")
        self._sync_visibility()

    def _read_widgets(self) -> dict:
        st = {name: widget.value for name, widget in self._w.items()}
        st["Ts"] = None if not st["Ts"] else float(st["Ts"])
        st["schemes"] = tuple(s for s, b in self._scheme_boxes.items() if b.value)
        return st

    def _sync_visibility(self):
        kind = K_PRESETS[self._w["k_preset"].value][1]
        self._pole_box.layout.display = "" if kind == "poles" else "none"
        self._lqr_box.layout.display = "" if kind == "lqr-custom" else "none"
        self._manual_box.layout.display = "" if kind == "manual" else "none"
        self._w["phi"].disabled = self._w["switch"].value != "sat"

    def _reset(self, _button=None):
        self._busy = True
        try:
            for name, widget in self._w.items():
                val = DEFAULT_SETTINGS[name]
                widget.value = val
            for s, b in self._scheme_boxes.items():
                b.value = s in DEFAULT_SETTINGS["schemes"]
        finally:
            self._busy = False
        self._on_change()

    def _on_change(self, change=None):
        """Widget callback: never raises (an unexpected error is shown in the status box)."""
        if self._busy:
            return
        try:
            self._sync_visibility()
            self.update(**self._read_widgets())
        except Exception as ex:  # noqa: BLE001 - a callback must not raise
            tb = traceback.format_exc(limit=3)
            self._status.value = ('<div class="ehdob-dash-warning" style="border-left:5px solid #b00020;'
                                  'background:#fdecee;padding:6px 10px;color:#5c0010">'
                                  f'<b>&#9888; The update failed:</b> {html.escape(str(ex))}'
                                  f'<pre style="font-size:75%">{html.escape(tb)}</pre></div>')

    def _show(self, out):
        self._status.value = status_html(out)
        self._metrics.value = metrics_html(out)
        self._image.value = self.png
