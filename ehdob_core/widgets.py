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

``force=True`` skips the two *sufficient* tests (the simulator's own checks
remain), to show that a failed sufficient condition need not mean instability.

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
import math
import time
import traceback
import warnings
from collections import OrderedDict

import numpy as np
import PIL.Image
from matplotlib.figure import Figure
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.lines import Line2D
from matplotlib.text import Text
from matplotlib.ticker import MaxNLocator

from .params import PAPER, PaperParams
from .simulate import (DEFAULT_H, SCHEMES, SimulationDiverged, sampled_spectral_radius, simulate,
                       single_blas_thread)
from . import dob, gsmc

__all__ = [
    "DASHBOARD_H", "DEFAULT_SETTINGS", "K_PRESETS", "SCHEME_LABELS", "SCHEME_COLORS", "TuningDashboard",
    "decimate_minmax", "run_metrics", "resolve_k", "poles_from_settings", "safety_problems",
    "single_blas_thread",
]

#: Integration step of the dashboard, s (see the module docstring).
DASHBOARD_H = 1e-4

SCHEME_LABELS = {"pid": "PID", "pid+dob": "PID+DOB", "gsmc": "GSMC", "dob+gsmc": "DOB+GSMC"}
SCHEME_COLORS = {"pid": "#1f77b4", "pid+dob": "#2ca02c", "gsmc": "#9467bd", "dob+gsmc": "#d62728"}

#: The paper's k with k₁ negated: A_n − b_n k then has an eigenvalue with positive real part.
UNSTABLE_K = (-PAPER.k[0], PAPER.k[1], PAPER.k[2])

#: k presets: key → (label, kind, data).  ``kind`` is "fixed" (data = k),
#: "lqr" (data = (Q, R) for :func:`ehdob_core.gsmc.lqr_gain`), "place" (data =
#: poles for :func:`ehdob_core.gsmc.place_gain`), or one of "poles" / "lqr-custom" /
#: "manual", which read the pole, LQR-weight or k₁…k₃ settings.
#:
#: :meta hide-value:
K_PRESETS: dict[str, tuple[str, str, object]] = OrderedDict([
    ("paper", ("paper's k (Sec. 4)", "fixed", PAPER.k)),
    ("lqr", ("LQR, Q = diag(0.1, 0, 0), R = 1 (gives the paper's k₁ only)", "lqr", ((0.1, 0.0, 0.0), 1.0))),
    ("poles-10", ("poles −10, −20, −30 rad/s", "place", (-10.0, -20.0, -30.0))),
    ("poles-30", ("poles −30, −40, −50 rad/s", "place", (-30.0, -40.0, -50.0))),
    ("poles-50", ("poles −50, −60, −70 rad/s", "place", (-50.0, -60.0, -70.0))),
    ("poles", ("poles from the sliders (ω_c, ζ, p₃)", "poles", None)),
    ("lqr-custom", ("LQR weights from the sliders", "lqr-custom", None)),
    ("manual", ("manual k₁, k₂, k₃", "manual", None)),
    ("unstable", ("unsafe example: k₁ < 0 (not Hurwitz)", "fixed", UNSTABLE_K)),
])

#: Everything :meth:`TuningDashboard.update` accepts, with its default.
DEFAULT_SETTINGS: dict[str, object] = dict(
    schemes=("pid", "pid+dob", "dob+gsmc"),   # the three schemes of the paper's Fig. 3
    tau=PAPER.tau,                    # Q-filter time constant, s (Eq. (7))
    q=PAPER.q,                        # switching gain, V (Eq. (10))
    k_preset="paper",                 # key of K_PRESETS
    pole_omega=30.0,                  # "poles": natural frequency of the complex pair, rad/s
    pole_zeta=0.8,                    # "poles": its damping ratio (0 < ζ < 1)
    pole_p3=60.0,                     # "poles": the real pole is at −p₃, rad/s
    lqr_q1=0.1, lqr_q2=1e-8, lqr_q3=1e-8, lqr_r=1.0,   # "lqr-custom": Q = diag(q1, q2, q3), R
    k1=PAPER.k[0], k2=PAPER.k[1], k3=PAPER.k[2],       # "manual"
    switch="sgn",                     # "sgn" | "sat" | "eq" (Eq. (10)'s sgn(s), a boundary layer, ideal sliding)
    phi=10.0,                         # boundary-layer width for "sat", unit of s
    amplitude=PAPER.amplitude,        # reference amplitude, deg
    frequency=PAPER.frequency,        # reference frequency, Hz
    Ts=None,                          # None = continuous controller, else sample time, s
    h=DASHBOARD_H,                    # integration step, s
    t_final=2.0,                      # simulated time, s
    K_a=PAPER.K_a, omega_h=PAPER.omega_h, xi_h=PAPER.xi_h,   # the *actual* plant (model error)
    force=False,                      # simulate even if a sufficient stability test fails
)

_PARAM_KEYS = ("tau", "q", "amplitude", "frequency", "K_a", "omega_h", "xi_h")
_REAL_SETTINGS = ("tau", "q", "pole_omega", "pole_zeta", "pole_p3", "lqr_q1", "lqr_q2", "lqr_q3", "lqr_r",
                  "k1", "k2", "k3", "phi", "amplitude", "frequency", "h", "t_final", "K_a", "omega_h", "xi_h")


def _invalid_setting(name, val) -> str:
    """Why a setting's value has the wrong type ('' if acceptable); range checks happen downstream."""
    real = not isinstance(val, bool) and isinstance(val, (int, float, np.integer, np.floating)) and np.isfinite(val)
    if name in _REAL_SETTINGS and not real:
        return "must be a finite real number"
    if name == "Ts" and val is not None and not real:
        return "must be None (continuous) or a finite sample time in s"
    if name == "schemes" and not (isinstance(val, str) or (isinstance(val, (tuple, list, set))
                                                          and all(isinstance(v, str) for v in val))):
        return "must be a scheme name or a sequence of them"
    if name in ("force",) and not isinstance(val, (bool, np.bool_)):
        return "must be True or False"
    return ""


# ---------------------------------------------------------------------------
# helpers (no widgets needed)
# ---------------------------------------------------------------------------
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


def run_metrics(res) -> dict:
    """The dashboard's metrics of one :class:`~ehdob_core.SimResult` (whole run unless stated).

    ``rms_e``, ``max_e`` (deg); ``rms_e_late`` (deg, second half of the run);
    ``tv_v`` (V, Σ|Δv|), ``max_v`` (V); ``switching_rate`` (sign changes of the
    switch value per second, 0 without a GSMC); ``max_d_tilde`` (V, max |d − d̂|
    with a DOB, max |d| without; None for PID — Theorem 1 asks q > |d̃|).
    """
    T = float(res.t[-1])
    m = dict(
        rms_e=res.rms(),
        max_e=res.max_abs(),
        rms_e_late=res.rms(T / 2, T),
        tv_v=res.total_variation(signal="v"),
        max_v=res.max_abs(signal="v"),
        switching_rate=res.switching_rate(),
        max_d_tilde=None,
    )
    if res.s is not None:
        dt = res.d - res.d_hat if res.d_hat is not None else res.d
        m["max_d_tilde"] = float(np.max(np.abs(dt)))
    return m


def poles_from_settings(omega: float, zeta: float, p3: float) -> tuple[complex, complex, complex]:
    """−ω(ζ ± j√(1−ζ²)) and −p₃: a complex pair and a real pole (always distinct, so placeable)."""
    if not (np.isfinite(omega) and omega > 0 and np.isfinite(p3) and p3 > 0):
        raise ValueError(f"pole magnitudes must be finite and > 0 rad/s, got ω_c = {omega!r}, p₃ = {p3!r}")
    if not (0 < zeta < 1):
        raise ValueError(f"the pole pair's damping ratio must satisfy 0 < ζ < 1, got {zeta!r}")
    wd = omega * math.sqrt(1 - zeta**2)
    return (complex(-zeta * omega, wd), complex(-zeta * omega, -wd), complex(-p3, 0.0))


def resolve_k(settings: dict, params: PaperParams = PAPER) -> tuple[tuple[float, float, float], str]:
    """The gain k of Eq. (10) that the settings ask for, and a one-line description.

    Raises ValueError for an unknown preset or settings the design functions reject.
    """
    key = settings.get("k_preset", "paper")
    if key not in K_PRESETS:
        raise ValueError(f"unknown k preset {key!r}; valid: {', '.join(K_PRESETS)}")
    label, kind, data = K_PRESETS[key]
    if kind == "fixed":
        k = params.k if key == "paper" else data
    elif kind == "lqr":
        Q, R = data
        k = gsmc.lqr_gain(params, Q, R)
    elif kind == "place":
        k = gsmc.place_gain(params, data)
    elif kind == "poles":
        poles = poles_from_settings(settings["pole_omega"], settings["pole_zeta"], settings["pole_p3"])
        k = gsmc.place_gain(params, poles)
        label = "poles " + ", ".join(_fmt_pole(p) for p in poles) + " rad/s"
    elif kind == "lqr-custom":
        Q = (settings["lqr_q1"], settings["lqr_q2"], settings["lqr_q3"])
        k = gsmc.lqr_gain(params, Q, settings["lqr_r"])
        label = f"LQR, Q = diag({Q[0]:.3g}, {Q[1]:.3g}, {Q[2]:.3g}), R = {settings['lqr_r']:.3g}"
    else:  # manual
        k = (settings["k1"], settings["k2"], settings["k3"])
        label = "manual k"
    k = tuple(float(x) for x in np.asarray(k, float).ravel())
    return k, label


def _fmt(x, fmt: str = "g") -> str:
    """``format(float(x), fmt)``, or ``repr(x)`` for a value that is not a number."""
    try:
        return format(float(x), fmt)
    except (TypeError, ValueError):
        return repr(x)


def _fmt_pole(p: complex) -> str:
    if abs(p.imag) < 1e-9:
        return f"{p.real:.4g}"
    return f"{p.real:.4g}{'+' if p.imag > 0 else '−'}{abs(p.imag):.4g}j"


def safety_problems(scheme: str, params: PaperParams) -> list[str]:
    """Why the theory says ``scheme`` is unsafe with ``params`` (empty list if it is not).

    DOB schemes: the small-gain test ‖QΔ‖∞ < 1 of the inner loop; GSMC schemes:
    Theorem 1's structural conditions (A_n − b_n k Hurwitz, c·b_n > 0).
    """
    out = []
    if "dob" in scheme:
        sg = _small_gain(params)
        if not sg < 1:
            out.append(f"inner DOB loop not robustly stable: small-gain test ‖QΔ‖∞ = {sg:.3g} ≥ 1 "
                       f"at τ = {params.tau:.4g} s (model error too large for this Q bandwidth: "
                       f"increase τ, or reduce the plant/model mismatch)")
    if "gsmc" in scheme:
        chk = gsmc.check_theorem1(params)
        if not chk.ok:
            out.append("Theorem 1 fails: " + "; ".join(chk.messages))
    return out


_SG_CACHE: "OrderedDict[tuple, float]" = OrderedDict()


def _small_gain(params: PaperParams) -> float:
    key = (params.plant, params.nominal, params.tau)
    if key not in _SG_CACHE:
        _SG_CACHE[key] = dob.small_gain_margin(params)
        if len(_SG_CACHE) > 512:
            _SG_CACHE.popitem(last=False)
    return _SG_CACHE[key]


def _nice_limits(arrays, nbins: int = 5, margin: float = 0.02) -> tuple[float, float]:
    """Round y-limits enclosing every array (tick-aligned, as matplotlib's ``round_numbers``)."""
    finite = [a[np.isfinite(a)] for a in arrays if np.size(a)]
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


def _relevant_params(scheme: str, params: PaperParams, base: PaperParams) -> PaperParams:
    """``params`` with the fields ``scheme`` does not use reset to ``base`` (a cache key).

    τ only enters the DOB; k and q only the GSMC; k_p, k_i, k_d only the PID.
    """
    rep = {}
    if "dob" not in scheme:
        rep["tau"] = base.tau
    if "gsmc" not in scheme:
        rep.update(k=base.k, q=base.q)
    else:
        rep.update(k_p=base.k_p, k_i=base.k_i, k_d=base.k_d)
    return params.replace(**rep)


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
        Points per plotted line after min/max decimation.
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

    def __init__(self, params: PaperParams = PAPER, *, max_points: int = 2000, figsize=(9.6, 6.4),
                 dpi: int = 72, cache_size: int = 64, png_compress_level: int = 1, **settings):
        unknown = sorted(set(settings) - set(DEFAULT_SETTINGS))
        if unknown:
            raise ValueError(f"unknown setting(s) {unknown}; valid: {', '.join(DEFAULT_SETTINGS)}")
        self.params = params
        self.settings = dict(DEFAULT_SETTINGS)
        self.settings.update(settings)
        self.max_points = int(max_points)
        self.dpi = dpi
        self.cache_size = int(cache_size)
        self.png_compress_level = int(png_compress_level)
        self._cache: OrderedDict = OrderedDict()
        self._ui = None
        self._busy = False
        self.png: bytes = b""
        self.last: dict | None = None
        self._build_figure(figsize)

    # ---------------------------------------------------------------- figure
    def _build_figure(self, figsize):
        fig = Figure(figsize=figsize, dpi=self.dpi)
        FigureCanvasAgg(fig)
        axs = fig.subplots(2, 2, sharex=True)
        fig.subplots_adjust(left=0.08, right=0.985, top=0.89, bottom=0.13, hspace=0.3, wspace=0.22)
        self.fig = fig
        self.axes = dict(e=axs[0, 0], v=axs[0, 1], d=axs[1, 0], s=axs[1, 1])
        titles = dict(e="tracking error e = y_d − y", v="controller output v",
                      d="disturbance d (solid) and estimate d̂ (dashed)", s="switching function s, Eq. (9)")
        ylabels = dict(e="e (deg)", v="v (V)", d="d, d̂ (V)", s="s (deg/s²)")
        # Fixed title/label positions and few ticks: matplotlib's automatic title and
        # label placement measures every tick label on every draw, and text is most
        # of the cost of a redraw.
        for key, ax in self.axes.items():
            ax.set_title(titles[key], fontsize=10, y=1.0)
            ax.set_ylabel(ylabels[key])
            ax.yaxis.set_label_coords(-0.1, 0.5)
            ax.locator_params(nbins=5)
            ax.tick_params(labelsize=8.5)
            ax.grid(True, alpha=0.3)
        for key in ("d", "s"):
            self.axes[key].set_xlabel("t (s)")
            self.axes[key].xaxis.set_label_coords(0.5, -0.11)
        self.lines = {}
        for sch in SCHEMES:
            col = SCHEME_COLORS[sch]
            L = dict(e=self.axes["e"].plot([], [], color=col, lw=1.1)[0],
                     v=self.axes["v"].plot([], [], color=col, lw=0.8)[0])
            if "dob" in sch:
                L["d"] = self.axes["d"].plot([], [], color=col, lw=1.1)[0]
                L["d_hat"] = self.axes["d"].plot([], [], color=col, lw=1.1, ls="--")[0]
            if "gsmc" in sch:
                L["s"] = self.axes["s"].plot([], [], color=col, lw=0.9)[0]
            self.lines[sch] = L
        self._empty_text = {
            key: self.axes[key].text(0.5, 0.5, "", transform=self.axes[key].transAxes, ha="center",
                                     va="center", color="0.4", fontsize=9)
            for key in self.axes
        }
        self._legend_handles = {sch: Line2D([], [], color=SCHEME_COLORS[sch], lw=2) for sch in SCHEMES}
        self._legend = None
        self._warn_text = fig.text(0.01, 0.005, "", ha="left", va="bottom", fontsize=8, color="#b00000")
        self._dyn_texts = [self._warn_text, *self._empty_text.values()]
        self._bg = None
        self._bg_key = None
        self.full_redraws = 0

    # ---------------------------------------------------------------- core
    def _settings_with(self, settings: dict) -> dict:
        unknown = sorted(set(settings) - set(DEFAULT_SETTINGS))
        if unknown:
            raise ValueError(f"unknown setting(s) {unknown}; valid: {', '.join(DEFAULT_SETTINGS)}")
        st = dict(self.settings)
        self._rejected = []
        for name, val in settings.items():
            why = _invalid_setting(name, val)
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
        k, _ = resolve_k(st, self.params)
        params = self.params.replace(k=k, **{name: st[name] for name in _PARAM_KEYS})
        return self._sim_kwargs(scheme, params, st)

    def _sim_kwargs(self, scheme, params, st) -> dict:
        has_s = "gsmc" in scheme
        switch = st["switch"] if has_s else "sgn"
        return dict(t_final=float(st["t_final"]), Ts=st["Ts"], switch=switch,
                    phi=float(st["phi"]) if (has_s and switch == "sat") else None,
                    h=float(st["h"]), params=_relevant_params(scheme, params, self.params))

    def _run(self, scheme: str, params: PaperParams, st: dict) -> dict:
        """Simulate one scheme (or fetch it from the cache): dict(ok, problems, metrics, arrays, ...)."""
        kw = self._sim_kwargs(scheme, params, st)
        key = (scheme, bool(st["force"]), tuple(sorted((n, v) for n, v in kw.items())))
        if key in self._cache:
            self._cache.move_to_end(key)
            return self._cache[key]
        p = kw["params"]
        entry = dict(ok=False, problems=[], notes=[], metrics=None, arrays=None,
                     small_gain=_small_gain(p) if "dob" in scheme else None)
        theory = safety_problems(scheme, p)
        sampled = self._sampling_problem(scheme, p, kw["Ts"])
        if theory and not st["force"]:
            entry["problems"] = theory
        elif sampled:
            entry["problems"] = [sampled]
        else:
            try:
                with warnings.catch_warnings():
                    warnings.simplefilter("ignore")     # python-control's "unused output" notes
                    res = simulate(scheme, **kw)
            except SimulationDiverged as ex:
                entry["problems"] = [f"the simulation diverged: {ex}"]
            except (ValueError, np.linalg.LinAlgError) as ex:
                entry["problems"] = [f"rejected by the simulator: {ex}"]
            else:
                entry["ok"] = True
                entry["metrics"] = run_metrics(res)
                entry["arrays"] = self._decimated(res)
                if theory:
                    entry["notes"].append("a sufficient stability test fails (" + "; ".join(theory)
                                          + "), yet this run stays bounded: the test is only sufficient")
                md = entry["metrics"]["max_d_tilde"]
                if md is not None and not p.q > md:
                    entry["notes"].append(f"Theorem 1's condition (2) q > |d̃| is violated during the run: "
                                          f"q = {p.q:.3g} V, max |d̃| = {md:.3g} V")
        if self.cache_size > 0:
            self._cache[key] = entry
            while len(self._cache) > self.cache_size:
                self._cache.popitem(last=False)
        return entry

    _rho_cache: "OrderedDict[tuple, float]" = OrderedDict()

    @classmethod
    def _sampling_problem(cls, scheme, params, Ts) -> str | None:
        """Ts too long?  One spectral-radius evaluation (the simulator would also bisect for the bound)."""
        if Ts is None:
            return None
        key = (scheme, params, float(Ts))
        if key not in cls._rho_cache:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                try:
                    cls._rho_cache[key] = sampled_spectral_radius(scheme, float(Ts), params)
                except (ValueError, np.linalg.LinAlgError):
                    cls._rho_cache[key] = None        # let the simulator say what is wrong
            if len(cls._rho_cache) > 256:
                cls._rho_cache.popitem(last=False)
        rho = cls._rho_cache[key]
        if rho is None or rho < 1:
            return None
        return (f"sampling too slow: with the controller sampled at Ts = {Ts:g} s the loop (switching "
                f"frozen) has spectral radius {rho:.4g} ≥ 1 (ehdob_core.critical_sample_time gives the "
                f"longest stable Ts)")

    def _decimated(self, res) -> dict:
        out = {}
        names = ["e", "v", "d"] + (["d_hat"] if res.d_hat is not None else []) + (["s"] if res.s is not None else [])
        for name in names:
            out[name] = decimate_minmax(res.t, getattr(res, name), self.max_points)
        return out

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
        ValueError
            Only for an unknown setting *name* (a programming error).  Unsafe
            or invalid *values* give ``status="warning"`` and a message.
        """
        with single_blas_thread():
            return self._update(settings)

    def _update(self, settings: dict) -> dict:
        t0 = time.perf_counter()
        st = self._settings_with(settings)
        self.settings = st
        out = dict(status="ok", message="", problems={}, notes={}, metrics={}, small_gain={}, k=None,
                   k_label="", sliding_poles=None, settings=dict(st), timing={})
        entries = {}
        try:
            bad = [s for s in st["schemes"] if s not in SCHEMES]
            if bad:
                raise ValueError(f"unknown scheme(s) {bad}; valid: {', '.join(SCHEMES)}")
            k, k_label = resolve_k(st, self.params)
            params = self.params.replace(k=k, **{name: float(st[name]) for name in _PARAM_KEYS})
        except (ValueError, TypeError, np.linalg.LinAlgError) as ex:
            for sch in st["schemes"] or ("all",):
                out["problems"][sch] = [f"invalid settings: {ex}"]
        else:
            out["k"], out["k_label"] = k, k_label
            out["sliding_poles"] = np.linalg.eigvals(gsmc.closed_loop_matrix(params))
            for sch in st["schemes"]:
                try:
                    entry = self._run(sch, params, st)
                except (ValueError, TypeError, np.linalg.LinAlgError) as ex:   # e.g. Ts or h not a number
                    entry = dict(ok=False, problems=[f"invalid settings: {ex}"], notes=[], metrics=None,
                                 arrays=None, small_gain=None)
                entries[sch] = entry
                if entry["problems"]:
                    out["problems"][sch] = list(entry["problems"])
                if entry["notes"]:
                    out["notes"][sch] = list(entry["notes"])
                if entry["ok"]:
                    out["metrics"][sch] = dict(entry["metrics"])
                if entry["small_gain"] is not None:
                    out["small_gain"][sch] = entry["small_gain"]
        t1 = time.perf_counter()
        if out["problems"] or self._rejected:
            out["status"] = "warning"
            out["message"] = "\n".join(self._rejected + [f"{SCHEME_LABELS.get(s, s)} not shown: {msg}"
                                                         for s, msgs in out["problems"].items() for msg in msgs])
        elif not st["schemes"]:
            out["message"] = "no scheme selected"
        else:
            out["message"] = "all selected schemes simulated; no stability test failed"
        self._draw(st, entries, out)
        t2 = time.perf_counter()
        out["timing"] = dict(simulate=t1 - t0, draw=t2 - t1, total=t2 - t0)
        self.last = out
        if self._ui is not None:
            self._show(out)
        return out

    def _draw(self, st, entries, out):
        """Update the lines in place and render the PNG.

        The static part of the figure (axes, ticks, labels, titles, legend) is
        rendered once and cached; while the rounded axis limits and the set of
        shown schemes stay the same, an update only restores that background and
        draws the lines and the two status texts on it (blitting).  Text is most
        of the cost of a full matplotlib draw.
        """
        try:
            T = float(st["t_final"])
        except (TypeError, ValueError):
            T = float("nan")
        T = T if np.isfinite(T) and T > 0 else DEFAULT_SETTINGS["t_final"]
        shown = [s for s in SCHEMES if s in entries and entries[s]["ok"]]
        data = {key: [] for key in self.axes}
        for sch, L in self.lines.items():
            arr = entries[sch]["arrays"] if sch in shown else None
            for name, line in L.items():
                if arr is not None and name in arr:
                    line.set_data(*arr[name])
                    data["d" if name == "d_hat" else name].append(arr[name][1])
                else:
                    line.set_data([], [])
        limits = []
        for key, ax in self.axes.items():
            lo, hi = _nice_limits(data[key])
            plo, phi_ = ax.get_ylim()
            # hysteresis: keep the current limits while the data fill most of them,
            # so small slider moves reuse the cached background
            if self._bg is not None and plo <= lo and hi <= phi_ and (hi - lo) >= 0.6 * (phi_ - plo):
                lo, hi = plo, phi_
            elif self._bg is not None and (lo < plo or hi > phi_):
                lo, hi = _nice_limits(data[key], margin=0.12)     # growing: leave headroom
            if ax.get_xlim() != (0.0, T):
                ax.set_xlim(0.0, T)
            if (lo, hi) != (plo, phi_):
                ax.set_ylim(lo, hi)
            limits.append((lo, hi))
        need = dict(d=[s for s in shown if "dob" in s], s=[s for s in shown if "gsmc" in s], e=shown, v=shown)
        hint = dict(d="no DOB scheme shown", s="no GSMC scheme shown", e="nothing to show", v="nothing to show")
        for key, txt in self._empty_text.items():
            txt.set_text("" if need[key] else hint[key])
        warn = [f"{SCHEME_LABELS.get(s, s)} not shown: {msgs[0][:110]}" for s, msgs in out["problems"].items()]
        self._warn_text.set_text("\n".join(warn[:3]))

        canvas = self.fig.canvas
        bg_key = (tuple(limits), T, tuple(shown))
        dynamic = [ln for L in self.lines.values() for ln in L.values()] + self._dyn_texts
        drawn = [a for a in dynamic if not isinstance(a, Text) or a.get_text()]
        if self._bg is None or self._bg_key != bg_key:
            if self._legend is not None:
                self._legend.remove()
                self._legend = None
            if shown:
                self._legend = self.fig.legend([self._legend_handles[s] for s in shown],
                                               [SCHEME_LABELS[s] for s in shown], loc="upper center",
                                               bbox_to_anchor=(0.5, 1.0), ncol=len(shown), fontsize=9,
                                               borderaxespad=0.2, frameon=False)
            for a in dynamic:
                a.set_visible(False)
            canvas.draw()
            self._bg = canvas.copy_from_bbox(self.fig.bbox)
            self._bg_key = bg_key
            for a in dynamic:
                a.set_visible(True)
            self.full_redraws += 1
        else:
            canvas.restore_region(self._bg)
        for a in drawn:
            self.fig.draw_artist(a)
        w, h = canvas.get_width_height()
        img = PIL.Image.frombuffer("RGBA", (w, h), canvas.buffer_rgba(), "raw", "RGBA", 0, 1)
        buf = io.BytesIO()
        img.convert("RGB").save(buf, format="png", compress_level=self.png_compress_level)
        self.png = buf.getvalue()

    # ---------------------------------------------------------------- HTML
    @staticmethod
    def settings_text(st: dict) -> str:
        """One line summarising the settings that shape the plot."""
        def g(name, fmt="g"):
            return _fmt(st[name], fmt)
        tsd = "continuous controller" if st["Ts"] is None else f"Ts = {g('Ts')} s"
        sw = st["switch"] if st["switch"] != "sat" else f"sat, φ = {g('phi', '.3g')}"
        return (f"τ = {g('tau', '.4g')} s, q = {g('q', '.3g')} V, switch = {sw}, {tsd}, reference "
                f"{g('amplitude')} deg at {g('frequency')} Hz, window {g('t_final')} s, h = {g('h')} s")

    @classmethod
    def status_html(cls, out: dict) -> str:
        """The status line as HTML: a warning box when something is not shown."""
        text = html.escape(cls.settings_text(out["settings"]))
        head = f'<div class="ehdob-dash-settings" style="color:#444">{text}</div>'
        return head + cls._status_box(out)

    @staticmethod
    def _status_box(out: dict) -> str:
        if out["problems"]:
            items = "".join(f"<li><b>{html.escape(SCHEME_LABELS.get(s, s))}</b>: {html.escape(m)}</li>"
                            for s, msgs in out["problems"].items() for m in msgs)
            return ('<div class="ehdob-dash-warning" style="border-left:5px solid #d97706;background:#fff7e6;'
                    'padding:6px 10px;margin:4px 0;color:#5c3b00">'
                    '<b>&#9888; Unsafe or invalid settings: these schemes are not plotted.</b>'
                    f'<ul style="margin:4px 0 0 0">{items}</ul></div>')
        if out.get("k") is None:
            return '<div class="ehdob-dash-ok" style="color:#555">no scheme selected</div>'
        poles = ", ".join(_fmt_pole(complex(p)) for p in np.sort_complex(out["sliding_poles"]))
        return ('<div class="ehdob-dash-ok" style="border-left:5px solid #2e7d32;background:#eef7ee;'
                'padding:6px 10px;margin:4px 0;color:#1b4d1e">'
                f'&#10003; {html.escape(out["message"])}. k = [{", ".join(f"{x:.4g}" for x in out["k"])}] '
                f'({html.escape(out["k_label"])}); sliding poles eig(A<sub>n</sub> − b<sub>n</sub>k): {poles}'
                f' &nbsp;<span style="color:#777">({out["timing"].get("total", 0) * 1e3:.0f} ms)</span></div>')

    @staticmethod
    def metrics_html(out: dict) -> str:
        """The metrics table (one row per selected scheme) and the notes, as HTML."""
        st = out["settings"]
        cell = 'style="padding:2px 8px;text-align:right"'
        head = ("<tr><th style='text-align:left'>scheme</th><th>RMS e (deg)</th><th>max |e| (deg)</th>"
                f"<th>RMS e, 2nd half (deg)</th><th>TV(v) (V)</th><th>max |v| (V)</th>"
                "<th>switching rate (1/s)</th><th>max |d̃| (V) vs q</th><th>‖QΔ‖<sub>∞</sub></th></tr>")
        rows, notes = [], []
        for sch in st["schemes"]:
            name = html.escape(SCHEME_LABELS.get(sch, sch))
            m = out["metrics"].get(sch)
            sg = out["small_gain"].get(sch)
            sg_txt = "—" if sg is None else f"{sg:.3f}"
            notes += [f"<li><b>{name}</b>: {html.escape(n)}</li>" for n in out["notes"].get(sch, [])]
            if m is None:
                why = "; ".join(out["problems"].get(sch, ["not simulated"]))
                rows.append(f'<tr style="color:#a33"><td>{name}</td><td colspan="7" style="padding:2px 8px">'
                            f'not shown: {html.escape(why[:140])}</td><td {cell}>{sg_txt}</td></tr>')
                continue
            dt = "—" if m["max_d_tilde"] is None else f"{m['max_d_tilde']:.3g} vs {st['q']:.3g}"
            vals = [f"{m['rms_e']:.4g}", f"{m['max_e']:.4g}", f"{m['rms_e_late']:.4g}", f"{m['tv_v']:.4g}",
                    f"{m['max_v']:.4g}", f"{m['switching_rate']:.4g}", dt, sg_txt]
            rows.append(f"<tr><td style='padding:2px 8px'>{name}</td>"
                        + "".join(f"<td {cell}>{v}</td>" for v in vals) + "</tr>")
        ts_note = "" if st["Ts"] is None else f" with the controller sampled at Ts = {_fmt(st['Ts'])} s"
        notes_html = f'<ul style="font-size:85%;margin:4px 0">{"".join(notes)}</ul>' if notes else ""
        return ('<table class="ehdob-dash-metrics" style="border-collapse:collapse;font-size:90%">'
                f"{head}{''.join(rows)}</table>{notes_html}"
                f'<div style="font-size:80%;color:#666">chattering measures (TV, switching rate) computed '
                f'at the integration step h = {_fmt(st["h"])} s{ts_note}; with switch = sgn they scale with 1/h. '
                "Theorem 1 asks q &gt; |d̃| (condition (2)).</div>")

    # ---------------------------------------------------------------- widgets
    @property
    def ui(self):
        """The ipywidgets layout (built on first use; then shows the current update)."""
        if self._ui is None:
            self._build_ui()
            self._on_change()
        return self._ui

    def _repr_mimebundle_(self, **kwargs):
        return self.ui._repr_mimebundle_(**kwargs)

    def _build_ui(self):
        import ipywidgets as W

        st = self.settings
        wide = W.Layout(width="360px")
        style = {"description_width": "120px"}
        nc = dict(continuous_update=False, layout=wide, style=style)   # every change re-simulates
        w = {}
        w["tau"] = W.FloatLogSlider(value=st["tau"], base=10, min=-3.5, max=-0.5, step=0.02,
                                    description="τ (s)", readout_format=".4f", **nc)
        w["q"] = W.FloatSlider(value=st["q"], min=0.0, max=5.0, step=0.05, description="q (V)", **nc)
        w["k_preset"] = W.Dropdown(options=[(v[0], k) for k, v in K_PRESETS.items()], value=st["k_preset"],
                                   description="k", layout=W.Layout(width="480px"), style=style)
        w["pole_omega"] = W.FloatLogSlider(value=st["pole_omega"], base=10, min=0, max=3, step=0.02,
                                           description="ω_c (rad/s)", readout_format=".1f", **nc)
        w["pole_zeta"] = W.FloatSlider(value=st["pole_zeta"], min=0.1, max=0.95, step=0.05,
                                       description="ζ", **nc)
        w["pole_p3"] = W.FloatLogSlider(value=st["pole_p3"], base=10, min=0, max=3.5, step=0.02,
                                        description="p₃ (rad/s)", readout_format=".1f", **nc)
        for i in (1, 2, 3):
            w[f"lqr_q{i}"] = W.FloatLogSlider(value=st[f"lqr_q{i}"], base=10, min=-8, max=4, step=0.1,
                                              description=f"Q{i}{i}", readout_format=".2e", **nc)
        w["lqr_r"] = W.FloatLogSlider(value=st["lqr_r"], base=10, min=-4, max=2, step=0.1,
                                      description="R", readout_format=".2e", **nc)
        for i in (1, 2, 3):
            w[f"k{i}"] = W.FloatText(value=st[f"k{i}"], description=f"k{i}", layout=W.Layout(width="200px"),
                                     style={"description_width": "30px"})
        w["switch"] = W.ToggleButtons(options=[("sgn", "sgn"), ("sat(s/φ)", "sat"), ("eq (ideal)", "eq")],
                                      value=st["switch"], description="switch", style=style)
        w["phi"] = W.FloatLogSlider(value=st["phi"], base=10, min=-2, max=3, step=0.05,
                                    description="φ (sat width)", readout_format=".3g", **nc)
        w["amplitude"] = W.FloatSlider(value=st["amplitude"], min=0.0, max=30.0, step=0.5,
                                       description="amplitude (deg)", **nc)
        w["frequency"] = W.FloatSlider(value=st["frequency"], min=0.1, max=5.0, step=0.1,
                                       description="frequency (Hz)", **nc)
        w["t_final"] = W.FloatSlider(value=st["t_final"], min=0.5, max=5.0, step=0.5,
                                     description="window (s)", **nc)
        ts_opts = [("continuous", 0.0), ("0.1 ms", 1e-4), ("0.5 ms", 5e-4), ("1 ms", 1e-3), ("2 ms", 2e-3),
                   ("3 ms", 3e-3), ("5 ms", 5e-3), ("10 ms", 1e-2)]
        ts_val = 0.0 if st["Ts"] is None else float(st["Ts"])
        if ts_val not in [v for _, v in ts_opts]:
            ts_opts.append((f"{ts_val * 1e3:g} ms", ts_val))
        w["Ts"] = W.Dropdown(options=ts_opts, value=ts_val, description="controller Ts", style=style)
        h_opts = [(f"{h:g} s" + (" (simulator default)" if h == DEFAULT_H else ""), h)
                  for h in sorted({DASHBOARD_H, DEFAULT_H, 2e-5}, reverse=True)]
        if float(st["h"]) not in [v for _, v in h_opts]:
            h_opts.append((f"{st['h']:g} s", float(st["h"])))
        w["h"] = W.Dropdown(options=h_opts, value=float(st["h"]), description="step h", style=style)
        w["K_a"] = W.FloatSlider(value=st["K_a"], min=5.0, max=40.0, step=0.5, description="actual K_a", **nc)
        w["omega_h"] = W.FloatSlider(value=st["omega_h"], min=20.0, max=200.0, step=1.0,
                                     description="actual ω_h (rad/s)", **nc)
        w["xi_h"] = W.FloatSlider(value=st["xi_h"], min=0.05, max=1.0, step=0.01, description="actual ξ_h", **nc)
        w["force"] = W.Checkbox(value=bool(st["force"]), description="simulate even if a sufficient test fails",
                                indent=False)
        self._scheme_boxes = {s: W.ToggleButton(value=s in st["schemes"], description=SCHEME_LABELS[s],
                                                layout=W.Layout(width="110px")) for s in SCHEMES}
        for s, b in self._scheme_boxes.items():
            b.style.text_color = SCHEME_COLORS[s]
        self._w = w

        self._pole_box = W.VBox([w["pole_omega"], w["pole_zeta"], w["pole_p3"]])
        self._lqr_box = W.VBox([w["lqr_q1"], w["lqr_q2"], w["lqr_q3"], w["lqr_r"]])
        self._manual_box = W.HBox([w["k1"], w["k2"], w["k3"]])
        gsmc_box = W.VBox([w["q"], w["k_preset"], self._pole_box, self._lqr_box, self._manual_box,
                           w["switch"], w["phi"]])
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
        self._status = W.HTML()
        self._metrics = W.HTML()
        px = f"{self.fig.get_figwidth() * self.dpi:.0f}px"
        self._image = W.Image(format="png", layout=W.Layout(width="100%", max_width=px))
        reset = W.Button(description="reset to the paper", layout=W.Layout(width="170px"))
        reset.on_click(self._reset)
        top = W.HBox([W.Label("schemes:"), *self._scheme_boxes.values(), reset])
        self._ui = W.VBox([top, tabs, self._status, self._image, self._metrics],
                          layout=W.Layout(width="100%"))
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
                if name == "Ts":
                    val = 0.0 if val is None else val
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
        self._status.value = self.status_html(out)
        self._metrics.value = self.metrics_html(out)
        self._image.value = self.png
