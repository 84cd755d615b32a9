"""Every slider of the book, defined once: range, step, default, format and unit.

The chapters' live explorers, the tuning dashboard and the kernel-free frames of
the static book all build their controls from the :class:`SliderSpec` objects
of :data:`SLIDERS`, so τ, q, k, ... have the same range, the same positions and
the same readout everywhere.  Defaults are read from
:data:`ehdob_core.params.PAPER` (never typed twice); the few settings the paper
does not have (the boundary-layer width φ, the LQR weights, the sample time)
say where their default comes from.

Three kinds of slider:

``"series"``
    A fixed list of round values (1-1.5-2-3-5-7 or 1-2-5 per decade): the
    logarithmic sliders τ, φ and the LQR weights.  Built as an
    ``ipywidgets.SelectionSlider`` whose *value* is the setting in SI units
    (seconds for τ) and whose readout is the formatted value in the display
    unit ("15", with "τ (ms)" as description).  The paper's value is always a
    position, so a student can return to it exactly.
``"linear"``
    ``ipywidgets.FloatSlider`` with min/max/step (q, the reference, the actual
    plant); the readout can be typed into.
``"choice"``
    ``ipywidgets.Dropdown`` (the k presets, the controller's sample time).

Functions
---------
:func:`spec`
    The spec of a setting (``ValueError`` with a did-you-mean for a bad name).
:func:`widget`
    An ipywidgets control built from a spec (``continuous_update=False``:
    every change re-simulates).
:func:`frame_values`, :func:`frame_axis`
    The grid of the kernel-free frames for a setting, as values or as a
    :class:`ehdob_core.kernel_free.Axis` with the same labels and unit as the
    live slider.
:func:`format_value`
    "15 ms", "0.5 V": the readout of a value.
:func:`live_page_fix`
    Display it once on a notebook page with sliders: the arrow keys then move
    a focused slider in Notebook 7 too (its command mode takes them otherwise;
    see :data:`KEYBOARD_JS`), and the end of a mouse drag no longer restyles
    the whole page (:data:`CURSOR_JS`).

Examples
--------
>>> from ehdob_core import sliders
>>> sliders.format_value("tau", 0.015)
'15 ms'
>>> sliders.spec("tau").default == PAPER.tau
True
"""
from __future__ import annotations

import difflib
import math
from dataclasses import dataclass, field
from typing import Any, Callable, Sequence

import numpy as np

from .gsmc import PAPER_LQR_Q
from .params import PAPER
from .checks import TAU_MIN

__all__ = ["SliderSpec", "SLIDERS", "spec", "widget", "frame_values", "frame_axis", "format_value",
           "series", "KEYBOARD_JS", "CURSOR_JS", "live_page_fix"]


def series(lo: float, hi: float, mantissas: Sequence[float] = (1, 2, 5)) -> tuple[float, ...]:
    """Round values ``m·10ⁿ`` (m in ``mantissas``) from ``lo`` to ``hi`` inclusive, ascending."""
    if not (lo > 0 and hi >= lo):
        raise ValueError(f"series needs 0 < lo ≤ hi, got lo = {lo!r}, hi = {hi!r}")
    out = []
    for n in range(math.floor(math.log10(lo)) - 1, math.ceil(math.log10(hi)) + 1):
        for m in mantissas:
            v = float(f"{m * 10.0**n:.12g}")
            if lo * (1 - 1e-9) <= v <= hi * (1 + 1e-9):
                out.append(v)
    return tuple(sorted(set(out)))


def _g(x: float, digits: int = 3) -> str:
    """A number as a reader writes it: 3 significant digits, no trailing zeros, 1,000 and up grouped."""
    x = float(x)
    if x == 0:
        return "0"
    if abs(x) >= 1e3:
        return f"{x:,.0f}"
    return f"{x:.{digits}g}"                       # below 1e-4 the exponent is the readable form


@dataclass(frozen=True)
class SliderSpec:
    """One setting's slider.

    Attributes
    ----------
    name : str
        The setting: a :class:`~ehdob_core.PaperParams` field (``tau``, ``q``,
        ``amplitude``, ...) or a dashboard setting (``k_preset``, ``Ts``,
        ``phi``, ``lqr_q1``, ...).
    symbol : str
        What the control is called on screen ("τ", "switching gain q").
    unit : str
        Display unit ("ms"); the readout and the kernel-free labels are in it.
    kind : {"series", "linear", "choice"}
    default :
        Initial value, in SI units (seconds for τ).
    values : tuple
        ``series``/``choice``: every position, in SI units.
    labels : tuple of str
        ``series``/``choice``: the readout of every position (display unit, no unit).
    lo, hi, step : float
        ``linear``: range and step (SI units).
    scale : float
        Display value = SI value × ``scale`` (1e3 for ms).
    readout_format : str
        ``linear``: the d3-format of the ipywidgets readout (keep it equal to
        :meth:`format` without the unit).
    frames : tuple
        The default grid of the kernel-free frames (SI units, contains the default).
    meaning, source : str
        One line on what the setting is, and where the default and range come from.
    """

    name: str
    symbol: str
    unit: str
    kind: str
    default: Any
    meaning: str
    source: str
    values: tuple = ()
    labels: tuple = ()
    lo: float | None = None
    hi: float | None = None
    step: float | None = None
    scale: float = 1.0
    readout_format: str = ".3"
    frames: tuple = ()
    _formatter: Callable[[Any], str] | None = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        if self.kind not in ("series", "linear", "choice"):
            raise ValueError(f"{self.name}: kind must be 'series', 'linear' or 'choice', got {self.kind!r}")
        if self.kind == "linear":
            if not (self.lo is not None and self.hi is not None and self.step and self.lo < self.hi):
                raise ValueError(f"{self.name}: a linear slider needs lo < hi and step > 0")
            if not self.lo - 1e-12 <= self.default <= self.hi + 1e-12:
                raise ValueError(f"{self.name}: default {self.default!r} outside [{self.lo}, {self.hi}]")
        else:
            if not self.values:
                raise ValueError(f"{self.name}: a {self.kind} slider needs its values")
            if not self.labels:
                object.__setattr__(self, "labels", tuple(self.format(v, unit=False) for v in self.values))
            if len(self.labels) != len(self.values):
                raise ValueError(f"{self.name}: {len(self.labels)} labels for {len(self.values)} values")
            if self.position(self.default) is None:
                raise ValueError(f"{self.name}: the default {self.default!r} is not one of the positions")
        for v in self.frames:
            if self.kind != "linear" and self.position(v) is None:
                raise ValueError(f"{self.name}: frame value {v!r} is not a slider position")
            if self.kind == "linear" and not self.lo - 1e-12 <= v <= self.hi + 1e-12:
                raise ValueError(f"{self.name}: frame value {v!r} outside [{self.lo}, {self.hi}]")
        if self.frames and self.position_in(self.frames, self.default) is None:
            raise ValueError(f"{self.name}: the frames {self.frames} must contain the default {self.default!r}")

    # ------------------------------------------------------------------ values
    @property
    def description(self) -> str:
        """The control's caption: symbol and unit ("τ (ms)")."""
        return f"{self.symbol} ({self.unit})" if self.unit else self.symbol

    def format(self, value, unit: bool = True) -> str:
        """The readout of ``value`` (SI units) in the display unit ("15 ms"; ``unit=False``: "15")."""
        if self._formatter is not None:
            text = self._formatter(value)
        elif self.kind != "linear" and self.labels and self.position(value) is not None:
            text = self.labels[self.position(value)]
        elif value is None or isinstance(value, str):
            text = str(value)
        else:
            text = _g(float(value) * self.scale)
        return f"{text} {self.unit}" if unit and self.unit else text

    @staticmethod
    def position_in(values, value) -> int | None:
        for i, v in enumerate(values):
            if v == value or (isinstance(v, (int, float)) and isinstance(value, (int, float, np.floating))
                              and not isinstance(v, bool) and v is not None
                              and math.isclose(float(v), float(value), rel_tol=1e-9, abs_tol=1e-15)):
                return i
        return None

    def position(self, value) -> int | None:
        """Index of ``value`` among the positions (series/choice), None if it is not one."""
        return self.position_in(self.values, value)

    def positions(self) -> tuple:
        """Every value the slider can take (SI units)."""
        if self.kind != "linear":
            return tuple(self.values)
        n = int(round((self.hi - self.lo) / self.step))
        return tuple(float(f"{self.lo + i * self.step:.12g}") for i in range(n + 1))

    def snap(self, value):
        """The slider position nearest to ``value`` (log distance for a series of positive values)."""
        if self.kind == "choice":
            if self.position(value) is None:
                raise ValueError(f"{self.name} must be one of {list(self.values)}, got {value!r}")
            return self.values[self.position(value)]
        if self.kind == "linear":
            return float(f"{min(self.hi, max(self.lo, self.lo + round((value - self.lo) / self.step) * self.step)):.12g}")
        return min(self.values, key=lambda v: abs(math.log(v / value)) if value > 0 and v > 0 else abs(v - value))


# ---------------------------------------------------------------------------
# choice options read lazily (the dashboard module imports this one)
# ---------------------------------------------------------------------------
def _k_presets():
    from .widgets import K_PRESETS                     # noqa: PLC0415 - avoids an import cycle
    return K_PRESETS


def _k_preset_spec() -> SliderSpec:
    presets = _k_presets()
    keys = tuple(presets)
    short = {"paper": "paper's k", "lqr": "LQR, Q = diag(0.1, 0, 0)", "unstable": "k₁ < 0 (unsafe)"}
    return SliderSpec(
        name="k_preset", symbol="k", unit="", kind="choice", default="paper", values=keys,
        labels=tuple(presets[k][0] for k in keys), frames=("paper", "poles-10", "poles-30"),
        meaning="state-feedback gain k of Eq. (10): the paper's or a design preset",
        source="presets of ehdob_core.widgets.K_PRESETS; the paper's k (Sec. 4) is the default",
        _formatter=lambda v: short.get(v, presets[v][0] if v in presets else str(v)))


_TAU_SERIES = series(TAU_MIN, 0.3, (1, 1.5, 2, 3, 5, 7))   # from the simulator's validated range
_MS = 1e3


def _controller_specs(add) -> None:
    """The controllers' and the scenario's sliders: τ, q, LQR weights, φ, Ts, the reference, the window."""

    add(SliderSpec(
        name="tau", symbol="τ", unit="ms", kind="series", default=PAPER.tau, scale=_MS,
        values=_TAU_SERIES,
        frames=(TAU_MIN, 3e-4, 1e-3, 3e-3, 7e-3, PAPER.tau, 0.03, 0.07, 0.15, 0.3),
        meaning="Q-filter time constant of the DOB, Eq. (7)",
        source="default PAPER.tau (Sec. 4); range 0.1 ms (the simulator's validated minimum) to 300 ms "
               "(20× the paper's), six round values per decade"))
    add(SliderSpec(
        name="q", symbol="switching gain q", unit="V", kind="linear", default=PAPER.q,
        lo=0.0, hi=8.0, step=0.05, readout_format=".3", frames=(0.0, 0.25, PAPER.q, 1.0, 2.0, 4.0, 8.0),
        meaning="switching gain of Eq. (10); Theorem 1 needs q > |d̃|",
        source="default PAPER.q (Sec. 4); up to 8 V, above the friction jump 2·M_f0/K_t = 6 V, so that "
               "q > |d̃| can be tried"))
    add(SliderSpec(
        name="lqr_q1", symbol="LQR weight q₁", unit="", kind="series", default=PAPER_LQR_Q[0],
        values=series(1e-8, 1e5), frames=(0.01, PAPER_LQR_Q[0], 1.0, 10.0, 100.0, 1e3, 1e4, 1e5),
        meaning="weight of the squared position error in the LQR design of k (Q = diag(q₁, q₂, q₃))",
        source="default: ehdob_core.gsmc.PAPER_LQR_Q, the weights behind the paper's k (the GSMC chapter); "
               "1-2-5 per decade"))
    for i, d in ((2, PAPER_LQR_Q[1]), (3, PAPER_LQR_Q[2])):
        add(SliderSpec(
            name=f"lqr_q{i}", symbol=f"LQR weight q{'₂₃'[i - 2]}", unit="", kind="series", default=d,
            values=series(1e-8, 1e5), frames=(d,),
            meaning=f"LQR weight of the {'speed' if i == 2 else 'acceleration'} error",
            source="default: the weight that reproduces the paper's k (the GSMC chapter)"))
    add(SliderSpec(
        name="lqr_r", symbol="LQR weight R", unit="", kind="series", default=1.0,
        values=series(1e-4, 100.0), frames=(1.0,),
        meaning="LQR weight of the squared control", source="default: R = 1, with which the fit of the GSMC chapter "
        "reproduces the paper's k"))
    add(SliderSpec(
        name="phi", symbol="boundary layer φ", unit="deg", kind="series", default=10.0,
        values=series(1e-2, 1e3), frames=(0.1, 1.0, 10.0, 100.0),
        meaning="width of the boundary layer sat(s/φ) replacing sgn(s) (book's option; the paper uses sgn)",
        source="not in the paper: default 10 (the unit of s), range 0.01-1000, 1-2-5 per decade"))
    add(SliderSpec(
        name="Ts", symbol="controller sample time Ts", unit="", kind="choice", default=None,
        values=(None, 1e-4, 5e-4, 1e-3, 2e-3, 3e-3, 5e-3, 1e-2),
        labels=("continuous", "0.1 ms", "0.5 ms", "1 ms", "2 ms", "3 ms", "5 ms", "10 ms"),
        frames=(None, 1e-3, 3e-3),
        meaning="sample time of a digital controller (None: continuous, as in the paper)",
        source="not in the paper (its controller is continuous); the digital chapter finds the critical sample times"))
    add(SliderSpec(
        name="amplitude", symbol="reference amplitude", unit="deg", kind="linear", default=PAPER.amplitude,
        lo=0.0, hi=30.0, step=0.5, readout_format=".3", frames=(2.0, 5.0, PAPER.amplitude, 20.0, 30.0),
        meaning="amplitude of the sine reference y_d", source="default PAPER.amplitude (Sec. 4)"))
    add(SliderSpec(
        name="frequency", symbol="reference frequency", unit="Hz", kind="linear", default=PAPER.frequency,
        lo=0.1, hi=5.0, step=0.1, readout_format=".3", frames=(0.5, PAPER.frequency, 2.0, 5.0),
        meaning="frequency of the sine reference y_d", source="default PAPER.frequency (Sec. 4)"))
    add(SliderSpec(
        name="t_final", symbol="window", unit="s", kind="linear", default=2.0, lo=0.5, hi=5.0, step=0.5,
        readout_format=".3", frames=(2.0,),
        meaning="simulated time", source="default: the 2-s window of the paper's Fig. 3"))


def _pole_and_plant_specs(add) -> None:
    """The pole-placement sliders of k and the actual plant's K_a, ω_h, ξ_h."""
    add(SliderSpec(
        name="pole_omega", symbol="pole pair ω_p", unit="rad/s", kind="series", default=30.0,
        values=series(1.0, 1000.0, (1, 1.5, 2, 3, 5, 7)), frames=(10.0, 30.0, 100.0),
        meaning="natural frequency of the complex pole pair placed for A_n − b_n k",
        source="not in the paper: default 30 rad/s (30× faster than the paper's slow pair)"))
    add(SliderSpec(
        name="pole_zeta", symbol="pole pair ζ", unit="", kind="linear", default=0.8, lo=0.1, hi=0.95, step=0.05,
        readout_format=".3", frames=(0.8,),
        meaning="damping ratio of the placed pole pair (0 < ζ < 1)", source="not in the paper: default 0.8"))
    add(SliderSpec(
        name="pole_p3", symbol="real pole p₃", unit="rad/s", kind="series", default=60.0,
        values=series(1.0, 3000.0, (1, 1.5, 2, 3, 5, 6, 7)), frames=(60.0,),
        meaning="the placed real pole is at −p₃", source="not in the paper: default 60 rad/s"))
    add(SliderSpec(
        name="K_a", symbol="actual K_a", unit="deg/(s·V)", kind="linear", default=PAPER.K_a, lo=5.0, hi=40.0,
        step=0.5, readout_format=".3", frames=(PAPER.K_a,),
        meaning="velocity gain of the actual plant, Eq. (1) (the model keeps PAPER.K_an)",
        source="default PAPER.K_a (Sec. 4)"))
    add(SliderSpec(
        name="omega_h", symbol="actual ω_h", unit="rad/s", kind="linear", default=PAPER.omega_h, lo=20.0,
        hi=200.0, step=1.0, readout_format=".4", frames=(PAPER.omega_h,),
        meaning="hydraulic natural frequency of the actual plant, Eq. (1)", source="default PAPER.omega_h (Sec. 4)"))
    add(SliderSpec(
        name="xi_h", symbol="actual ξ_h", unit="", kind="linear", default=PAPER.xi_h, lo=0.05, hi=1.0, step=0.01,
        readout_format=".3", frames=(PAPER.xi_h,),
        meaning="hydraulic damping ratio of the actual plant, Eq. (1)", source="default PAPER.xi_h (Sec. 4)"))


def _build() -> dict[str, SliderSpec]:
    S = {}

    def add(sp: SliderSpec):
        S[sp.name] = sp

    _controller_specs(add)
    _pole_and_plant_specs(add)
    return S


#: name → :class:`SliderSpec` (``k_preset`` is added on first use of :func:`spec`).
SLIDERS: dict[str, SliderSpec] = _build()


def spec(name: str) -> SliderSpec:
    """The :class:`SliderSpec` of setting ``name``.

    Raises
    ------
    ValueError
        Unknown name (with the closest valid names).
    """
    if name == "k_preset" and "k_preset" not in SLIDERS:
        SLIDERS["k_preset"] = _k_preset_spec()
    if not isinstance(name, str):
        raise TypeError(f"a slider name must be a string, got {type(name).__name__}")
    if name not in SLIDERS:
        valid = sorted(set(SLIDERS) | {"k_preset"})
        close = difflib.get_close_matches(name, valid, n=2)
        hint = f" (did you mean {' or '.join(map(repr, close))}?)" if close else ""
        raise ValueError(f"no slider named {name!r}{hint}; valid: {', '.join(valid)}")
    return SLIDERS[name]


def format_value(name: str, value, unit: bool = True) -> str:
    """The readout of ``value`` (SI units) for setting ``name``: ``format_value("tau", 0.015) == "15 ms"``."""
    return spec(name).format(value, unit=unit)


def frame_values(name: str, n: int | None = None) -> tuple:
    """The grid of the kernel-free frames for ``name`` (SI units), always containing the default.

    ``n``: that many values, spread evenly over the spec's frame grid (its
    ends included) with the one nearest the default replaced by it.
    """
    sp = spec(name)
    grid = tuple(sp.frames) or (sp.default,)
    if n is None:
        return grid
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ValueError(f"n must be a positive integer, got {n!r}")
    if n >= len(grid):
        return grid
    if n == 1:
        return (sp.default,)
    idx = sorted({round(i * (len(grid) - 1) / (n - 1)) for i in range(n)})
    picked = [grid[i] for i in idx]
    if sp.position_in(picked, sp.default) is None:
        i_def = sp.position_in(grid, sp.default)
        nearest = min(range(len(idx)), key=lambda j: abs(idx[j] - i_def))
        picked[nearest] = sp.default
    return tuple(picked)


def frame_axis(name: str, values: Sequence | None = None):
    """A :class:`ehdob_core.kernel_free.Axis` for ``name``: the slider's caption, unit and readout."""
    from .kernel_free import Axis

    sp = spec(name)
    values = tuple(frame_values(name) if values is None else values)
    return Axis(name=name, label=sp.symbol, values=values, unit=sp.unit,
                labels=tuple(sp.format(v, unit=False) for v in values))


def widget(name: str, value=None, *, description: str | None = None, width: str = "420px", **kwargs):
    """An ipywidgets control for setting ``name`` (``continuous_update=False``).

    Parameters
    ----------
    name : str
        A key of :data:`SLIDERS` (or ``"k_preset"``).
    value : optional
        Initial value in SI units (default: the spec's default).  A series
        value that is not a position is added as an extra position.
    description : str, optional
        Caption (default :attr:`SliderSpec.description`).
    width : str
        CSS width of the control; the caption gets the room it needs
        (``description_width="initial"``), so it is never cut off.
    **kwargs :
        Passed to the ipywidgets constructor.

    Returns
    -------
    ipywidgets.SelectionSlider, FloatSlider or Dropdown
        Its ``.value`` is the setting in SI units.
    """
    import ipywidgets as W

    sp = spec(name)
    value = sp.default if value is None and sp.default is not None else value
    common = dict(description=sp.description if description is None else description,
                  style={"description_width": "initial"}, layout=W.Layout(width=width))
    common.update(kwargs)
    if sp.kind == "linear":
        return W.FloatSlider(value=float(value), min=sp.lo, max=sp.hi, step=sp.step,
                             readout_format=sp.readout_format, continuous_update=False, **common)
    options = list(zip(sp.labels, sp.values))
    pos = sp.position(value)
    if pos is None:
        if sp.kind == "choice":
            raise ValueError(f"{name} must be one of {list(sp.values)}, got {value!r}")
        options.append((sp.format(value, unit=False), float(value)))
        options.sort(key=lambda o: o[1])
    else:
        value = sp.values[pos]
    if sp.kind == "choice":
        return W.Dropdown(options=options, value=value, **common)
    return W.SelectionSlider(options=options, value=value, continuous_update=False, **common)


# ---------------------------------------------------------------------------
# keyboard: Notebook 7 takes arrow keys in command mode before the slider does
# ---------------------------------------------------------------------------
#: Installed once per page with the live widgets.  JupyterLab and Notebook 7 run
#: their keyboard shortcuts from a keydown listener on ``document``; Notebook 7
#: registers it in the *capture* phase, so a command-mode shortcut (ArrowUp /
#: ArrowDown: select the neighbouring cell; ArrowLeft / ArrowRight are swallowed
#: too) takes the key before the focused slider handle or drop-down and calls
#: preventDefault and stopPropagation.  Lumino's shortcut matcher walks from the
#: event target up and gives up at the first element carrying
#: ``data-lm-suppress-shortcuts``; the focused control itself matches the
#: command-mode selector (``... :focus``), so the attribute must be on the
#: control.  This listener (capture phase on ``window``, which runs before any
#: listener on ``document``) sets it on the focused ipywidgets control for the
#: navigation keys only (arrows, PageUp/PageDown, Home/End, no modifier) and
#: removes it for every other key, so Shift+Enter, Esc and the other
#: shortcuts keep working while a slider has the focus.
KEYBOARD_JS = r"""
(function () {
  if (window.__ehdobSliderKeys) { return; }
  window.__ehdobSliderKeys = true;
  var NAV = {ArrowUp: 1, ArrowDown: 1, ArrowLeft: 1, ArrowRight: 1, PageUp: 1, PageDown: 1, Home: 1, End: 1};
  var CONTROLS = ".widget-slider, .jupyter-widget-slider, .widget-dropdown, .widget-select, .widget-radio, " +
                 ".widget-toggle-buttons";
  window.addEventListener("keydown", function (ev) {
    var t = ev.target;
    if (!t || !t.closest || !t.closest(CONTROLS)) { return; }
    if (NAV[ev.key] && !ev.ctrlKey && !ev.metaKey && !ev.altKey) {
      t.setAttribute("data-lm-suppress-shortcuts", "true");
    } else {
      t.removeAttribute("data-lm-suppress-shortcuts");
    }
  }, true);
})();
"""


# ---------------------------------------------------------------------------
# mouse: the end of a slider drag restyled the whole notebook page
# ---------------------------------------------------------------------------
#: Installed with :data:`KEYBOARD_JS`.  noUiSlider (the slider of ipywidgets)
#: sets ``document.body.style.cursor`` to the handle's cursor when a mouse drag
#: starts and clears it when the drag ends.  ``cursor`` is an inherited
#: property, so each of the two changes makes the browser recompute the style
#: of every element of the page: measured in Notebook 7 with every cell in the
#: DOM, 8,202 elements and 180-310 ms of the page's main thread after the mouse
#: release on chapter 2's τ slider (the kernel's update took 25 ms).  A rule of
#: specificity 0 (``:where``: any rule of the page still wins) gives the
#: children of ``<body>`` the cursor they had anyway (``auto``), so a change of
#: the body's own cursor stops there.  What it costs: while the button is held,
#: the pointer keeps the page's own cursors instead of the handle's.
#: (Lumino's own drags set ``cursor: inherit !important`` on every element,
#: which still wins.)
CURSOR_JS = r"""
(function () {
  if (document.getElementById("ehdob-drag-cursor")) { return; }
  var st = document.createElement("style");
  st.id = "ehdob-drag-cursor";
  st.textContent = ":where(body > *) { cursor: auto; }";
  document.head.appendChild(st);
})();
"""


def live_page_fix():
    """An ``IPython.display.Javascript`` for a live Jupyter page with sliders.

    Arrow keys stay in a focused slider in Notebook 7 (:data:`KEYBOARD_JS`)
    and the end of a mouse drag no longer restyles the whole page
    (:data:`CURSOR_JS`).  Displayed once by :func:`ehdob_core.chapter.setup`
    and by every explorer and the dashboard in a Jupyter server (the scripts
    return at once when already installed).
    """
    from IPython.display import Javascript

    return Javascript(KEYBOARD_JS + CURSOR_JS)
