"""Reproduce the paper's Section 4: Figures 2-4, the error table and a verdict.

One code path for the book (notebook 04) and the command line
(``python -m ehdob_core reproduce --out DIR``): both call the functions
below, so the numbers in the rendered table, in the CSV/Markdown files and in
the notebook prose are the same numbers.

* :func:`run_paper_scenario` simulates the paper's Sec. 4 scenario (its
  parameters, x(0) = [0.5°, 0, 0], the 10°, 1 Hz sine) for a set of schemes.
* :func:`error_table` turns runs into rows (RMS and max |e| per time window,
  peak |v|, total variation of v, switching rate); :func:`table_markdown`
  and :func:`table_csv` render them.
* :func:`figure2`, :func:`figure3`, :func:`figure4` rebuild the lost figures
  as :class:`matplotlib.figure.Figure` objects (no pyplot state, Agg-safe).
* :func:`verdict` computes whether the paper's ranking
  "PID > PID+DOB > DOB+GSMC" (in tracking error) holds per window;
  :func:`variants` reruns the comparison under the choices that decide it
  (initial state, gain k, window, continuous or digital sgn);
  :func:`chattering` produces the DOB+GSMC controller output with ideal
  sliding, a digital sgn and a boundary layer for Figure 4.

Every simulation goes through :func:`simulate`, a memoised wrapper around
:func:`ehdob_core.simulate`, so a run that two parts need is computed once.
"""
from __future__ import annotations

import contextlib
import csv
import html
import time
import warnings
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable, Mapping

import numpy as np
import scipy.linalg
from matplotlib.figure import Figure

from . import gsmc as _gsmc
from . import schemes as _schemes
from .cache import register
from .errors import check_window
from .params import PAPER, PaperParams
from .plotting import SCHEME_LABELS, decimate_minmax
from .reference import SineReference
from .simulate import SCHEMES, SimResult
from .simulate import simulate as _pkg_simulate
from .simulate import critical_sample_time, sampled_poles, sampled_spectral_radius   # re-exported

__all__ = [
    "PAPER_SCHEMES", "PAPER_WINDOWS", "LABELS", "DEFAULT_TS", "TABLE_COLUMNS", "cached_run", "simulate",
    "clear_cache", "sampled_poles", "sampled_spectral_radius", "critical_sample_time", "matched_x0",
    "initial_error", "default_windows", "run_paper_scenario", "error_table", "table_markdown", "table_csv",
    "read_table_csv", "Table", "markdown_table_html", "scenario_facts", "sliding_prediction",
    "theorem1_margin", "verdict", "ranking_holds", "Variant", "variants", "variants_rows",
    "variants_markdown", "PAPER_LQR_WEIGHTS", "lqr_scan", "lqr_within_limit", "lqr_scan_markdown",
    "deadbeat_phi", "chattering", "chattering_rows", "chattering_markdown", "figure2", "figure3", "figure4",
    "write_outputs", "HEADLINE_T_FINAL", "HEADLINE_DIGITAL", "headline_numbers", "sliding_band",
    "sliding_fraction", "surface_return_time", "nominal_residual", "error_decomposition", "LOAD_READINGS",
    "load_readings", "load_readings_markdown", "window_span", "holds_word", "holds_where", "error_table_page",
    "variants_table_page", "lqr_table_page", "chattering_table_page", "actuator_peaks", "verdict_lines",
    "dob_help_rms", "surface_facts", "decomposition_sizes", "ideal_case", "max_reading_change",
    "initial_error_parts", "step_halving", "sampling_facts",
]

#: The three schemes the paper compares (Sec. 4, Figure 3), in its ranking order (from the registry).
PAPER_SCHEMES = _schemes.PAPER_SCHEMES
#: Time windows of the table: the paper's 2-s run, its second half, and steady state.
PAPER_WINDOWS = ((0.0, 2.0), (1.0, 2.0), (8.0, 10.0))
#: Display names (the registry's, :data:`ehdob_core.plotting.SCHEME_LABELS`).
LABELS = SCHEME_LABELS
#: Default sample time of the digital controllers of Figure 4 and of the
#: "digital sgn" variant, s (20 kHz).  The paper's k puts a sliding pole at
#: ≈ −18000 rad/s, so the sampled DOB+GSMC loop is stable only for Ts below
#: ≈ 1.2e-4 s (:func:`critical_sample_time`); at 1e-4 s that pole maps to
#: z ≈ −0.67 and rings at the Nyquist rate, at 5e-5 s to z ≈ +0.17 (well
#: damped), so what is left in v is the chattering of the sampled sgn itself.
DEFAULT_TS = 5e-5

#: (key, header) of the table columns, in order.
TABLE_COLUMNS = (
    ("label", "Scheme"),
    ("window", "Window [s]"),
    ("rms_e", "RMS e [deg]"),
    ("max_e", "max |e| [deg]"),
    ("peak_v", "peak |v| [V]"),
    ("tv_v", "TV(v) [V]"),
    ("switching_rate", "sgn(s) changes [1/s]"),
)


# ---------------------------------------------------------------------------
# simulation (memoised)
# ---------------------------------------------------------------------------
def _freeze(value):
    if isinstance(value, np.ndarray):
        return tuple(float(x) for x in value.ravel())
    if isinstance(value, (list, tuple)):
        return tuple(_freeze(v) for v in value)
    return value


_CACHE: dict = {}
_CACHE_MAX = 32


def clear_cache() -> None:
    """Forget the memoised runs of :func:`cached_run` (:func:`ehdob_core.clear_caches` does it too)."""
    _CACHE.clear()


register(clear_cache)


@contextlib.contextmanager
def _quiet_control():
    with warnings.catch_warnings():
        warnings.filterwarnings("ignore", message=".*Unused (output|input).*", category=UserWarning)
        yield


def cached_run(scheme: str, t_final: float = 2.0, *, memo: bool = True, **kw) -> SimResult:
    """:func:`ehdob_core.simulate` with memoisation (same arguments → the same result object).

    Runs are kept for the life of the process (at most a few dozen; see
    :func:`clear_cache`; their arrays are read-only); arguments that cannot be
    hashed, or ``memo=False``, bypass the memo (for scans whose runs are only
    summarised).  The one memo of runs in the package: the paper's scenario
    is simulated once for the chapter, the table, the figures and the CLI.
    """
    if not memo:
        with _quiet_control():
            return _pkg_simulate(scheme, t_final, **kw)
    key = (scheme, float(t_final), tuple(sorted((k, _freeze(v)) for k, v in kw.items())))
    try:
        hit = _CACHE.get(key)
    except TypeError:          # an unhashable option (e.g. a callable reference): no memo
        key, hit = None, None
    if hit is not None:
        return hit
    with _quiet_control():
        res = _pkg_simulate(scheme, t_final, **kw)
    if key is not None:
        if len(_CACHE) >= _CACHE_MAX:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = res
    return res


#: The name of earlier versions (notebook 04 calls it): :func:`cached_run`, the memoised
#: :func:`ehdob_core.simulate`.
simulate = cached_run


def _reference_state(params: PaperParams = PAPER) -> np.ndarray:
    return SineReference(params.amplitude, params.frequency)(np.zeros(1))[:3, 0]


def matched_x0(params: PaperParams = PAPER) -> tuple:
    """x(0) = x_d(0) = [0, 2π·A·f, 0] (deg, deg/s, deg/s²), so that x_e(0) = 0."""
    return tuple(float(x) for x in _reference_state(params))


def initial_error(params: PaperParams = PAPER) -> np.ndarray:
    """x_e(0) = x_d(0) − x(0) of the scenario (deg, deg/s, deg/s²)."""
    return _reference_state(params) - np.asarray(params.x0, float)


def default_windows(t_final: float) -> tuple:
    """The paper windows that fit in [0, t_final]: (0, 2), (1, 2) and the last 2 s.

    With ``t_final = 10`` this is :data:`PAPER_WINDOWS`; shorter runs get the
    windows clipped to the run, duplicates removed.
    """
    if not (np.isfinite(t_final) and t_final > 0):
        raise ValueError(f"t_final must be finite and > 0 s, got {t_final!r}")
    out = []
    for t0, t1 in ((0.0, 2.0), (1.0, 2.0), (max(0.0, t_final - 2.0), t_final)):
        t1 = min(t1, t_final)
        if t0 < t1 and (t0, t1) not in out:
            out.append((float(t0), float(t1)))
    return tuple(out)


def _check_windows(windows, t_end=None):
    out = [check_window(w, "a window", t_end) for w in windows]
    if not out:
        raise ValueError("windows must contain at least one (t0, t1) pair")
    return tuple(out)


def _check_schemes(names) -> tuple:
    names = (names,) if isinstance(names, str) else tuple(names)
    if not names or any(n not in _schemes.REGISTRY for n in names):
        raise ValueError(f"schemes must be a non-empty subset of {SCHEMES}, got {names!r}")
    return names


def run_paper_scenario(t_final: float = 10.0, schemes: Iterable[str] = PAPER_SCHEMES, *,
                       progress: Callable[[str], None] | None = None, **opts) -> dict:
    """Simulate the paper's Sec. 4 scenario for each scheme.

    Parameters
    ----------
    t_final : float
        Simulated time, s (the paper's figures span 0-2 s; 10 s gives a
        steady-state window too).
    schemes : iterable of str
        Subset of :data:`ehdob_core.SCHEMES` (default the paper's three).
    progress : callable, optional
        Called with one line of text per simulated scheme.
    **opts
        Passed to :func:`ehdob_core.simulate` (``Ts``, ``switch``, ``phi``,
        ``load``, parameter overrides such as ``x0`` or ``k``, ...).

    Returns
    -------
    dict
        scheme → :class:`~ehdob_core.SimResult`, in the order given.
    """
    schemes = _check_schemes(schemes)
    out = {}
    for i, sc in enumerate(schemes, 1):
        t = time.perf_counter()
        out[sc] = cached_run(sc, t_final, **opts)
        if progress is not None:
            mode = "continuous" if out[sc].Ts is None else f"digital Ts = {out[sc].Ts:g} s"
            progress(f"simulated {LABELS[sc]} ({i}/{len(schemes)}, 0-{t_final:g} s, {mode}) "
                     f"in {time.perf_counter() - t:.2f} s")
    return out


# ---------------------------------------------------------------------------
# table
# ---------------------------------------------------------------------------
def _window_label(t0, t1) -> str:
    return f"{t0:g}-{t1:g}"


def error_table(results: Mapping[str, SimResult], windows=None) -> list[dict]:
    """Rows (one per scheme and window) of the Sec. 4 comparison.

    Each row: ``scheme, label, window, t0, t1, rms_e, max_e`` (deg, from
    :meth:`SimResult.rms` / :meth:`SimResult.max_abs`), ``peak_v`` (max |v|,
    V), ``tv_v`` (total variation of v, V, a chattering measure that grows
    with every switch), ``switching_rate`` (sign changes of the switch value
    per second; 0 without a GSMC), ``Ts`` and ``switch``.

    ``windows`` defaults to :func:`default_windows` of the shortest run.
    """
    if not results:
        raise ValueError("results must contain at least one SimResult")
    t_end = min(float(r.t[-1]) for r in results.values())
    windows = default_windows(t_end) if windows is None else _check_windows(windows, t_end)
    rows = []
    for sc, r in results.items():
        for t0, t1 in windows:
            rows.append(dict(
                scheme=sc, label=LABELS.get(sc, sc), window=_window_label(t0, t1), t0=t0, t1=t1,
                rms_e=r.rms(t0, t1), max_e=r.max_abs(t0, t1), peak_v=r.max_abs(t0, t1, signal="v"),
                tv_v=r.total_variation(t0, t1), switching_rate=r.switching_rate(t0, t1),
                Ts=r.Ts, switch=r.options.get("switch", "") if _schemes.get(sc).has_switching_function else "",
            ))
    return rows


def _fmt(x) -> str:
    if isinstance(x, str):
        return x
    if x is None:
        return ""
    x = float(x)
    if x == 0:
        return "0"
    if abs(x) >= 1e4:
        return f"{x:,.0f}"
    return f"{x:.4g}"


def _md_cell(x) -> str:
    return _fmt(x).replace("|", "\\|")


def _md_table(columns, rows, left=("label", "window", "variant")) -> str:
    """A pipe table; '|' inside cells is escaped, text columns left-aligned, numbers right-aligned."""
    head = "| " + " | ".join(_md_cell(h) for _, h in columns) + " |"
    rule = "|" + "|".join(":---" if k in left else "---:" for k, _ in columns) + "|"
    body = ["| " + " | ".join(_md_cell(r[k]) for k, _ in columns) + " |" for r in rows]
    return "\n".join([head, rule, *body]) + "\n"


class Table:
    """A table for notebooks: shows as Markdown in Jupyter and as HTML where HTML wins (a built book).

    ``Table(md)`` wraps a pipe table produced by this module (e.g.
    :func:`table_markdown`); ``str(Table(md))`` is the Markdown text.
    Displaying HTML as well matters because MyST-NB renders ``text/markdown``
    outputs as CommonMark by default, which has no tables.
    """

    def __init__(self, markdown: str):
        self.markdown = str(markdown)

    def __str__(self):
        return self.markdown

    def _repr_pretty_(self, p, cycle):
        # text/plain is the Markdown too: no object address in a saved notebook (reproducible outputs)
        p.text(self.markdown)

    def _repr_markdown_(self):
        return self.markdown

    def _repr_html_(self):
        return markdown_table_html(self.markdown)


def _split_row(line: str) -> list[str]:
    cells, cur, i = [], "", 0
    body = line.strip()[1:-1] if line.strip().endswith("|") else line.strip()[1:]
    while i < len(body):
        if body[i] == "\\" and i + 1 < len(body) and body[i + 1] == "|":
            cur += "|"
            i += 2
            continue
        if body[i] == "|":
            cells.append(cur.strip())
            cur = ""
        else:
            cur += body[i]
        i += 1
    cells.append(cur.strip())
    return cells


def markdown_table_html(markdown: str) -> str:
    """HTML of the pipe tables written by this module (other lines become paragraphs)."""
    out, lines, i = [], markdown.strip("\n").splitlines(), 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("|") and i + 1 < len(lines) and set(lines[i + 1].replace(" ", "")) <= set("|:-"):
            head = _split_row(line)
            align = ["right" if a.strip().endswith(":") and not a.strip().startswith(":") else "left"
                     for a in _split_row(lines[i + 1])]
            rows = []
            i += 2
            while i < len(lines) and lines[i].startswith("|"):
                rows.append(_split_row(lines[i]))
                i += 1
            th = "".join(f'<th style="text-align:{a}">{html.escape(c)}</th>' for c, a in zip(head, align))
            body = "".join("<tr>" + "".join(f'<td style="text-align:{a}">{html.escape(c)}</td>'
                                            for c, a in zip(r, align)) + "</tr>" for r in rows)
            out.append(f'<table class="ehdob-table"><thead><tr>{th}</tr></thead><tbody>{body}</tbody></table>')
        else:
            if line.strip():
                out.append(f"<p>{html.escape(line)}</p>")
            i += 1
    return "\n".join(out)


def table_markdown(rows: list[dict], columns=TABLE_COLUMNS) -> str:
    """The rows as a Markdown (pipe) table, numbers to 4 significant digits."""
    return _md_table(columns, rows)


_CSV_FIELDS = ("scheme", "label", "window", "t0", "t1", "rms_e", "max_e", "peak_v", "tv_v",
               "switching_rate", "Ts", "switch")


def table_csv(rows: list[dict], path) -> Path:
    """Write the rows as CSV with full float precision (``repr``); returns the path."""
    path = Path(path)
    with path.open("w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=_CSV_FIELDS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: (repr(float(r[k])) if isinstance(r[k], (float, np.floating)) else
                            ("" if r[k] is None else r[k])) for k in _CSV_FIELDS})
    return path


def read_table_csv(path) -> list[dict]:
    """Read a table written by :func:`table_csv` back (numbers as float)."""
    num = {"t0", "t1", "rms_e", "max_e", "peak_v", "tv_v", "switching_rate"}
    with Path(path).open(newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        for k in num:
            r[k] = float(r[k])
        r["Ts"] = float(r["Ts"]) if r["Ts"] else None
    return rows


# ---------------------------------------------------------------------------
# verdict
# ---------------------------------------------------------------------------
def scenario_facts(params: PaperParams = PAPER) -> dict:
    """Numbers that decide the comparison, from the parameters alone.

    Keys: ``x_e0`` (x_d(0) − x(0)), ``sliding_poles`` (eig of A_n − b_n k,
    Eq. (18)), ``slow_time_constant`` (1/min|Re λ|, s), ``fast_pole``,
    ``cb`` (c·b_n), ``q`` and ``hurwitz`` (condition (1) of Theorem 1).
    Condition (2) needs a run: see :func:`theorem1_margin`.
    """
    chk = _gsmc.check_theorem1(params)
    eig = np.asarray(chk.eigenvalues)
    return dict(x_e0=initial_error(params), sliding_poles=eig,
                slow_time_constant=float(1.0 / np.min(np.abs(eig.real))),
                fast_pole=complex(eig[np.argmax(np.abs(eig))]), cb=float(chk.cb), q=params.q,
                hurwitz=chk.hurwitz)


def sliding_prediction(t, params: PaperParams = PAPER) -> np.ndarray:
    """e(t) of ideal sliding from the scenario's x_e(0): first row of expm((A_n − b_n k)t)·x_e(0), Eq. (18).

    On a uniform grid starting at 0 the exponential is taken once and
    applied step by step (exact); otherwise
    :func:`ehdob_core.gsmc.sliding_error_response` is used point by point.
    """
    t = np.asarray(t, float)
    x = initial_error(params)
    if t.ndim == 1 and t.size > 2 and t[0] == 0.0 and np.allclose(np.diff(t), t[1] - t[0], rtol=1e-9, atol=0):
        Phi = scipy.linalg.expm(_gsmc.closed_loop_matrix(params) * (t[1] - t[0]))
        out = np.empty(t.size)
        for i in range(t.size):
            out[i] = x[0]
            x = Phi @ x
        return out
    return _gsmc.sliding_error_response(t, x, params)[0]


def theorem1_margin(result: SimResult, t0=None, t1=None) -> dict:
    """Condition (2) of Theorem 1 along a DOB+GSMC run: is q > sup |d̃|, d̃ = d − d̂?

    Returns ``q, sup_d_tilde, sup_d, fraction_above_q`` (share of samples with
    |d̃| > q) and ``holds``.  Without a DOB, d̂ = 0 and d̃ = d.
    """
    m = result.window_mask(t0, t1)
    d = result.d[m]
    dt = d - (result.d_hat[m] if result.d_hat is not None else 0.0)
    q = result.params.q
    sup = float(np.max(np.abs(dt)))
    return dict(q=q, sup_d_tilde=sup, sup_d=float(np.max(np.abs(d))),
                fraction_above_q=float(np.mean(np.abs(dt) > q)), holds=bool(q > sup))


def ranking_holds(values: Mapping[str, float], order=PAPER_SCHEMES) -> bool:
    """True iff values[order[0]] > values[order[1]] > ... (errors decrease along the paper's ranking)."""
    v = [values[s] for s in order]
    return all(a > b for a, b in zip(v, v[1:]))


def verdict(results: Mapping[str, SimResult], windows=None, order=PAPER_SCHEMES) -> dict:
    """Does "PID > PID+DOB > DOB+GSMC" (tracking error, largest first) hold, per window?

    Returns
    -------
    dict
        ``windows``: list of dicts with ``window`` (t0, t1), ``rms`` and
        ``max`` (scheme → value), ``rms_holds``, ``max_holds``, ``holds``
        (both), ``pairs`` ({"pid>pid+dob": bool, "pid+dob>dob+gsmc": bool}
        for RMS), ``winner`` (scheme with the smallest RMS);
        ``holds_in`` / ``fails_in``: the windows where it holds (both
        metrics) or not; ``holds_everywhere``.
    """
    missing = [s for s in order if s not in results]
    if missing:
        raise ValueError(f"verdict needs runs of {order}; missing {missing}")
    t_end = min(float(results[s].t[-1]) for s in order)
    windows = default_windows(t_end) if windows is None else _check_windows(windows, t_end)
    out = []
    for t0, t1 in windows:
        rms = {s: results[s].rms(t0, t1) for s in order}
        mx = {s: results[s].max_abs(t0, t1) for s in order}
        pairs = {f"{a}>{b}": bool(rms[a] > rms[b]) for a, b in zip(order, order[1:])}
        rh, mh = ranking_holds(rms, order), ranking_holds(mx, order)
        out.append(dict(window=(t0, t1), rms=rms, max=mx, rms_holds=rh, max_holds=mh, holds=rh and mh,
                        pairs=pairs, winner=min(rms, key=rms.get)))
    holds_in = [w["window"] for w in out if w["holds"]]
    return dict(windows=out, holds_in=holds_in, fails_in=[w["window"] for w in out if not w["holds"]],
                holds_everywhere=len(holds_in) == len(out))


# ---------------------------------------------------------------------------
# headline numbers (pinned by tests/test_headline_numbers.py)
# ---------------------------------------------------------------------------
#: Length of the runs behind :func:`headline_numbers`, s (the windows of :data:`PAPER_WINDOWS` fit in it).
HEADLINE_T_FINAL = 10.0
#: Digital runs behind :func:`headline_numbers`: (sample time in s, schemes) — 10 kHz for every scheme
#: (below the GSMC's critical sample time), 1 kHz for the PID schemes (the GSMC's loop is unstable there).
HEADLINE_DIGITAL = ((1e-4, SCHEMES), (1e-3, ("pid", "pid+dob")))


def headline_numbers(results: Mapping[str, SimResult] | None = None, *, ts_rtol: float = 1e-10) -> dict:
    """The numbers of Sec. 4 that a modelling change must not move silently.

    Per scheme of :data:`ehdob_core.SCHEMES` and window of :data:`PAPER_WINDOWS`
    (runs of :data:`HEADLINE_T_FINAL` s, the paper's scenario, continuous-time
    controllers): the RMS and the maximum of the tracking error e = y_d − y
    (deg); per scheme the critical sample time of its digital controller
    (zero-order hold, :func:`critical_sample_time`, s), refined to the
    relative resolution ``ts_rtol`` so that the stored value is the model's,
    not the root finder's stopping point; and the tracking errors of the
    digital controllers of :data:`HEADLINE_DIGITAL` (ZOH, same windows).

    ``results`` (scheme → 10-s run) is reused if given; otherwise the runs
    come from :func:`run_paper_scenario` (memoised).  The dict is what
    ``scripts/pin_headline_numbers.py`` writes to ``tests/data/headline_numbers.json``.
    """
    if results is None:
        results = run_paper_scenario(HEADLINE_T_FINAL, SCHEMES)
    errors = {}
    for sc in SCHEMES:
        r = results[sc]
        errors[sc] = {_window_label(t0, t1): dict(rms=r.rms(t0, t1), max=r.max_abs(t0, t1))
                      for t0, t1 in PAPER_WINDOWS}
    ts = {sc: float(critical_sample_time(sc, rtol=ts_rtol)) for sc in SCHEMES}
    digital = {}
    for Ts, schemes in HEADLINE_DIGITAL:
        for sc in schemes:
            r = cached_run(sc, HEADLINE_T_FINAL, Ts=Ts)
            digital[f"{sc} Ts={Ts:g}"] = {_window_label(t0, t1): dict(rms=r.rms(t0, t1), max=r.max_abs(t0, t1))
                                          for t0, t1 in PAPER_WINDOWS}
    return dict(t_final=HEADLINE_T_FINAL, windows=[list(w) for w in PAPER_WINDOWS],
                tracking_error_deg=errors, critical_sample_time_s=ts, digital_tracking_error_deg=digital)


# ---------------------------------------------------------------------------
# variants
# ---------------------------------------------------------------------------
@dataclass
class Variant:
    """A side-by-side rerun of the comparison with one choice changed."""

    name: str                      #: short name
    change: str                    #: what differs from the paper's scenario
    results: dict                  #: scheme → SimResult
    windows: tuple                 #: windows the verdict is taken over
    verdict: dict                  #: :func:`verdict` of ``results`` over ``windows``
    notes: dict = field(default_factory=dict)   #: numbers that explain the variant


#: LQR weights Q = diag(Q11, Q22, Q33), R = 1 that reproduce the paper's k to all printed digits
#: (:data:`ehdob_core.gsmc.PAPER_LQR_Q`).
PAPER_LQR_WEIGHTS = _gsmc.PAPER_LQR_Q


def lqr_scan(weights=(1e-1, 1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6), Q_rest=PAPER_LQR_WEIGHTS[1:],
             t_final: float = 10.0, params: PaperParams = PAPER, windows=None, **opts) -> list[dict]:
    """DOB+GSMC runs with k = ``lqr(A_n, b_n, diag(Q11, *Q_rest), R = 1)`` for each Q11 in ``weights``.

    With the default ``Q_rest`` = (0.01, 0.01) the family contains the
    paper's k (Q11 = 0.1); larger Q11 gives faster sliding poles.  Returns
    one dict per weight: ``Q11, Q_rest, k, poles, peak_v`` (max |v| over the
    run), ``rms`` (window → RMS e; default :func:`default_windows`) and
    ``result`` (the run, not memoised: drop what you do not keep).
    """
    out = []
    for w in sorted(weights):
        k = tuple(float(x) for x in _gsmc.lqr_gain(params, Q=(w, *Q_rest), R=1.0))
        r = cached_run("dob+gsmc", t_final, params=params, k=k, memo=False, **opts)
        wins = default_windows(float(r.t[-1])) if windows is None else _check_windows(windows, float(r.t[-1]))
        out.append(dict(Q11=float(w), Q_rest=tuple(Q_rest), k=k,
                        poles=np.linalg.eigvals(_gsmc.closed_loop_matrix(params, k)),
                        peak_v=r.max_abs(signal="v"), rms={wi: r.rms(*wi) for wi in wins}, result=r))
    return out


def lqr_within_limit(v_limit: float, scan: list[dict]) -> dict | None:
    """The entry of :func:`lqr_scan` with the largest Q11 whose peak |v| ≤ v_limit (None if there is none)."""
    ok = [e for e in scan if e["peak_v"] <= v_limit]
    return max(ok, key=lambda e: e["Q11"]) if ok else None


def variants(base: Mapping[str, SimResult] | None = None, t_final: float = 10.0, Ts: float = DEFAULT_TS,
             v_limit: float | None = None, progress: Callable[[str], None] | None = None) -> dict:
    """Rerun the comparison under the choices that decide the ranking.

    Variants (name → :class:`Variant`):

    ``paper``
        As stated: x(0) = [0.5°, 0, 0], the paper's k, continuous sgn.
    ``x0 matched``
        x(0) = x_d(0) = [0, 2π·A·f, 0], so x_e(0) = 0.
    ``velocity matched``
        x(0) = [0.5°, ẏ_d(0), 0]: only the initial velocity matched, the
        paper's 0.5° offset kept (separates the two mismatches).
    ``faster k``
        k from LQR with Q = diag(Q11, 0, 0), R = 1, the largest Q11 on a grid
        whose DOB+GSMC run stays within ``v_limit`` (default: the peak |v| of
        the paper's PID run: an actuator sized for the baseline);
        PID and PID+DOB are the paper runs.  The notes also hold the scan of
        the paper's own family Q = diag(Q11, 0.01, 0.01) (:func:`lqr_scan`),
        in which faster poles cost a larger kick of v.
    ``late window``
        The paper runs, judged over the last 2 s only (steady state).
    ``digital sgn``
        All three controllers digital at ``Ts`` (ZOH), sgn(s) sampled.

    ``base`` (the paper runs, from :func:`run_paper_scenario`) is reused if
    given; every other run is memoised by :func:`simulate`.
    """
    say = progress or (lambda msg: None)
    if base is None:
        base = run_paper_scenario(t_final, PAPER_SCHEMES)
    base = {s: base[s] for s in PAPER_SCHEMES}
    t_final = round(min(float(r.t[-1]) for r in base.values()), 9)
    wins = default_windows(t_final)
    out = {}

    def add(name, change, results, windows=wins, **notes):
        out[name] = Variant(name, change, results, windows, verdict(results, windows), notes)
        say(f"variant '{name}': ranking holds in {out[name].verdict['holds_in'] or 'no window'}")

    add("paper", "as stated: x(0) = [0.5°, 0, 0], the paper's k, continuous sgn", base)

    x0m = matched_x0(PAPER)
    add("x0 matched", f"x(0) = x_d(0) = [{x0m[0]:g}, {x0m[1]:.4g}, {x0m[2]:g}]",
        {s: cached_run(s, t_final, x0=x0m) for s in PAPER_SCHEMES}, x0=x0m)

    x0v = (PAPER.x0[0], x0m[1], PAPER.x0[2])
    add("velocity matched", f"x(0) = [{x0v[0]:g}, {x0v[1]:.4g}, {x0v[2]:g}] (the 0.5° offset kept)",
        {s: cached_run(s, t_final, x0=x0v) for s in PAPER_SCHEMES}, x0=x0v)

    limit = float(base["pid"].max_abs(signal="v")) if v_limit is None else float(v_limit)
    scan_paper = lqr_scan(Q_rest=PAPER_LQR_WEIGHTS[1:], t_final=t_final)
    scan_free = lqr_scan(Q_rest=(0.0, 0.0), t_final=t_final)
    fast = lqr_within_limit(limit, scan_free)
    notes = dict(v_limit=limit, scan_paper=scan_paper, scan_free=scan_free,
                 paper_family_admissible=lqr_within_limit(limit, scan_paper))
    for e in scan_paper + scan_free:          # keep only the run the variant uses
        if e is not fast:
            e["result"] = None
    if fast is not None:
        poles = ", ".join(f"{p:.4g}" for p in fast["poles"])
        add("faster k", f"k = LQR(Q = diag({fast['Q11']:g}, 0, 0), R = 1) = "
            f"[{', '.join(f'{x:.4g}' for x in fast['k'])}], poles {poles}; peak |v| ≤ {limit:.4g} V",
            {"pid": base["pid"], "pid+dob": base["pid+dob"], "dob+gsmc": fast["result"]},
            Q11=fast["Q11"], k=fast["k"], poles=fast["poles"], peak_v=fast["peak_v"], **notes)
    else:
        say(f"variant 'faster k': no LQR weight keeps |v| ≤ {limit:.4g} V")

    late = ((max(0.0, t_final - 2.0), t_final),)
    add("late window", f"the paper runs judged over {late[0][0]:g}-{late[0][1]:g} s only", base, late)

    add("digital sgn", f"all controllers digital, ZOH at Ts = {Ts:g} s",
        {s: cached_run(s, t_final, Ts=Ts) for s in PAPER_SCHEMES}, Ts=Ts)
    return out


def variants_rows(vars_: Mapping[str, Variant]) -> list[dict]:
    """One row per variant and window: RMS of each scheme and whether the ranking holds."""
    rows = []
    for v in vars_.values():
        for w in v.verdict["windows"]:
            row = dict(variant=v.name, change=v.change, window=_window_label(*w["window"]))
            for s in PAPER_SCHEMES:
                row[f"rms_{s}"] = w["rms"][s]
                row[f"max_{s}"] = w["max"][s]
            row.update(rms_holds=w["rms_holds"], max_holds=w["max_holds"], holds=w["holds"])
            rows.append(row)
    return rows


def variants_markdown(vars_: Mapping[str, Variant]) -> str:
    """Side-by-side Markdown table of :func:`variants_rows`."""
    cols = ([("variant", "Variant"), ("window", "Window [s]")]
            + [(f"rms_{s}", f"RMS e {LABELS[s]} [deg]") for s in PAPER_SCHEMES]
            + [("rms_holds", "ranking (RMS)"), ("max_holds", "ranking (max)")])
    rows = []
    for r in variants_rows(vars_):
        rows.append({**r, "rms_holds": "holds" if r["rms_holds"] else "fails",
                     "max_holds": "holds" if r["max_holds"] else "fails"})
    return _md_table(cols, rows)


def lqr_scan_markdown(scan: list[dict], window=(0.0, 2.0)) -> str:
    """Markdown table of an :func:`lqr_scan`: weights, k, sliding poles, peak |v|, RMS e over ``window``."""
    window = tuple(float(x) for x in window)
    cols = [("Q", "Q = diag(Q11, Q22, Q33)"), ("k", "k"), ("poles", "sliding poles [rad/s]"),
            ("peak_v", "peak |v| [V]"), ("rms", f"RMS e {window[0]:g}-{window[1]:g} s [deg]")]
    rows = []
    for e in scan:
        rows.append(dict(
            Q=", ".join(f"{x:g}" for x in (e["Q11"], *e["Q_rest"])),
            k=", ".join(f"{x:.4g}" for x in e["k"]),
            poles=", ".join(f"{p.real:.4g}" + (f"{p.imag:+.3g}j" if abs(p.imag) > 1e-9 else "")
                            for p in e["poles"]),
            peak_v=e["peak_v"], rms=e["rms"][window]))
    return _md_table(cols, rows, left=("Q", "k", "poles"))


# ---------------------------------------------------------------------------
# chattering (Figure 4)
# ---------------------------------------------------------------------------
def deadbeat_phi(Ts: float, params: PaperParams = PAPER) -> float:
    """Boundary-layer width φ = c·b_n·q·Ts that makes the sampled layer dynamics deadbeat.

    Inside the layer w = s/φ and, per sample, s changes by −c·b_n·q·Ts·(s/φ)
    (plus the disturbance), so s⁺ ≈ (1 − c·b_n·q·Ts/φ)·s: the layer is
    stable for φ > c·b_n·q·Ts/2 and deadbeat (the discrete analogue of the
    equivalent control) for φ = c·b_n·q·Ts.  Smaller φ makes the sampled
    layer ring at the Nyquist rate; larger φ only widens the layer.
    """
    if not (np.isfinite(Ts) and Ts > 0):
        raise ValueError(f"Ts (sample time) must be finite and > 0 s, got {Ts!r}")
    _, b = _gsmc.nominal_state_matrices(params)
    return float(np.asarray(params.c) @ b * params.q * Ts)


def chattering(base: SimResult | None = None, t_final: float = 10.0, Ts: float = DEFAULT_TS,
               phi: float | None = None, extra_Ts: Iterable[float] = (),
               progress: Callable[[str], None] | None = None) -> dict:
    """DOB+GSMC controller output v under four realisations of sgn(s) (Figure 4).

    Keys (in this order): ``relay`` (the continuous-time run with sgn held
    per integration step: ``base`` if given), ``eq`` (a: ideal sliding, the
    equivalent control), ``digital`` (b: sgn sampled at ``Ts``), ``sat``
    (c: boundary layer sat(s/φ) at the same ``Ts``; φ defaults to
    :func:`deadbeat_phi`), then ``digital@<Ts>`` for every sample time in
    ``extra_Ts``.  Values are ``(label, SimResult)``.
    """
    say = progress or (lambda msg: None)
    crit = critical_sample_time("dob+gsmc")
    for T in (Ts, *extra_Ts):
        if not (np.isfinite(T) and 0 < T < crit):
            raise ValueError(f"Ts = {T!r} s must be > 0 and below the critical sample time {crit:.4g} s "
                             f"of the DOB+GSMC loop with these gains")
    phi = deadbeat_phi(Ts) if phi is None else float(phi)
    if base is None:
        base = cached_run("dob+gsmc", t_final)
    t_final = round(float(base.t[-1]), 9)
    out = {"relay": (f"relay sgn(s), continuous (held per step h = {base.h:g} s)", base)}
    t = time.perf_counter()
    out["eq"] = ("(a) ideal sliding: equivalent control", cached_run("dob+gsmc", t_final, switch="eq"))
    out["digital"] = (f"(b) digital sgn(s), Ts = {Ts:g} s", cached_run("dob+gsmc", t_final, Ts=Ts))
    out["sat"] = (f"(c) boundary layer sat(s/φ), φ = {phi:.3g}, Ts = {Ts:g} s",
                  cached_run("dob+gsmc", t_final, Ts=Ts, switch="sat", phi=phi))
    for T in extra_Ts:
        out[f"digital@{T:g}"] = (f"digital sgn(s), Ts = {T:g} s", cached_run("dob+gsmc", t_final, Ts=T))
    say(f"simulated DOB+GSMC chattering variants (eq, digital sgn, boundary layer) in "
        f"{time.perf_counter() - t:.2f} s")
    return out


def chattering_rows(chat: Mapping[str, tuple], window=None) -> list[dict]:
    """Chattering measures of v over ``window`` (default the last 2 s) for each variant.

    ``hf_rms`` is the RMS of v − v_eq (v of the equivalent-control run
    interpolated onto the variant's time grid): the part of v that ideal
    sliding does not have.
    """
    r_eq = chat["eq"][1]
    t_end = min(float(r.t[-1]) for _, r in chat.values())
    (t0, t1), = _check_windows([window or (max(0.0, t_end - 2.0), t_end)], t_end)
    rows = []
    for key, (label, r) in chat.items():
        m = r.window_mask(t0, t1)
        dv = r.v[m] - np.interp(r.t[m], r_eq.t, r_eq.v)
        rows.append(dict(key=key, label=label, window=_window_label(t0, t1),
                         rms_e=r.rms(t0, t1), max_e=r.max_abs(t0, t1), peak_v=r.max_abs(t0, t1, signal="v"),
                         rms_v=r.rms(t0, t1, signal="v"), tv_v=r.total_variation(t0, t1),
                         switching_rate=r.switching_rate(t0, t1),
                         hf_rms=float(np.sqrt(np.mean(dv**2))), hf_peak=float(np.max(np.abs(dv)))))
    return rows


def chattering_markdown(rows: list[dict]) -> str:
    """Markdown table of :func:`chattering_rows`."""
    cols = [("label", "Realisation of sgn(s)"), ("window", "Window [s]"), ("rms_e", "RMS e [deg]"),
            ("peak_v", "peak |v| [V]"), ("tv_v", "TV(v) [V]"), ("switching_rate", "sign changes [1/s]"),
            ("hf_rms", "RMS(v − v_eq) [V]"), ("hf_peak", "max |v − v_eq| [V]")]
    return _md_table(cols, rows)


# ---------------------------------------------------------------------------
# figures
# ---------------------------------------------------------------------------
def _envelope(t, x):
    """The min/max decimation of :func:`ehdob_core.plotting.decimate_minmax` to 4000 points (long runs)."""
    return decimate_minmax(t, x, 4000)


def _color(scheme) -> str | None:
    return _schemes.REGISTRY[scheme].color if scheme in _schemes.REGISTRY else None


def _span(results) -> float:
    return min(float(r.t[-1]) for r in results.values())


def figure2(results: Mapping[str, SimResult], zoom=(0.0, 2.0)) -> Figure:
    """Figure 2 (rebuilt): y_d and y of each scheme; full span and a zoom window."""
    t_end = _span(results)
    zoom = _check_windows([zoom], t_end)[0] if zoom is not None else None
    panels = [(0.0, t_end)] + ([zoom] if zoom is not None and zoom != (0.0, t_end) else [])
    fig = Figure(figsize=(9.0, 3.6 if len(panels) == 1 else 6.4), layout="constrained")
    axes = fig.subplots(len(panels), 1, squeeze=False)[:, 0]
    r0 = next(iter(results.values()))
    for ax, (t0, t1) in zip(axes, panels):
        m = (r0.t >= t0) & (r0.t <= t1)
        ax.plot(*_envelope(r0.t[m], r0.yd[m]), color="k", lw=2.2, alpha=0.35, label="$y_d$ (reference)")
        for sc, r in results.items():
            m = (r.t >= t0) & (r.t <= t1)
            ax.plot(*_envelope(r.t[m], r.y[m]), color=_color(sc), lw=1.1, label=f"$y$, {LABELS.get(sc, sc)}")
        ax.set_xlim(t0, t1)
        ax.set_xlabel("t [s]")
        ax.set_ylabel("angle [deg]")
        ax.grid(alpha=0.3)
    axes[0].set_title("Figure 2 (rebuilt): position tracking, 10° 1 Hz sine, x(0) = "
                      f"[{r0.params.x0[0]:g}°, {r0.params.x0[1]:.3g}°/s, {r0.params.x0[2]:g}°/s²]")
    if len(panels) > 1:
        axes[1].set_title(f"zoom {panels[1][0]:g}-{panels[1][1]:g} s")
    axes[0].legend(loc="lower right", fontsize=8, ncol=2)
    return fig


def figure3(results: Mapping[str, SimResult]) -> Figure:
    """Figure 3 (rebuilt): tracking error e = y_d − y of each scheme, linear and log |e|."""
    t_end = _span(results)
    fig = Figure(figsize=(9.0, 6.4), layout="constrained")
    ax1, ax2 = fig.subplots(2, 1, sharex=True)
    for sc, r in results.items():
        ax1.plot(*_envelope(r.t, r.e), color=_color(sc), lw=1.0, label=LABELS.get(sc, sc))
        ax2.semilogy(*_envelope(r.t, np.maximum(np.abs(r.e), 1e-6)), color=_color(sc), lw=0.8,
                     label=LABELS.get(sc, sc))
    ax1.set_ylabel("e = $y_d - y$ [deg]")
    ax2.set_ylabel("|e| [deg] (log)")
    ax2.set_xlabel("t [s]")
    ax2.set_xlim(0, t_end)
    ax2.set_ylim(bottom=1e-4)
    for ax in (ax1, ax2):
        ax.grid(alpha=0.3, which="both")
    ax1.legend(loc="upper right", fontsize=8)
    ax1.set_title("Figure 3 (rebuilt): tracking errors")
    return fig


def figure4(data, zoom=None) -> Figure:
    """Figure 4 (rebuilt): the DOB+GSMC controller output v = u − d̂ (Eq. (19)).

    Parameters
    ----------
    data : mapping
        Either scheme → SimResult (e.g. from :func:`run_paper_scenario`;
        its ``"dob+gsmc"`` run is shown) or the output of :func:`chattering`
        (key → (label, SimResult)): one row of panels per realisation.
    zoom : (t0, t1), optional
        Zoom window in steady tracking (default 5 ms centred 1 s before the end).
    """
    if not data:
        raise ValueError("figure4 needs at least one run")
    if all(isinstance(v, SimResult) for v in data.values()):
        if "dob+gsmc" not in data:
            raise ValueError("figure4 shows the DOB+GSMC controller output: pass a 'dob+gsmc' run")
        r = data["dob+gsmc"]
        sw = r.options.get("switch", "sgn")
        mode = "continuous" if r.Ts is None else f"Ts = {r.Ts:g} s"
        rows = [(f"DOB+GSMC, switch = {sw}, {mode}", r)]
    else:
        rows = list(data.values())
    t_end = min(float(r.t[-1]) for _, r in rows)
    if zoom is None:
        c = max(t_end - 1.0, t_end / 2)
        zoom = (max(0.0, c - 0.0025), min(t_end, c + 0.0025))
    zoom = _check_windows([zoom], t_end)[0]
    fig = Figure(figsize=(10.0, 1.0 + 2.1 * len(rows)), layout="constrained")
    axes = fig.subplots(len(rows), 2, squeeze=False, gridspec_kw=dict(width_ratios=(2.2, 1)))
    for (label, r), (axl, axr) in zip(rows, axes):
        axl.plot(*_envelope(r.t, r.v), lw=0.5, color=_color("dob+gsmc"))
        axl.set_xlim(0, t_end)
        axl.set_ylabel("v [V]")
        axl.set_title(label, fontsize=9, loc="left")
        m = (r.t >= zoom[0]) & (r.t <= zoom[1])
        axr.plot(r.t[m], r.v[m], lw=0.8, color=_color("dob+gsmc"), drawstyle="steps-post")
        axr.set_xlim(*zoom)
        axr.set_title(f"zoom {zoom[0]:g}-{zoom[1]:g} s (common scale)", fontsize=9)
        for ax in (axl, axr):
            ax.grid(alpha=0.3)
    # one scale for all zooms: the chattering is compared, not rescaled away
    zs = [r.v[(r.t >= zoom[0]) & (r.t <= zoom[1])] for _, r in rows]
    lo, hi = min(float(z.min()) for z in zs if z.size), max(float(z.max()) for z in zs if z.size)
    pad = 0.05 * max(hi - lo, 1e-3)
    for axr in axes[:, 1]:
        axr.set_ylim(lo - pad, hi + pad)
    axes[-1, 0].set_xlabel("t [s]")
    axes[-1, 1].set_xlabel("t [s]")
    fig.suptitle(r"Figure 4 (rebuilt): DOB+GSMC controller output $v = u - \hat d$ (Eq. (19))")
    return fig


# ---------------------------------------------------------------------------
# files
# ---------------------------------------------------------------------------
def write_outputs(out_dir, results: Mapping[str, SimResult], rows: list[dict], fig4_data=None,
                  zoom=(0.0, 2.0), progress: Callable[[str], None] | None = None) -> list[Path]:
    """Write Figures 2-4 (PNG and SVG) and the table (CSV and Markdown) into ``out_dir``.

    Files: ``figure2_tracking``, ``figure3_errors``, ``figure4_controller_output``
    (each ``.png`` and ``.svg``), ``table.csv``, ``table.md``.  Returns the paths.
    """
    say = progress or (lambda msg: None)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    figs = [("figure2_tracking", lambda: figure2(results, zoom=zoom)),
            ("figure3_errors", lambda: figure3(results)),
            ("figure4_controller_output", lambda: figure4(fig4_data if fig4_data is not None else results))]
    for name, make in figs:
        fig = make()
        for ext in ("png", "svg"):
            p = out / f"{name}.{ext}"
            fig.savefig(p, dpi=120)
            written.append(p)
        say(f"wrote {out / name}.png and .svg")
    written.append(table_csv(rows, out / "table.csv"))
    md = out / "table.md"
    md.write_text("# Sec. 4 comparison: tracking error and control effort\n\n" + table_markdown(rows),
                  encoding="utf-8")
    written.append(md)
    say(f"wrote {out / 'table.csv'} and {md}")
    return written


# ---------------------------------------------------------------------------
# the transient of DOB+GSMC, the DOB without friction, the load's sign and units (the results chapter)
# ---------------------------------------------------------------------------
def sliding_band(result: SimResult) -> float:
    """Half-width 2·c·b_n·q·h of the band around s = 0 that counts as sliding in a fixed-step run.

    From Eqs. (9) and (13), ṡ = −c·b_n·(q·w + d̃): a relay held over one
    integration step h moves s by about c·b_n·q·h, so a run that slides keeps
    |s| within twice that; a sample with |s| above it is off the surface.
    """
    if result.s is None:
        raise ValueError(f"{result.scheme} has no switching function s (Eq. (9)): use a GSMC scheme")
    _, b_n = _gsmc.nominal_state_matrices(result.params)
    return float(2.0 * np.asarray(result.params.c) @ b_n * result.params.q * result.h)


def sliding_fraction(result: SimResult, t0=None, t1=None, band: float | None = None) -> float:
    """Share of the samples of a GSMC run in [t0, t1] with |s| ≤ ``band`` (default :func:`sliding_band`).

    1 means the run slides on the surface s = 0 of Eq. (9) throughout; the
    paper's "no reaching phase" (Sec. 3.2) predicts 1 from t = 0.
    """
    band = sliding_band(result) if band is None else float(band)
    m = result.window_mask(t0, t1)
    return float(np.mean(np.abs(result.s[m]) <= band))


def surface_return_time(result: SimResult, hold: float = 0.01, band: float | None = None) -> float:
    """When a GSMC run that has left the surface comes back and stays for ``hold`` seconds, s.

    The first time after the first sample with |s| > ``band`` (default
    :func:`sliding_band`) from which |s| ≤ band for ``hold`` s; 0 if the run
    never leaves the band, ``inf`` if it never comes back.
    """
    band = sliding_band(result) if band is None else float(band)
    inside = np.abs(result.s) <= band
    out = np.nonzero(~inside)[0]
    if out.size == 0:
        return 0.0
    t = result.t
    n = max(1, int(round(hold / float(t[1] - t[0]))))
    run = 0
    for i in range(out[0], t.size):
        run = run + 1 if inside[i] else 0
        if run >= n:
            return float(t[i - n + 1])
    return float("inf")


def nominal_residual(result: SimResult) -> np.ndarray:
    """d̃ of Eq. (8) along a run, V: what the nominal model needs besides u to give the run's motion.

    Eq. (8) writes the loop seen by the outer controller as
    ẋ = A_n x + b_n (u + d̃).  The actual plant is ẋ = A x + b (v + d)
    (Eq. (1), the load as input disturbance), so
    d̃ = [(A − A_n)₃ x + b₃ (v + d)] / b_n3 − u: the load left over by the DOB
    and the model error together (E19).
    """
    from .plant import companion_matrices

    p = result.params
    A, b = companion_matrices(*p.plant)
    A_n, b_n = _gsmc.nominal_state_matrices(p)
    X = np.vstack([result.y, result.ydot, result.yddot])
    return ((A[2] - A_n[2]) @ X + b[2] * (result.v + result.d)) / b_n[2] - result.u


def error_decomposition(result: SimResult) -> dict:
    """Split the tracking error of a GSMC run into Eq. (18) and the response to its input.

    With u = k x_e + f ẋ_d + q w (Eq. (10)) and Eq. (8), the error obeys
    ẋ_e = (A_n − b_n k) x_e − b_n (q w + d̃) exactly, sliding or not.  So
    e = e_free + e_forced: ``e_free`` is Eq. (18) from the run's x_e(0)
    (:func:`sliding_prediction`), ``e_forced`` the response from rest to the
    input q·w + d̃ (:func:`nominal_residual`), held over each stored sample
    (zero-order hold, :func:`scipy.linalg.expm`).  Also ``forcing``, ``d_tilde``
    and ``t``; the stored samples must be equally spaced.
    """
    if result.s is None:
        raise ValueError(f"{result.scheme} has no switching function: error_decomposition needs a GSMC run")
    t = result.t
    dt = float(t[1] - t[0])
    if not np.allclose(np.diff(t), dt, rtol=1e-6, atol=0):
        raise ValueError("error_decomposition needs equally spaced samples (no output_step changes)")
    p = result.params
    A_cl = _gsmc.closed_loop_matrix(p)
    _, b_n = _gsmc.nominal_state_matrices(p)
    d_tilde = nominal_residual(result)
    forcing = p.q * result.w + d_tilde
    # exact ZOH step of ẋ = A_cl x − b_n f: [[A_cl, −b_n], [0, 0]] exponentiated once
    M = np.zeros((4, 4))
    M[:3, :3], M[:3, 3] = A_cl, -b_n
    E = scipy.linalg.expm(M * dt)
    Phi, gam = E[:3, :3], E[:3, 3]
    x = np.zeros(3)
    e_forced = np.empty(t.size)
    for i in range(t.size):
        e_forced[i] = x[0]
        x = Phi @ x + gam * forcing[i]
    return dict(t=t, e_free=sliding_prediction(t, p), e_forced=e_forced, forcing=forcing, d_tilde=d_tilde)


#: Readings of the loads of Eq. (2) that the paper does not rule out: name → (load model, coefficient
#: factor for J, K_d, K_p).  The book's: torques opposing motion, J, K_d, K_p per radian (Sec. 4 units).
LOAD_READINGS = {
    "book (opposing, per rad)": ("paper", 1.0),
    "sign reversed": ("reversed", 1.0),
    "per degree": ("paper", 180.0 / np.pi),
    "per degree, sign reversed": ("reversed", 180.0 / np.pi),
}


def load_readings(t_final: float = 10.0, windows=PAPER_WINDOWS, readings=None) -> list[dict]:
    """Rerun the paper's comparison under other readings of the loads (sign, units), per window.

    ``readings``: names of :data:`LOAD_READINGS` (default all).  "sign
    reversed" is ``load="reversed"`` (d = +T_L/K_t); "per degree" multiplies
    J, K_d and K_p by 180/π (the coefficients read per degree, M_f0
    unchanged).  Returns one row per reading and window: ``reading``,
    ``window``, ``rms`` (scheme → RMS e, deg) and ``ranking`` (does
    PID > PID+DOB > DOB+GSMC hold by RMS).
    """
    names = list(LOAD_READINGS) if readings is None else list(readings)
    rows = []
    for name in names:
        if name not in LOAD_READINGS:
            raise ValueError(f"unknown load reading {name!r}; valid: {', '.join(LOAD_READINGS)}")
        load, factor = LOAD_READINGS[name]
        p = PAPER.replace(J=PAPER.J * factor, K_d=PAPER.K_d * factor, K_p=PAPER.K_p * factor)
        runs = {s: cached_run(s, t_final, params=p, load=load) for s in PAPER_SCHEMES}
        for w in verdict(runs, windows)["windows"]:
            rows.append(dict(reading=name, window=w["window"], rms=w["rms"], ranking=w["rms_holds"],
                             pid_dob_helps=w["pairs"]["pid>pid+dob"]))
    return rows


def load_readings_markdown(rows: list[dict]) -> str:
    """Markdown table of :func:`load_readings`: RMS e per scheme and whether the ranking holds."""
    cols = ([("reading", "Load reading"), ("window", "Window [s]")]
            + [(f"rms_{s}", f"RMS e {LABELS[s]} [deg]") for s in PAPER_SCHEMES]
            + [("ranking", "ranking (RMS)")])
    out = [dict(reading=r["reading"], window=_window_label(*r["window"]),
                ranking="holds" if r["ranking"] else "fails", **{f"rms_{s}": r["rms"][s] for s in PAPER_SCHEMES})
           for r in rows]
    return _md_table(cols, out, left=("reading", "window"))


# ---------------------------------------------------------------------------
# the chapter's page tables and words (notebooks/04-simulation-comparison)
# ---------------------------------------------------------------------------
def window_span(window) -> str:
    """A time window as the chapter writes it: ``(0.0, 2.0)`` → ``"0-2 s"``."""
    t0, t1 = (float(x) for x in window)
    return f"{t0:g}-{t1:g} s"


def holds_word(ok: bool) -> str:
    """``"holds"`` or ``"fails"``: the word of a verdict."""
    return "holds" if ok else "fails"


def holds_where(variant: Variant) -> str:
    """Where the paper's ranking holds in a :class:`Variant`.

    ``"every window"`` (when it holds in all of more than one window), else
    the windows it holds in (``"0-2 s, 8-10 s"``), or ``"no window"``.
    """
    if variant.verdict["holds_everywhere"] and len(variant.windows) > 1:
        return "every window"
    return ", ".join(window_span(w) for w in variant.verdict["holds_in"]) or "no window"


def _num(x, dec: int) -> str:
    """Fixed decimals, thousands separated by commas (one rule for every page table)."""
    return f"{x:,.{dec}f}"


def error_table_page(rows: list[dict]):
    """The rows of :func:`error_table` as a page table (:func:`ehdob_core.chapter.table`)."""
    from .chapter import table
    head = ["Scheme", "Window [s]", "RMS e [deg]", "max |e| [deg]", "peak |v| [V]", "TV(v) [V]", "sign changes [1/s]"]
    return table(head, [[r["label"], r["window"], _num(r["rms_e"], 4), _num(r["max_e"], 4), _num(r["peak_v"], 2),
                         _num(r["tv_v"], 0), _num(r["switching_rate"], 0)] for r in rows])


def variants_table_page(vars_: Mapping[str, Variant]):
    """:func:`variants_rows` as a page table: RMS e per scheme and the verdict by RMS and by max."""
    from .chapter import table
    head = ["Variant", "Window [s]", *(f"RMS e {LABELS[s]} [deg]" for s in PAPER_SCHEMES), "ranking (RMS)",
            "ranking (max)"]
    return table(head, [[r["variant"], r["window"], *(_num(r[f"rms_{s}"], 4) for s in PAPER_SCHEMES),
                         holds_word(r["rms_holds"]), holds_word(r["max_holds"])] for r in variants_rows(vars_)],
                 align="llrrrll")


def _weight(x) -> str:
    """An LQR weight or gain: 4 digits, thousands separated, ×10ⁿ below 10⁻³."""
    from .chapter import fmt_sci
    return _num(x, 0) if x >= 999.5 else (fmt_sci(x, 3) if abs(x) < 1e-3 else f"{x:.4g}")


def lqr_table_page(scan: list[dict], window=(0.0, 2.0)):
    """An :func:`lqr_scan` as a page table: q₁, k, sliding poles, peak |v| and RMS e over ``window``."""
    import re
    from .chapter import fmt_poles, table
    window = tuple(float(x) for x in window)
    # a complex pole never breaks across lines; thousands separated as in the other columns
    nb = lambda s: re.sub(r"\d{4,}", lambda m: f"{int(m.group()):,}", s.replace(" ± ", "\u00a0±\u00a0"))
    head = ["q₁", "k₁", "k₂", "k₃", "sliding poles [rad/s]", "peak |v| [V]", f"RMS e {window_span(window)} [deg]"]
    return table(head, [[_weight(e["Q11"]), *(_weight(x) for x in e["k"]), nb(fmt_poles(e["poles"])),
                         _num(e["peak_v"], 1), _num(e["rms"][window], 4)] for e in scan])


def chattering_table_page(rows: list[dict], h: float, Ts: float):
    """:func:`chattering_rows` as a page table, each realisation named with its step ``h`` or ``Ts``.

    Keys ``relay``, ``eq``, ``digital``, ``sat`` and ``digital@<Ts>`` (the extra
    sample times of :func:`chattering`).
    """
    from .chapter import fmt_us, table
    names = {"relay": f"relay, held per step h = {fmt_us(h)}", "eq": "(a) ideal sliding",
             "digital": f"(b) sampled sgn, Ts = {fmt_us(Ts)}", "sat": f"(c) sat(s/φ), Ts = {fmt_us(Ts)}"}
    name = lambda key: names.get(key) or f"sampled sgn, Ts = {fmt_us(float(key.split('@')[1]))}"
    head = ["Realisation of sgn(s)", "RMS e [deg]", "peak |v| [V]", "TV(v) [V]", "sign changes [1/s]",
            "RMS Δv [V]", "max |Δv| [V]"]
    return table(head, [[name(r["key"]), _num(r["rms_e"], 4), _num(r["peak_v"], 2), _num(r["tv_v"], 0),
                         _num(r["switching_rate"], 0), _num(r["hf_rms"], 3), _num(r["hf_peak"], 3)] for r in rows])


# ---------------------------------------------------------------------------
# the chapter's experiments (notebooks/04-simulation-comparison): one call per computing cell
# ---------------------------------------------------------------------------
def _check_t_final(t_final) -> float:
    try:
        t = float(t_final)
    except (TypeError, ValueError):
        t = float("nan")
    if not (np.isfinite(t) and t > 0):
        raise ValueError(f"t_final must be finite and > 0 s, got {t_final!r}")
    return t


def actuator_peaks(runs: Mapping[str, SimResult], window=(8.0, 10.0)) -> dict:
    """The command of each run against the actuator (Sec. "The command against the actuator" of the chapter).

    Returns scheme → ``peak`` (max |v| over the run, V), ``t_peak`` (when it
    comes, s) and ``steady`` (max |v| over ``window``, V); v = u − d̂ of
    Eq. (19).  For a GSMC the peak is the kick u(0) of Eq. (10)
    (:func:`ehdob_core.gsmc.initial_control`).
    """
    t0, t1 = check_window(window)
    return {sc: dict(peak=r.max_abs(signal="v"), t_peak=float(r.t[np.argmax(np.abs(r.v))]),
                     steady=r.max_abs(t0, t1, signal="v")) for sc, r in runs.items()}


def verdict_lines(verd: dict) -> list[str]:
    """The printed lines of a :func:`verdict`: per window the RMS e per scheme and the ranking's fate.

    ``"0-2 s: RMS PID 0.1 ... deg -> ranking fails (by RMS: no, by max: no)"``
    (the chapter's section "Verdict", the paper's Sec. 4 and Fig. 3).
    """
    yes = lambda ok: "yes" if ok else "no"
    out = []
    for w in verd["windows"]:
        summary = ", ".join(f"{LABELS[s]} {w['rms'][s]:.4g}" for s in w["rms"])
        out.append(f"{window_span(w['window'])}: RMS {summary} deg -> ranking {holds_word(w['holds'])} "
                   f"(by RMS: {yes(w['rms_holds'])}, by max: {yes(w['max_holds'])})")
    return out


def dob_help_rms(t_final: float = 10.0, window=(8.0, 10.0)) -> dict:
    """When does the DOB help the PID? RMS e over ``window`` of the runs that answer it (chapter 04).

    Keys ``none`` and ``friction`` (scheme → RMS e, deg, of PID and PID+DOB
    without any load and with friction alone) and ``pid on G_n`` (PID alone,
    no load, on a plant equal to the nominal model, Eq. (4)'s G_UY ≈ G_n).
    Runs through :func:`cached_run`.
    """
    t_final = _check_t_final(t_final)
    t0, t1 = check_window(window)
    out = {load: {s: cached_run(s, t_final, load=load).rms(t0, t1) for s in ("pid", "pid+dob")}
           for load in ("none", "friction")}
    out["pid on G_n"] = cached_run("pid", t_final, load="none", params=PAPER.nominal_as_actual()).rms(t0, t1)
    return out


def surface_facts(result: SimResult, windows=((0.0, 0.3), (0.0, 2.0), (8.0, 10.0)), early: float = 0.3,
                  saturated: float = 0.05) -> dict:
    """Does a GSMC run slide? The numbers of the chapter's section "The state does not slide".

    ``band`` (:func:`sliding_band`), ``fraction`` (window → :func:`sliding_fraction`),
    ``s_max`` (max |s| over [0, ``early``]), ``t_back`` (:func:`surface_return_time`)
    and ``w_plus`` (share of the samples with w = +1, the relay saturated, over
    [0, ``saturated``]); s of Eq. (9).
    """
    if result.s is None:
        raise ValueError(f"{result.scheme} has no switching function s (Eq. (9)): use a GSMC scheme")
    for name, x in (("early", early), ("saturated", saturated)):
        if not (np.isfinite(x) and x > 0):
            raise ValueError(f"{name} must be finite and > 0 s, got {x!r}")
    windows = _check_windows(windows)
    return dict(band=sliding_band(result), fraction={w: sliding_fraction(result, *w) for w in windows},
                s_max=float(np.max(np.abs(result.s[result.t <= early]))), t_back=surface_return_time(result),
                w_plus=float(np.mean(result.w[result.t <= saturated] == 1.0)))


def decomposition_sizes(result: SimResult, dec: dict, t1: float = 2.0, t_area: float = 0.3) -> dict:
    """Sizes of the split e = e_free + e_forced of :func:`error_decomposition` over [0, ``t1``].

    ``resid`` (max |e − e_free − e_forced|, deg: the split's error), ``forced_max``,
    ``free_max`` (max |e_forced|, max |e_free|, deg), ``input_max`` (max |q w + d̃|, V)
    and ``integral_max``: max over [0, ``t_area``] of the running integral
    |∫(q w + d̃) dϑ| (V·s, by the rectangle rule on the step h), which Eq. (9)
    makes −s/(c·b_n).
    """
    for name, x in (("t1", t1), ("t_area", t_area)):
        if not (np.isfinite(x) and x > 0):
            raise ValueError(f"{name} must be finite and > 0 s, got {x!r}")
    m = result.t <= t1
    return dict(resid=float(np.max(np.abs(result.e - dec["e_free"] - dec["e_forced"]))),
                forced_max=float(np.max(np.abs(dec["e_forced"][m]))), free_max=float(np.max(np.abs(dec["e_free"][m]))),
                input_max=float(np.max(np.abs(dec["forcing"][m]))),
                integral_max=float(np.max(np.abs(np.cumsum(dec["forcing"][result.t <= t_area]) * result.h))))


def ideal_case(t_final: float = 10.0, window=(8.0, 10.0), early: float = 0.5) -> dict:
    """What Theorem 1 predicts in the ideal case, G_p = G_n and no load (chapter 04).

    ``dev18``: max |e − Eq. (18)| of DOB+GSMC from the paper's x(0)
    (:func:`sliding_prediction`); from x(0) = x_d(0) (:func:`matched_x0`):
    ``gsmc_max_e`` and ``gsmc_sliding`` (max |e| and :func:`sliding_fraction`
    of the GSMC alone), ``dob_late``, ``dob_early`` (max |e| of DOB+GSMC over
    ``window`` and over [0, ``early``]) and ``dhat_peak`` (max |d̂| over [0, ``early``], V).
    """
    t_final = _check_t_final(t_final)
    t0, t1 = check_window(window)
    if not (np.isfinite(early) and early > 0):
        raise ValueError(f"early must be finite and > 0 s, got {early!r}")
    Pn, x0m = PAPER.nominal_as_actual(), matched_x0(PAPER)
    paper_x0 = cached_run("dob+gsmc", t_final, params=Pn, load="none")
    gsmc_run = cached_run("gsmc", t_final, params=Pn, load="none", x0=x0m)
    dob_run = cached_run("dob+gsmc", t_final, params=Pn, load="none", x0=x0m)
    return dict(dev18=float(np.max(np.abs(paper_x0.e - sliding_prediction(paper_x0.t, Pn)))),
                gsmc_max_e=gsmc_run.max_abs(), gsmc_sliding=sliding_fraction(gsmc_run),
                dob_late=dob_run.max_abs(t0, t1), dob_early=dob_run.max_abs(0, early),
                dhat_peak=dob_run.max_abs(0, early, signal="d_hat"))


def max_reading_change(rows: list[dict], reading: str, against: str = "book (opposing, per rad)") -> float:
    """Largest relative change |RMS_reading / RMS_against − 1| over the windows and schemes of :func:`load_readings`.

    The chapter's "per degree moves no RMS error by more than ..." (errata E1, E2, E26).
    """
    by = {(r["reading"], r["window"]): r["rms"] for r in rows}
    windows = [w for (name, w) in by if name == against]
    for name in (reading, against):
        if not any(r["reading"] == name for r in rows):
            raise ValueError(f"reading {name!r} is not in the rows; they have: "
                             f"{', '.join(dict.fromkeys(r['reading'] for r in rows))}")
    return max(abs(by[reading, w][s] / by[against, w][s] - 1) for w in windows for s in by[against, w])


def initial_error_parts(t_final: float = 2.0, n: int = 4001, params: PaperParams = PAPER) -> dict:
    """Eq. (18) from each part of x_e(0) alone, on ``n`` points of [0, ``t_final``] (study question 2, exercise 1).

    ``peak_offset`` and ``rms_offset``: max |e| and RMS e (deg) of the response to
    the position offset alone, x_e(0) = [−x₁(0), 0, 0] (the velocity-matched
    variant); ``peak_velocity``: max |e| of the response to the velocity
    error alone, [0, ẏ_d(0) − x₂(0), 0] (:func:`ehdob_core.gsmc.sliding_error_response`).
    """
    from .results import windowed_rms
    t_final = _check_t_final(t_final)
    if not (isinstance(n, (int, np.integer)) and n >= 2):
        raise ValueError(f"n must be an integer ≥ 2, got {n!r}")
    t = np.linspace(0, t_final, n)
    e_off = _gsmc.sliding_error_response(t, [-params.x0[0], 0.0, 0.0], params)[0]
    e_vel = _gsmc.sliding_error_response(t, [0.0, initial_error(params)[1], 0.0], params)[0]
    return dict(peak_offset=float(np.max(np.abs(e_off))), rms_offset=windowed_rms(t, e_off),
                peak_velocity=float(np.max(np.abs(e_vel))))


def step_halving(t_final: float = 2.0, window=(1.0, 2.0)) -> dict:
    """The relay of DOB+GSMC at the default step h and at h/2 (study question 4 of chapter 04).

    :func:`chattering_rows` over ``window`` keyed ``h`` and ``h/2`` (and ``eq``,
    ideal sliding, the reference of v − v_eq): RMS e, TV(v), sign changes per
    second, RMS of v − v_eq.
    """
    t_final = _check_t_final(t_final)
    r_h = cached_run("dob+gsmc", t_final)
    chat = {"eq": ("eq", cached_run("dob+gsmc", t_final, switch="eq")), "h": ("h", r_h),
            "h/2": ("h/2", cached_run("dob+gsmc", t_final, h=r_h.h / 2))}
    return {r["key"]: r for r in chattering_rows(chat, window)}


def sampling_facts(*Ts: float, scheme: str = "dob+gsmc") -> dict:
    """The digital loop at the sample times ``Ts`` (the chapter's Fig. 4 section; its Ts and a slower one).

    ``Ts_crit`` (:func:`critical_sample_time`), then per sample time, in the
    order given: ``rho`` (the spectral radius, max |z| of :func:`sampled_poles`)
    and ``z_fast`` (the pole of smallest real part: the fast pole of Eq. (18),
    near −1 when Ts approaches Ts_crit).
    """
    if not Ts or not all(np.isfinite(T) and T > 0 for T in Ts):
        raise ValueError(f"Ts must be one or more sample times, finite and > 0 s, got {Ts!r}")
    poles = [sampled_poles(scheme, T) for T in Ts]
    return dict(Ts_crit=critical_sample_time(scheme), rho=[float(np.max(np.abs(z))) for z in poles],
                z_fast=[z[np.argmin(z.real)] for z in poles])
