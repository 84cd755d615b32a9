"""Fast live explorers of the DOB and GSMC chapters, and their kernel-free versions.

An explorer is one matplotlib figure, created once, whose lines are updated in
place (``Line2D.set_data``) and rendered to PNG bytes on the Agg canvas; the
static part of the figure (axes, ticks, labels, legend) is drawn once per set
of axis limits and blitted under the moving lines.  In Jupyter the PNG is shown
in an ``ipywidgets.Image`` next to the sliders of :mod:`ehdob_core.sliders`.

* :class:`DobTauExplorer` (the DOB chapter): Bode magnitudes of the Q-filter
  ``Q`` and ``1 − Q`` (Eq. (7)) and of the disturbance response ``G_DY``
  (Eq. (5)) against the bare plant, for one τ; the title gives the small-gain
  value ‖QΔ‖∞ and the observer's noise gain.  The frequency responses are
  evaluated on a fixed grid: ``G_p(jω)``, ``G_n(jω)`` once, ``Q(jω)`` per
  update, and ``G_DY`` from Eq. (5) (the DOB chapter checks that Eq. (5) equals the
  package's interconnected loop).  At small τ the frequency axis grows to
  100/τ so the Q-filter's roll-off stays in view.
* :class:`GsmcExplorer` (the GSMC chapter): the LQR weight q₁ (hence k, with the
  other weights of :data:`ehdob_core.gsmc.PAPER_LQR_Q`) and the switching gain
  q: the tracking error predicted by Eq. (18) and simulated on the paper's
  scenario, and the controller output v.  Simulations are cached (moving q
  back and forth costs nothing), the prediction is cached per q₁.

Every explorer has

* ``update(**values)`` — headless (tests, benchmarks); returns a dict with
  the values, the numbers shown, the alt text, the PNG and the timing;
* ``ui`` — the ipywidgets layout (sliders from :mod:`ehdob_core.sliders`);
* ``kernel_free()`` — the precomputed frames over the slider grid of
  :func:`ehdob_core.sliders.frame_values`, as a
  :class:`ehdob_core.kernel_free.KernelFreeSlider` for the static book.

Displaying an explorer (the last expression of a cell) shows the live widgets
in a Jupyter server and the kernel-free frames everywhere else (the book
build, nbval), so a chapter needs one short cell:
``explorers.dob_tau_explorer()``.
"""
from __future__ import annotations

import difflib
import html
import io
import math
import time
import warnings
from collections import OrderedDict

import numpy as np
import PIL.Image
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.ticker import NullLocator

from . import dob, gsmc, kernel_free, plant, plotting, schemes, sliders
from .sliders import live_page_fix
from .params import PAPER, PaperParams
from .reference import SineReference
from .simulate import SimulationDiverged, simulate, single_blas_thread

__all__ = ["Explorer", "DobTauExplorer", "GsmcExplorer", "dob_tau_explorer", "gsmc_explorer"]


# ---------------------------------------------------------------------------
# the common machinery
# ---------------------------------------------------------------------------
def _keep_limits(current, wanted, fill: float = 0.5):
    """Hysteresis: keep ``current`` while ``wanted`` fits inside and fills at least ``fill`` of it."""
    (clo, chi), (wlo, whi) = current, wanted
    if clo <= wlo and whi <= chi and (whi - wlo) >= fill * (chi - clo):
        return current
    return wanted


class Explorer:
    """Base class: a figure created once, blitted updates, PNG bytes, widgets, kernel-free frames.

    ``view="image"`` shows the PNG in an ``ipywidgets.Image`` (the default: one
    message per update, the browser swaps the image's source); ``view="output"``
    displays it in an ``ipywidgets.Output`` instead (clear + display, as
    ``ipywidgets.interactive`` does).

    Subclasses set :attr:`controls` (names of :data:`ehdob_core.sliders.SLIDERS`)
    and implement ``_build(fig)``, ``_compute(**values)`` (numbers and arrays,
    no drawing) and ``_draw(result)`` (set the dynamic artists; return the
    axis limits that the static background depends on).
    """

    #: slider names, in display order
    controls: tuple[str, ...] = ()
    #: one line under the sliders (HTML)
    caption: str = ""
    #: the kernel-free title
    title: str = ""
    #: static backgrounds kept (one per set of axis limits; ~1.5 MB each at the default size)
    MAX_BACKGROUNDS = 12

    def __init__(self, *, dpi: float = 80, figsize=(11.0, 4.0), png_compress_level: int = 1,
                 view: str = "image", **values):
        if view not in ("image", "output"):
            raise ValueError(f"view must be 'image' (an ipywidgets.Image) or 'output' (an Output widget), "
                             f"got {view!r}")
        self.view = view
        self._check_names(values)
        self.values = {name: sliders.spec(name).default for name in self.controls}
        self.values.update(values)
        self.dpi = dpi
        self.png_compress_level = int(png_compress_level)
        self.fig = Figure(figsize=figsize, dpi=dpi)
        FigureCanvasAgg(self.fig)
        self.dynamic = []            # artists drawn on top of the cached background
        self._bg = None              # the background in use, and the axis limits it was drawn with
        self._bg_key = None
        self._backgrounds: OrderedDict = OrderedDict()     # limits -> background (a few, LRU)
        self.full_redraws = 0
        self._stamps = plotting.TextStamps(self.fig.canvas)
        self.png = b""
        self.last = None
        self._ui = None
        self._image = None
        self._readout = None
        self._build(self.fig)

    # -------------------------------------------------------------- helpers
    def _check_names(self, values):
        unknown = [n for n in values if n not in self.controls]
        if unknown:
            hints = []
            for n in unknown:
                close = difflib.get_close_matches(n, self.controls, n=1)
                hints.append(f"{n!r}" + (f" (did you mean {close[0]!r}?)" if close else ""))
            raise TypeError(f"{type(self).__name__} has no setting {', '.join(hints)}; "
                            f"its settings are {', '.join(self.controls)}")

    def _build(self, fig):                                  # pragma: no cover - abstract
        raise NotImplementedError

    def _compute(self, **values) -> dict:                   # pragma: no cover - abstract
        raise NotImplementedError

    def _draw(self, result: dict):                          # pragma: no cover - abstract
        raise NotImplementedError

    # -------------------------------------------------------------- update
    def update(self, **values) -> dict:
        """Apply ``values`` (names of :attr:`controls`), recompute and redraw; no display needed.

        Returns
        -------
        dict
            ``values`` (all settings after the update), the numbers shown
            (explorer-specific keys), ``alt`` (what the figure shows, for alt
            text), ``text`` (the numbers as one line), ``png`` (bytes) and
            ``timing`` (s: ``compute``, ``draw``, ``encode``, ``total``).
        """
        self._check_names(values)
        with single_blas_thread():
            t0 = time.perf_counter()
            vals = dict(self.values, **values)
            result = self._compute(**vals)
            self.values = vals
            t1 = time.perf_counter()
            self._render(result)
            t2 = time.perf_counter()
            self.png = self._encode()
            t3 = time.perf_counter()
        result.update(values=dict(vals), png=self.png,
                      timing=dict(compute=t1 - t0, draw=t2 - t1, encode=t3 - t2, total=t3 - t0))
        self.last = result
        if self._image is not None:
            self._show_png()
            self._readout.value = self._readout_html(result)
        return result

    def _render(self, result):
        key = self._draw(result)
        canvas = self.fig.canvas
        if key in self._backgrounds:                 # these limits were drawn before: blit on that background
            self._backgrounds.move_to_end(key)
            self._bg, self._bg_key = self._backgrounds[key], key
            canvas.restore_region(self._bg)
        else:                                        # new limits: one full draw of the static part
            for a in self.dynamic:
                a.set_visible(False)
            self._stamps.full_draw(self._static_texts())     # titles and legends from their kept pixels
            self._bg = canvas.copy_from_bbox(self.fig.bbox)
            self._bg_key = key
            self._backgrounds[key] = self._bg
            while len(self._backgrounds) > self.MAX_BACKGROUNDS:
                self._backgrounds.popitem(last=False)
            for a in self.dynamic:
                a.set_visible(True)
            self.full_redraws += 1
        for a in self.dynamic:
            self.fig.draw_artist(a)

    def _static_texts(self) -> list:
        """Texts that never change: titles and legend labels (:class:`ehdob_core.plotting.TextStamps`).

        The legends' frames (opaque) and handles are drawn as usual: only their
        labels, on the frame's white, are stamped.
        """
        # not the axis labels: tick labels of new limits come within a pixel of them, and the stamps
        # would then fall back to a plain draw (TextStamps' guard) more often than they save
        out = [a.title for a in self.fig.axes if a.get_title()]
        return out + [t for a in self.fig.axes if a.get_legend() is not None for t in a.get_legend().get_texts()]

    def _rgb(self) -> PIL.Image.Image:
        canvas = self.fig.canvas
        w, h = canvas.get_width_height(physical=True)
        return PIL.Image.frombuffer("RGBA", (w, h), canvas.buffer_rgba(), "raw", "RGBA", 0, 1).convert("RGB")

    def _encode(self) -> bytes:
        buf = io.BytesIO()
        self._rgb().save(buf, format="png", compress_level=self.png_compress_level)
        return buf.getvalue()

    def _frame_png(self, colors: int = 64) -> bytes:
        """The current figure as a small palette PNG (kernel-free frames)."""
        buf = io.BytesIO()
        self._rgb().quantize(colors=colors, method=PIL.Image.Quantize.MEDIANCUT).save(buf, format="png",
                                                                                       optimize=True)
        return buf.getvalue()

    # -------------------------------------------------------------- widgets
    def _readout_html(self, result) -> str:
        # data-update-ms: the kernel's time for this update (recompute + redraw + PNG), read by the browser test
        ms = 1e3 * result.get("timing", {}).get("total", 0.0)
        return f'<div style="font-size:90%;color:#333" data-update-ms="{ms:.1f}">{html.escape(result["text"])}</div>'

    @property
    def ui(self):
        """The ipywidgets layout: one slider per control, the figure (PNG) and a one-line readout."""
        if self._ui is None:
            import ipywidgets as W

            controls = {name: sliders.widget(name, self.values[name]) for name in self.controls}
            layout = W.Layout(width="100%", max_width=f"{self._px_width()}px")
            self._image = W.Image(format="png", layout=layout) if self.view == "image" else W.Output(layout=layout)
            self._readout = W.HTML()
            for name, w in controls.items():
                w.observe(lambda change, name=name: self._on_change(name, change), names="value")
            parts = list(controls.values())
            if self.caption:
                parts.append(W.HTML(f'<div style="font-size:85%;color:#555">{self.caption}</div>'))
            self._controls = controls
            # the readout (the numbers of this setting) above the figure, where a title would be: it is
            # HTML, not text drawn into the PNG (drawing its glyphs was most of an update's cost)
            self._ui = W.VBox(parts + [self._readout, self._image])
            self._warm()
            self.update()
        return self._ui

    def _show_png(self):
        if self.view == "image":
            self._image.value = self.png
        else:                                   # the slower alternative, kept for the benchmark
            from IPython.display import Image, display

            with self._image:
                self._image.clear_output(wait=True)
                display(Image(self.png, format="png"))

    def _px_width(self) -> int:
        return int(round(self.fig.get_figwidth() * self.dpi))

    def _on_change(self, name, change):
        """Widget callback: never raises; an error is shown under the figure."""
        try:
            self.update(**{name: change["new"]})
        except Exception as ex:  # noqa: BLE001 - a widget callback must not raise
            self._readout.value = (f'<div style="color:#b00020">&#9888; update failed: '
                                   f'{html.escape(f"{type(ex).__name__}: {ex}")}</div>')

    def _ipython_display_(self):
        from IPython.display import display

        if kernel_free.in_live_jupyter():
            display(self.ui)
            display(live_page_fix())
        else:
            display(self.kernel_free())

    # -------------------------------------------------------------- kernel-free
    def frame_grid(self) -> dict:
        """name → grid values of the kernel-free frames (default: :func:`ehdob_core.sliders.frame_values`)."""
        return {name: sliders.frame_values(name) for name in self.controls}

    def kernel_free(self, grid: dict | None = None, *, colors: int = 64,
                    budget_bytes: int = kernel_free.DEFAULT_BUDGET_BYTES) -> kernel_free.KernelFreeSlider:
        """Precomputed frames over ``grid`` (default :meth:`frame_grid`) as one kernel-free block.

        The frames are drawn with the same figure as the live explorer, at the
        same settings as the live sliders' positions; the settings before the
        call are restored afterwards.
        """
        grid = dict(self.frame_grid() if grid is None else grid)
        self._check_names(grid)
        axes = [sliders.frame_axis(name, grid.get(name, (self.values[name],))) for name in self.controls]
        saved = dict(self.values)
        frames = []
        try:
            self._prepare_frames(axes)
            for point in kernel_free.grid_points(axes):
                out = self.update(**point)
                frames.append(kernel_free.Frame(self._frame_png(colors), alt=out["alt"], text=out["text"]))
        finally:
            self._finish_frames()
            self.update(**saved)
        initial = {a.name: sliders.spec(a.name).default for a in axes
                   if sliders.spec(a.name).position_in(a.values, sliders.spec(a.name).default) is not None}
        return kernel_free.KernelFreeSlider(axes, frames, title=self.title, initial=initial,
                                            note="Precomputed frames: no kernel needed. In Jupyter the same "
                                                 "figure responds to any slider position.",
                                            budget_bytes=budget_bytes)

    def _warm(self):
        """Hook: draw, before the first slider move, backgrounds that a move would otherwise wait for."""

    def _prepare_frames(self, axes):
        """Hook: fix axis limits over the grid before the frames are rendered."""

    def _finish_frames(self):
        """Hook: undo :meth:`_prepare_frames`."""


# ---------------------------------------------------------------------------
# the DOB chapter: the Q-filter, 1 − Q and G_DY against τ
# ---------------------------------------------------------------------------
class DobTauExplorer(Explorer):
    """The DOB chapter's τ explorer: |Q|, |1 − Q| (Eq. (7)) and |G_DY| (Eq. (5)) for one τ.

    Parameters
    ----------
    params : PaperParams
        Plant and model (default the paper's); τ comes from the slider.
    dpi, figsize :
        Size of the rendered figure.
    tau : float, optional
        Initial τ, s (default the paper's).

    Examples
    --------
    >>> ex = DobTauExplorer()
    >>> out = ex.update(tau=0.003)
    >>> round(out["w_max"])              # the axis reaches 100/τ at small τ
    100000
    """

    controls = ("tau",)
    caption = ("Move τ (keyboard: arrows, PageUp/PageDown, Home/End). Dotted grey: the reference frequency "
               "2πf; dotted blue: ω = 1/τ.")
    title = "Q-filter, 1 − Q and the disturbance response G_DY for one τ (move the slider)"

    #: the frequency grid: 200 points per decade up to 100/τ at the smallest τ of the slider
    W_MIN = 1e-1

    def __init__(self, params: PaperParams = PAPER, *, dpi: float = 80, figsize=(11.0, 3.8), **values):
        self.params = params
        tau_min = sliders.spec("tau").values[0]
        self.w = np.logspace(math.log10(self.W_MIN), math.log10(self._w_max(tau_min)),
                             int(200 * (math.log10(self._w_max(tau_min)) - math.log10(self.W_MIN))) + 1)
        jw = 1j * self.w
        self._G_n_tf = plant.nominal_plant_tf(params)
        # the plant and the model are fixed: their frequency responses are evaluated once
        self._Gp = np.squeeze(plant.actual_plant_tf(params)(jw))
        self._Gn = np.squeeze(self._G_n_tf(jw))
        super().__init__(dpi=dpi, figsize=figsize, **values)

    def _warm(self):
        """Draw the background of every frequency axis the τ slider can ask for (three decades of 100/τ).

        A move to a τ whose axis has no background yet costs a full draw with
        new log-scale tick labels (about 80 ms here, measured); drawn once at
        display time, every τ move is a blit.
        """
        with single_blas_thread():
            for w_max in sorted({self._w_max(t) for t in sliders.spec("tau").values}):
                if w_max not in self._backgrounds:
                    tau = next(t for t in sliders.spec("tau").values if self._w_max(t) == w_max)
                    self._render(self._compute(tau=tau))

    @staticmethod
    def _w_max(tau: float) -> float:
        """Right end of the frequency axis: 10⁴ rad/s, or the decade above 100/τ (|Q| ≈ 4·10⁻⁶ there)."""
        return max(1e4, 10.0 ** math.ceil(math.log10(100.0 / tau) - 1e-9))

    def _build(self, fig):
        a0, a1 = fig.subplots(1, 2)
        fig.subplots_adjust(left=0.075, right=0.985, top=0.905, bottom=0.155, wspace=0.22)
        col = "C0"
        # Fixed label and title positions and no minor ticks: matplotlib's automatic
        # placement measures every tick label, and the ~150 minor ticks of two log
        # axes were most of a full draw (each decade keeps its major tick and grid line).
        for a in (a0, a1):
            a.set_xscale("log")
            a.set_yscale("log")
            a.xaxis.set_minor_locator(NullLocator())
            a.yaxis.set_minor_locator(NullLocator())
            a.grid(True, which="major", alpha=0.3)
            a.set_xlabel("ω (rad/s)")
            a.xaxis.set_label_coords(0.5, -0.1)
            a.yaxis.set_label_coords(-0.115, 0.5)
            a.axvline(2 * np.pi * self.params.frequency, color="0.5", lw=0.8, ls=":")
        a0.set_ylim(1e-6, 3)
        a1.set_ylim(1e-8, 1e3)
        a0.set_ylabel("magnitude (1)")
        a1.set_ylabel("magnitude (deg/V)")
        a0.set_title("Q-filter |Q| (solid) and |1 − Q| (dashed), Eq. (7)", fontsize=10, y=1.0)
        a1.set_title("disturbance to output |G_DY(jω)|, Eq. (5)", fontsize=10, y=1.0)
        a1.plot(self.w, np.abs(self._Gp), "k", lw=1, label="G_p (no DOB)")
        (self.l_q,) = a0.plot([], [], color=col, lw=1.8, label="|Q|")
        (self.l_omq,) = a0.plot([], [], "--", color=col, lw=1.8, label="|1 − Q|")
        (self.l_gdy,) = a1.plot([], [], color=col, lw=1.8, label="G_DY with the DOB")
        self.v_tau = [a.axvline(1.0, color=col, lw=0.8, ls=":") for a in (a0, a1)]
        a0.legend(handles=[self.l_q, self.l_omq], fontsize=8, loc="lower left", framealpha=1)
        a1.legend(fontsize=8, loc="upper right", framealpha=1)
        self.axes = (a0, a1)
        self.dynamic = [self.l_q, self.l_omq, self.l_gdy, *self.v_tau]

    def _compute(self, tau) -> dict:
        tau = float(tau)
        p = self.params.replace(tau=tau)            # validates τ > 0
        Q = dob.q_filter(tau)
        Qv = np.squeeze(Q(1j * self.w))             # python-control evaluates the rational function
        Gp, Gn = self._Gp, self._Gn
        g_dy = Gp * Gn * (1 - Qv) / (Gn + (Gp - Gn) * Qv)      # Eq. (5)
        sg = dob.small_gain_margin(p)
        hf = dob.high_frequency_gain(dob.q_gn_inverse(Q, self._G_n_tf))
        tau_txt = sliders.format_value("tau", tau)
        verdict = "passes" if sg < 1 else "fails"
        text = (f"τ = {tau_txt}: ‖QΔ‖∞ = {sg:.3f} (small-gain test {verdict}), "
                f"noise gain y → d̂ = {_sci(hf)} V/deg")
        ratio = np.abs(g_dy / Gp)
        apart = np.nonzero(np.abs(ratio - 1) > 0.1)[0]            # G_DY differs from G_p by > 10 %
        w_join = self.w[min(apart[-1] + 1, self.w.size - 1)] if apart.size else self.W_MIN
        w_ref = 2 * np.pi * self.params.frequency
        att_ref = float(np.interp(math.log(w_ref), np.log(self.w), ratio))
        alt = (f"Two log-log Bode magnitude plots at τ = {tau_txt}. Left: |Q| is 1 up to about 1/τ = "
               f"{_num(1 / tau)} rad/s and then rolls off; |1 − Q| rises with 40 dB/decade up to 1/τ. Right: "
               f"at the reference frequency the disturbance response G_DY is {_sci(att_ref)} times the bare "
               f"plant G_p ({'attenuated' if att_ref < 1 else 'amplified'}), and within 10 % of it above "
               f"about {_num(w_join)} rad/s. "
               f"‖QΔ‖∞ = {sg:.3f}; noise gain {_sci(hf)} V/deg.")
        return dict(tau=tau, Q=Qv, g_dy=g_dy, small_gain=sg, noise_gain=hf, w_max=self._w_max(tau),
                    attenuation_ref=att_ref, w_join=float(w_join), text=text, alt=alt)

    def _draw(self, r):
        w = self.w
        self.l_q.set_data(w, np.abs(r["Q"]))
        self.l_omq.set_data(w, np.abs(1 - r["Q"]))
        self.l_gdy.set_data(w, np.abs(r["g_dy"]))
        for v in self.v_tau:
            v.set_xdata([1 / r["tau"]] * 2)
        for a in self.axes:
            if a.get_xlim() != (self.W_MIN, r["w_max"]):
                a.set_xlim(self.W_MIN, r["w_max"])
        return r["w_max"]


# ---------------------------------------------------------------------------
# the GSMC chapter: k (through the LQR weight q₁) and q
# ---------------------------------------------------------------------------
class GsmcExplorer(Explorer):
    """The GSMC chapter's explorer: LQR weight q₁ (hence k) and switching gain q of DOB+GSMC.

    Left: the tracking error predicted by Eq. (18) from the paper's initial
    state (dashed) and simulated on the paper's full scenario (solid); right:
    the controller output v.  ``k`` is the LQR gain for
    ``Q = diag(q₁, q₂, q₃)`` with q₂, q₃ and R of
    :data:`ehdob_core.gsmc.PAPER_LQR_Q` (R = 1), so the slider's default gives
    the paper's k.

    Parameters
    ----------
    params : PaperParams
        The scenario (default the paper's); k and q come from the sliders.
    t_final : float
        Simulated window, s.
    cache_size : int
        Simulations remembered.
    max_points : int
        Points per plotted trace after min/max decimation (400 pairs: more than
        the ~360 pixel columns of an axes).
    """

    controls = ("lqr_q1", "q")
    scheme = "dob+gsmc"
    caption = ("q₁ weights the position error in the LQR design of k (q₂ = q₃ = 0.01, R = 1 as for the "
               "paper's k); q is the switching gain of Eq. (10).")
    title = "DOB+GSMC: the LQR weight q₁ (hence k) and the switching gain q (move the sliders)"

    def __init__(self, params: PaperParams = PAPER, *, t_final: float = 2.0, dpi: float = 80,
                 figsize=(11.0, 3.48), cache_size: int = 64, max_points: int = 800, **values):
        self.params = params
        self.t_final = float(t_final)
        self.cache_size = int(cache_size)
        self.max_points = int(max_points)
        ref = SineReference(params.amplitude, params.frequency)
        self.x_e0 = ref(np.zeros(1))[:3, 0] - np.asarray(params.x0)       # x_d(0) − x(0)
        self.t_pred = np.linspace(0.0, self.t_final, 161)
        self._sims: OrderedDict = OrderedDict()
        self._gains: dict = {}
        self._fixed_limits = None
        super().__init__(dpi=dpi, figsize=figsize, **values)

    def _build(self, fig):
        a0, a1 = fig.subplots(1, 2)
        fig.subplots_adjust(left=0.07, right=0.985, top=0.897, bottom=0.157, wspace=0.22)
        col = schemes.REGISTRY[self.scheme].color if self.scheme in schemes.REGISTRY else "C0"
        for a in (a0, a1):
            a.grid(True, alpha=0.3)
            a.set_xlabel("t (s)")
            a.xaxis.set_label_coords(0.5, -0.1)
            a.set_xlim(0, self.t_final)
            a.locator_params(nbins=6)
        a0.set_ylabel("tracking error e (deg)")
        a0.yaxis.set_label_coords(-0.08, 0.5)
        a1.set_ylabel("controller output v (V)")
        a1.yaxis.set_label_coords(-0.08, 0.5)
        a0.set_title("error: prediction of Eq. (18) (dashed), simulation (solid)", fontsize=10, y=1.0)
        a1.set_title("controller output v (the initial kick k·x_e(0) is off scale)", fontsize=10, y=1.0)
        (self.l_pred,) = a0.plot([], [], "--", color="0.25", lw=1.3, label="prediction, Eq. (18)")
        (self.l_e,) = a0.plot([], [], color=col, lw=0.9, label="simulation, paper's scenario")
        (self.l_v,) = a1.plot([], [], color=col, lw=0.6)
        a0.legend(fontsize=8, loc="upper right", framealpha=1)
        self.msg = a0.text(0.5, 0.5, "", transform=a0.transAxes, ha="center", va="center", color="#b00000",
                           fontsize=9, bbox=dict(facecolor="white", edgecolor="#b00000"))
        self.axes = (a0, a1)
        self.dynamic = [self.l_pred, self.l_e, self.l_v, self.msg]

    # ---------------------------------------------------------------- numbers
    def gain(self, q1: float) -> dict:
        """k, the sliding poles and the prediction of Eq. (18) for LQR weight ``q1`` (cached)."""
        q1 = float(q1)
        if q1 not in self._gains:
            Q = (q1, gsmc.PAPER_LQR_Q[1], gsmc.PAPER_LQR_Q[2])
            k = tuple(float(x) for x in gsmc.lqr_gain(self.params, Q=Q, R=1.0))
            p = self.params.replace(k=k)
            poles = np.linalg.eigvals(gsmc.closed_loop_matrix(p))
            e_pred = gsmc.sliding_error_response(self.t_pred, self.x_e0, p)[0]
            self._gains[q1] = dict(k=k, poles=poles, e_pred=e_pred)
        return self._gains[q1]

    def simulation(self, q1: float, q: float):
        """The DOB+GSMC run of the paper's scenario at (q₁, q) (cached): a SimResult, or an error message."""
        key = (float(q1), float(q))
        if key in self._sims:
            self._sims.move_to_end(key)
            return self._sims[key]
        p = self.params.replace(k=self.gain(q1)["k"], q=float(q))
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                res = simulate(self.scheme, t_final=self.t_final, params=p)
        except SimulationDiverged as ex:
            res = f"the simulation diverged: {ex}"
        except ValueError as ex:
            res = f"rejected by the simulator: {ex}"
        self._sims[key] = res
        while len(self._sims) > max(self.cache_size, 1):
            self._sims.popitem(last=False)
        return res

    def _compute(self, lqr_q1, q) -> dict:
        g = self.gain(lqr_q1)
        res = self.simulation(lqr_q1, q)
        poles = np.sort_complex(g["poles"])
        poles_txt = ", ".join(_fmt_pole(z) for z in poles if z.imag >= 0)
        k_txt = "[" + ", ".join(f"{x:.4g}" for x in g["k"]) + "]"
        q1_txt = sliders.format_value("lqr_q1", lqr_q1)
        q_txt = sliders.format_value("q", q)
        out = dict(lqr_q1=float(lqr_q1), q=float(q), k=g["k"], poles=g["poles"], t_pred=self.t_pred,
                   e_pred=g["e_pred"])
        if isinstance(res, str):
            out.update(ok=False, problem=res, rms_late=None, t=None, e=None, v=None)
            text = f"q₁ = {q1_txt}, k = {k_txt}, q = {q_txt}: not shown, {res}"
        else:
            from .widgets import decimate_minmax

            out.update(ok=True, problem="", rms_late=float(res.rms(1.0, 2.0) if self.t_final >= 2 else res.rms()),
                       t=res.t, e=decimate_minmax(res.t, res.e, self.max_points),
                       v=decimate_minmax(res.t, res.v, self.max_points),
                       v_late=res.v[res.t > 0.02])
            text = (f"q₁ = {q1_txt}: k = {k_txt}, sliding poles {poles_txt} rad/s; q = {q_txt}: "
                    f"RMS error (1-2 s) = {out['rms_late']:.3g} deg")
        slow = poles[np.argmin(np.abs(poles.real))]
        out["text"] = text
        out["alt"] = (f"Two time plots over {self.t_final:g} s for LQR weight q₁ = {q1_txt} and switching "
                      f"gain q = {q_txt}. Left: tracking error, predicted by Eq. (18) and simulated; the "
                      f"slowest sliding pole is at {slow.real:.3g} rad/s"
                      + (f"; RMS error over 1-2 s {out['rms_late']:.3g} deg." if out["ok"] else
                         f"; the simulation is not shown: {out['problem'][:120]}.")
                      + " Right: the controller output v.")
        return out

    # ---------------------------------------------------------------- drawing
    def _limits(self, r):
        arrays_e = [r["e_pred"]] + ([r["e"][1]] if r["ok"] else [])
        lim_e = plotting.nice_limits(arrays_e, margin=0.04)
        if r["ok"] and r["v_late"].size:
            vl = r["v_late"]
            lim_v = plotting.nice_limits([np.array([min(-1.0, 1.2 * vl.min()), max(1.0, 1.2 * vl.max())])], margin=0)
        else:
            lim_v = (-1.0, 1.0)
        return lim_e, lim_v

    def _draw(self, r):
        a0, a1 = self.axes
        self.l_pred.set_data(r["t_pred"], r["e_pred"])
        if r["ok"]:
            self.l_e.set_data(*r["e"])
            self.l_v.set_data(*r["v"])
            self.msg.set_text("")
        else:
            self.l_e.set_data([], [])
            self.l_v.set_data([], [])
            self.msg.set_text("simulation not shown:\n" + r["problem"][:160])
        self.msg.set_visible(bool(self.msg.get_text()))
        if self._fixed_limits is not None:
            lim_e, lim_v = self._fixed_limits[r["lqr_q1"]]
        else:
            lim_e, lim_v = self._limits(r)
            if self._bg is not None:
                lim_e = _keep_limits(a0.get_ylim(), lim_e)
                lim_v = _keep_limits(a1.get_ylim(), lim_v)
        if a0.get_ylim() != lim_e:
            a0.set_ylim(*lim_e)
        if a1.get_ylim() != lim_v:
            a1.set_ylim(*lim_v)
        return (tuple(a0.get_ylim()), tuple(a1.get_ylim()))

    def _render(self, result):
        # an empty text would still be drawn by draw_artist: keep it out of the dynamic set
        self.dynamic = [self.l_pred, self.l_e, self.l_v] + ([self.msg] if result.get("problem") else [])
        super()._render(result)

    def _prepare_frames(self, axes):
        """One y-range per q₁ for all q, so that the eye compares the effect of q within a gain."""
        names = [a.name for a in axes]
        limits = {}
        for q1 in axes[names.index("lqr_q1")].values:
            es, vs = [], []
            for q in axes[names.index("q")].values:
                r = self._compute(q1, q)
                le, lv = self._limits(r)
                es += list(le)
                vs += list(lv)
            limits[float(q1)] = ((min(es), max(es)), (min(vs), max(vs)))
        self._fixed_limits = limits

    def _finish_frames(self):
        self._fixed_limits = None

    def frame_grid(self) -> dict:
        return {"lqr_q1": sliders.frame_values("lqr_q1", 6), "q": sliders.frame_values("q", 4)}


def _num(x: float) -> str:
    """3 significant digits, thousands grouped instead of an exponent (−18,000, not −1.8e+04)."""
    return f"{x:,.0f}" if abs(x) >= 1e3 else f"{x:.3g}"


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def _sci(x: float) -> str:
    """3 significant digits; outside 10⁻³…10⁴ as m×10ⁿ (2.22×10⁷, not 2.22e+07)."""
    if x == 0 or 1e-3 <= abs(x) < 1e4:
        return f"{x:.3g}"
    m, e = f"{x:.2e}".split("e")
    return f"{float(m):.3g}×10{str(int(e)).translate(_SUPERSCRIPT)}"


def _fmt_pole(z: complex) -> str:
    if abs(z.imag) < 1e-9 * max(1.0, abs(z)):
        return _num(z.real)
    return f"{_num(z.real)} ± {_num(abs(z.imag))}j"


# ---------------------------------------------------------------------------
# one-call entry points for the chapters
# ---------------------------------------------------------------------------
def dob_tau_explorer(**kwargs) -> DobTauExplorer:
    """The DOB chapter's τ explorer (display it: live widgets in Jupyter, precomputed frames in the book)."""
    return DobTauExplorer(**kwargs)


def gsmc_explorer(**kwargs) -> GsmcExplorer:
    """The GSMC chapter's q₁/q explorer (display it: live widgets in Jupyter, precomputed frames in the book)."""
    return GsmcExplorer(**kwargs)
