"""Monte Carlo over plant uncertainty (the robustness chapter).

:func:`draw_plants` perturbs the *actual* plant and load of the paper's
scenario — the controllers (nominal model, τ, gains) stay as designed — by
independent uniform relative errors, seeded with :func:`numpy.random.default_rng`
so that every draw is reproducible.  :func:`run_monte_carlo` simulates each
scheme on each drawn plant with :func:`ehdob_core.simulate` and returns arrays
of the metrics, the outcome of every run (ok, refused as unstable, diverged)
and the DOB's small-gain number ‖QΔ‖∞ of every plant.

Each drawn plant needs its own discretised loop (a new ``expm``), so a run
costs a few tens of ms, not the few ms of a cached one; the sweep is run
with one BLAS thread (faster for these small matrices on a busy machine).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from . import schemes as _schemes
from .params import PAPER, PaperParams
from .dob import q_filter, q_peak, small_gain_margin
from .plant import actual_plant_tf, model_error_peak, nominal_plant_tf
from .simulate import SimulationDiverged, simulate, single_blas_thread

__all__ = [
    "UNCERTAIN", "LOADS", "DEFAULT_SPREAD", "FRICTION_TO_ZERO_SPREAD", "OK", "UNSTABLE", "DIVERGED",
    "STATUS_NAMES", "draw_factors", "draw_plants", "plant_factors", "outer_small_gain", "MonteCarloResult",
    "run_monte_carlo", "summary_table", "relative_spread", "parameter_sweeps", "small_gain_counts",
    "bootstrap_se", "ranking_per_plant", "without_friction", "pid_dob_characteristic", "small_gain_peaks",
    "tau_certification", "failure_counts", "theorem_exceptions", "blowup_counts",
]

#: The plant and load parameters that are uncertain (the controllers keep the nominal model).
UNCERTAIN = ("K_a", "omega_h", "xi_h", "M_f0", "J", "K_d", "K_p")

#: Issue #8: K_a, ω_h, ξ_h within ±20 %, friction M_f0 within ±50 % (relative half-widths).
DEFAULT_SPREAD = {"K_a": 0.2, "omega_h": 0.2, "xi_h": 0.2, "M_f0": 0.5}

#: Issue 14 §3: as :data:`DEFAULT_SPREAD`, but the friction factor uniform on [0, 2] — down to no
#: friction at all (mean: the paper's M_f0), where the DOB no longer helps the PID (the robustness chapter).
FRICTION_TO_ZERO_SPREAD = {"K_a": 0.2, "omega_h": 0.2, "xi_h": 0.2, "M_f0": 1.0}

#: Run outcomes in :attr:`MonteCarloResult.status`.
OK, UNSTABLE, DIVERGED = 0, 1, 2
STATUS_NAMES = {OK: "ok", UNSTABLE: "refused: loop unstable", DIVERGED: "diverged"}


#: The load coefficients: a load may vanish, so their half-width may reach 1 (factor on [0, 2]).
LOADS = ("M_f0", "J", "K_d", "K_p")


def _check_spread(spread):
    spread = dict(DEFAULT_SPREAD if spread is None else spread)
    for name, w in spread.items():
        if name not in UNCERTAIN:
            raise ValueError(f"spread names must be among {UNCERTAIN}, got {name!r}")
        if isinstance(w, bool) or not np.isscalar(w) or not np.isfinite(w):
            raise ValueError(f"spread[{name!r}] must be a finite relative half-width, got {w!r}")
        if name in LOADS and not 0 <= w <= 1:
            raise ValueError(f"spread[{name!r}] must be a relative half-width 0 ≤ w ≤ 1 (a load may vanish, "
                             f"it may not change sign), got {w!r}")
        if name not in LOADS and not 0 <= w < 1:
            raise ValueError(f"spread[{name!r}] must be a relative half-width 0 ≤ w < 1 (a plant parameter "
                             f"stays positive), got {w!r}")
    return spread


def draw_factors(n: int, seed: int = 0, spread: dict | None = None) -> dict[str, np.ndarray]:
    """Relative factors ``1 + w·U(−1, 1)`` per uncertain parameter, shape (n,) each.

    The parameters are drawn in the order of ``spread`` from one
    ``numpy.random.default_rng(seed)``: the same ``(n, seed, spread)`` always
    gives the same factors, and the first m draws of a longer sweep are the
    draws of the shorter one.
    """
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
        raise ValueError(f"n (number of draws) must be an integer ≥ 1, got {n!r}")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise TypeError(f"seed must be an integer, got {seed!r}")
    spread = _check_spread(spread)
    rng = np.random.default_rng(seed)
    u = rng.uniform(-1.0, 1.0, size=(n, len(spread)))      # row = one plant
    return {name: 1.0 + w * u[:, j] for j, (name, w) in enumerate(spread.items())}


def draw_plants(n: int, seed: int = 0, spread: dict | None = None,
                base: PaperParams = PAPER) -> list[PaperParams]:
    """``n`` perturbed copies of ``base``: each uncertain field times its factor from :func:`draw_factors`.

    Parameters
    ----------
    n : int
        Number of plants.
    seed : int
        Seed of :func:`numpy.random.default_rng` (reproducible).
    spread : dict, optional
        Relative half-width per parameter of :data:`UNCERTAIN` (uniform
        distribution); default :data:`DEFAULT_SPREAD`.  Below 1 for the
        plant (K_a, ω_h, ξ_h stay positive); up to 1 for the loads of
        Eq. (2) (:data:`LOADS`: a factor on [0, 2] includes no load at all).
    base : PaperParams
        Nominal design; only the fields in ``spread`` change.
    """
    f = draw_factors(n, seed, spread)
    return [base.replace(**{name: float(getattr(base, name) * f[name][i]) for name in f}) for i in range(n)]


def plant_factors(plants, base: PaperParams = PAPER) -> dict[str, np.ndarray]:
    """value/base of every uncertain parameter over a list of plants (those that vary)."""
    out = {}
    for name in UNCERTAIN:
        b = getattr(base, name)
        vals = np.array([getattr(p, name) for p in plants], float)
        if b != 0 and np.any(vals != b):
            out[name] = vals / b
    return out


def outer_small_gain(params: PaperParams, scheme: str, n_freq: int = 4000) -> float:
    """‖QΔ/(1 + C G_p)‖∞: the DOB's small-gain number with the outer controller C in the loop.

    With the outer feedback u = −C(s) y (+ reference terms) — C = k_p + k_i/s +
    k_d s for the PID, C = k₁ + k₂s + k₃s² for the GSMC (u = k x_e with
    x = [y, ẏ, ÿ]) — and v = u − d̂, d̂ = Q(G_n⁻¹ y − v), the loop's
    characteristic function is 1 + C G_p + QΔ, Δ = G_p/G_n − 1.  If the loop
    without the DOB (1 + C G_p) is stable and this number is < 1, the loop
    with the DOB is stable too (the argument principle: QΔ cannot move a zero
    of 1 + C G_p across the imaginary axis).  :func:`ehdob_core.dob.small_gain_margin`
    is the same number with C = 0, the DOB's inner loop alone.  The Coulomb
    friction (an input) and the tiny linear loads are left out.
    """
    sch = _schemes.get(scheme)
    if not sch.has_dob:
        with_dob = [n for n, s in _schemes.REGISTRY.items() if s.has_dob]
        raise ValueError(f"outer_small_gain needs a scheme with a DOB ({' or '.join(map(repr, with_dob))}), "
                         f"got {scheme!r}")
    w = np.logspace(-2, 6, n_freq)
    jw = 1j * w
    Q, Gp, Gn = (np.squeeze(G(jw)) for G in (q_filter(params.tau), actual_plant_tf(params), nominal_plant_tf(params)))
    if sch.outer == "pid":
        C = params.k_p + params.k_i / jw + params.k_d * jw
    else:
        k1, k2, k3 = params.k
        C = k1 + k2 * jw + k3 * jw**2
    return float(np.max(np.abs(Q * (Gp - Gn) / Gn / (1.0 + C * Gp))))


@dataclass
class MonteCarloResult:
    """Outcome of :func:`run_monte_carlo`; rows are schemes, columns plants.

    Metrics are NaN where the run did not complete (``status != OK``).
    """

    schemes: tuple
    plants: list
    window: tuple
    rms: np.ndarray            #: RMS tracking error over ``window``, deg
    max_abs: np.ndarray        #: max |e| over ``window``, deg
    max_v: np.ndarray          #: max |v| over ``window``, V
    status: np.ndarray         #: OK, UNSTABLE (simulate refused it) or DIVERGED
    small_gain: np.ndarray     #: ‖QΔ‖∞ per plant (< 1: the DOB small-gain test passes)
    small_gain_outer: np.ndarray   #: :func:`outer_small_gain` per scheme and plant (NaN without a DOB)
    messages: dict = field(default_factory=dict)   #: (scheme, draw) → error message

    def index(self, scheme: str) -> int:
        """Row of a scheme."""
        if scheme not in self.schemes:
            raise ValueError(f"scheme {scheme!r} is not in this result {self.schemes}")
        return self.schemes.index(scheme)

    def failed(self, scheme: str, blowup_rms: float | None = None) -> np.ndarray:
        """Boolean per plant: refused, diverged, or (if given) RMS error above ``blowup_rms``."""
        i = self.index(scheme)
        bad = self.status[i] != OK
        if blowup_rms is not None:
            bad = bad | (np.nan_to_num(self.rms[i], nan=np.inf) > blowup_rms)
        return bad

    def summary(self) -> list[dict]:
        """Per scheme: completed runs, failures by kind, median / 5 % / 95 % / max of the RMS error."""
        rows = []
        for i, s in enumerate(self.schemes):
            ok = self.status[i] == OK
            r = self.rms[i][ok]
            q = np.percentile(r, [5, 50, 95]) if r.size else [np.nan] * 3
            rows.append(dict(scheme=s, n=len(self.plants), ok=int(ok.sum()),
                             unstable=int(np.sum(self.status[i] == UNSTABLE)),
                             diverged=int(np.sum(self.status[i] == DIVERGED)),
                             rms_p5=float(q[0]), rms_median=float(q[1]), rms_p95=float(q[2]),
                             rms_max=float(r.max()) if r.size else np.nan,
                             max_abs_median=float(np.median(self.max_abs[i][ok])) if r.size else np.nan))
        return rows


def run_monte_carlo(schemes, plants, *, t_final: float = 2.0, window: tuple = (0.0, 2.0),
                    progress: bool = True, desc: str = "Monte Carlo", **sim_kw) -> MonteCarloResult:
    """Simulate every scheme on every plant (:func:`ehdob_core.simulate`).

    Parameters
    ----------
    schemes : str or sequence of str
        Schemes of :data:`ehdob_core.SCHEMES`.
    plants : sequence of PaperParams
        E.g. from :func:`draw_plants`.
    t_final : float
        Simulated time, s.
    window : (t0, t1)
        Interval of the metrics, s.
    progress : bool
        Show a :mod:`tqdm.auto` progress bar (a widget in Jupyter, text in a terminal).
    **sim_kw
        Passed to :func:`ehdob_core.simulate` (``switch``, ``phi``, ``Ts``, ...).

    Returns
    -------
    MonteCarloResult

    Notes
    -----
    A ``ValueError`` from a drawn plant (the loop is unstable before
    simulating) and :class:`ehdob_core.SimulationDiverged` are recorded per
    run (``status``, ``messages``), never hidden; any error on the *first*
    plant's settings that is not about stability (a bad option) is raised:
    every scheme is first run once on ``plants[0]``'s nominal design.
    """
    schemes = (schemes,) if isinstance(schemes, str) else tuple(schemes)
    for s in schemes:
        _schemes.check_scheme(s)
    plants = list(plants)
    if not plants or not all(isinstance(p, PaperParams) for p in plants):
        raise ValueError("plants must be a non-empty sequence of PaperParams (see draw_plants)")
    t0, t1 = window
    if not (0 <= t0 < t1 <= t_final):
        raise ValueError(f"window must satisfy 0 ≤ t0 < t1 ≤ t_final = {t_final:g}, got {window!r}")
    ns, n = len(schemes), len(plants)
    rms, emax, vmax = (np.full((ns, n), np.nan) for _ in range(3))
    status = np.zeros((ns, n), dtype=int)
    messages = {}
    try:
        from tqdm.auto import tqdm
    except ImportError:                                        # pragma: no cover - tqdm is required
        tqdm = None
    with single_blas_thread():
        nominal = plants[0].replace(**{k: getattr(PAPER, k) for k in UNCERTAIN})
        for s in schemes:          # bad options fail here, loudly, not as n "unstable" runs
            simulate(s, t_final, params=nominal, **sim_kw)
        sg = np.array([small_gain_margin(p) for p in plants])
        sgo = np.array([[outer_small_gain(p, s) if _schemes.get(s).has_dob else np.nan for p in plants]
                        for s in schemes])
        bar = tqdm(total=ns * n, desc=desc, disable=not progress) if tqdm else None
        for i, s in enumerate(schemes):
            for j, p in enumerate(plants):
                try:
                    r = simulate(s, t_final, params=p, **sim_kw)
                except SimulationDiverged as exc:
                    status[i, j], messages[(s, j)] = DIVERGED, str(exc)
                except ValueError as exc:
                    status[i, j], messages[(s, j)] = UNSTABLE, str(exc)
                else:
                    rms[i, j], emax[i, j] = r.rms(t0, t1), r.max_abs(t0, t1)
                    vmax[i, j] = r.max_abs(t0, t1, signal="v")
                if bar is not None:
                    bar.update(1)
        if bar is not None:
            bar.close()
    return MonteCarloResult(schemes=schemes, plants=plants, window=(t0, t1), rms=rms, max_abs=emax,
                            max_v=vmax, status=status, small_gain=sg, small_gain_outer=sgo,
                            messages=messages)


# ---------------------------------------------------------------------------
# the robustness chapter's studies (notebooks/07-robustness-monte-carlo)
# ---------------------------------------------------------------------------
def summary_table(result: MonteCarloResult):
    """:meth:`MonteCarloResult.summary` as a page table: completed runs and the RMS error's 5 %, median, 95 %, max.

    An :class:`ehdob_core.reproduce.Table` (Markdown in Jupyter, HTML in the book).
    """
    from .reproduce import Table
    head = "| scheme | completed | 5 % | median | 95 % | max |\n|:---|---:|---:|---:|---:|---:|\n"
    return Table(f"RMS tracking error over {result.window[0]:g}-{result.window[1]:g} s [deg]\n\n" + head + "".join(
        f"| {_schemes.label(r['scheme'])} | {r['ok']} | {r['rms_p5']:.4f} | {r['rms_median']:.4f} | "
        f"{r['rms_p95']:.4f} | {r['rms_max']:.4f} |\n" for r in result.summary()))


def relative_spread(values) -> float:
    """(95th − 5th percentile) / median of ``values``: the spread of a metric relative to its typical size."""
    x = np.asarray(values, float).ravel()
    if x.size == 0 or not np.all(np.isfinite(x)):
        raise ValueError("values must be a non-empty array of finite numbers")
    return float((np.percentile(x, 95) - np.percentile(x, 5)) / np.median(x))


def parameter_sweeps(factors, names=("K_a", "omega_h", "xi_h"), schemes=("pid", "pid+dob", "dob+gsmc"),
                     base: PaperParams = PAPER, **mc_kw) -> dict[str, MonteCarloResult]:
    """One-parameter sweeps: for each name, :func:`run_monte_carlo` on ``base`` with that parameter × each factor.

    Returns name → MonteCarloResult (columns in the order of ``factors``).
    ``mc_kw``: keywords of :func:`run_monte_carlo` (``progress`` defaults to False).
    """
    factors = np.asarray(factors, float).ravel()
    if factors.size == 0 or not np.all(factors > 0):
        raise ValueError("factors must be a non-empty array of positive numbers")
    bad = [n for n in names if n not in UNCERTAIN]
    if bad:
        raise ValueError(f"names must be parameters of {UNCERTAIN}, got {bad[0]!r}")
    import inspect
    from .errors import check_keywords
    valid = [n for fn in (run_monte_carlo, simulate) for n, p in inspect.signature(fn).parameters.items()
             if p.kind == p.KEYWORD_ONLY or (fn is simulate and n == "t_final")]
    check_keywords("parameter_sweeps", mc_kw, [n for n in dict.fromkeys(valid) if n != "params"])
    mc_kw.setdefault("progress", False)
    return {name: run_monte_carlo(schemes, [base.replace(**{name: float(getattr(base, name) * f)}) for f in factors],
                                  **mc_kw) for name in names}


def small_gain_counts(result: MonteCarloResult, scheme: str) -> dict[str, int]:
    """How the small-gain tests of a DOB ``scheme`` compare with its simulated outcome, over the plants.

    ``sg``: plants failing the inner-loop test ‖QΔ‖∞ < 1; ``sgo``: failing the
    test with the outer loop (:func:`outer_small_gain`); ``fail``: runs that
    failed (:meth:`MonteCarloResult.failed`); ``fail_without_sg``: failures
    where the inner test passed; ``refused``: runs refused as unstable.
    """
    i = result.index(scheme)
    if not _schemes.get(scheme).has_dob:
        raise ValueError(f"scheme must have a DOB (the small-gain tests are the DOB's), got {scheme!r}")
    sg_fail, fail = result.small_gain >= 1, result.failed(scheme)
    return dict(sg=int(sg_fail.sum()), sgo=int((result.small_gain_outer[i] >= 1).sum()), fail=int(fail.sum()),
                fail_without_sg=int((fail & ~sg_fail).sum()), refused=int(np.sum(result.status[i] == UNSTABLE)))


def bootstrap_se(values, sizes, n_boot: int = 2000, rng=None) -> dict[int, tuple[float, float]]:
    """Bootstrap standard errors of the median and of the 95th percentile of samples of each size.

    For each n of ``sizes`` (in order, drawing from ``rng``): ``n_boot``
    resamples of n values drawn with replacement from ``values``; returns
    n → (std of their medians, std of their 95th percentiles).
    """
    x = np.asarray(values, float).ravel()
    rng = np.random.default_rng() if rng is None else rng
    if x.size == 0 or int(n_boot) < 2:
        raise ValueError("values must be non-empty and n_boot >= 2")
    out = {}
    for n in sizes:
        if int(n) < 1:
            raise ValueError(f"every size must be >= 1, got {n!r}")
        boot = x[rng.integers(0, x.size, size=(int(n_boot), int(n)))]
        out[int(n)] = (float(np.std(np.median(boot, axis=1))), float(np.std(np.percentile(boot, 95, axis=1))))
    return out


def ranking_per_plant(result: MonteCarloResult, order=None) -> np.ndarray:
    """Per plant: does the paper's ranking (errors decreasing along ``order``) hold by RMS error?

    ``order`` defaults to the paper's PID, PID+DOB, DOB+GSMC (Sec. 4, Fig. 3;
    :func:`ehdob_core.reproduce.ranking_holds`), every scheme in ``result``.
    A plant where a run did not complete (NaN) counts as not holding.
    """
    order = tuple(_schemes.PAPER_SCHEMES if order is None else order)
    if len(order) < 2:
        raise ValueError(f"order must name at least two schemes, got {order!r}")
    rms = np.array([result.rms[result.index(s)] for s in order])
    return np.all(rms[:-1] > rms[1:], axis=0)


# --------------------------------------------------------------------------- the robustness chapter's experiments
def without_friction(n: int, seed: int, spread: dict | None = None, base: PaperParams = PAPER) -> dict:
    """Does the DOB help the PID without friction? The robustness chapter's runs with M_f0 = 0.

    On ``base`` without friction: ``rms`` (scheme → RMS e over 0-2 s of PID and
    PID+DOB, deg) and ``pid_on_G_n`` (the PID alone on a plant equal to the
    nominal model, Eq. (4)'s G_UY ≈ G_n).  Then ``n`` plants drawn with
    :func:`draw_plants` (``seed``; the K_a, ω_h, ξ_h half-widths of ``spread``,
    default :data:`FRICTION_TO_ZERO_SPREAD`; no friction): ``result``
    (:class:`MonteCarloResult` of PID, PID+DOB), ``ratio`` (RMS of PID+DOB over
    PID, per plant) and ``K_a`` (each plant's gain).
    """
    spread = FRICTION_TO_ZERO_SPREAD if spread is None else spread
    missing = [k for k in ("K_a", "omega_h", "xi_h") if k not in spread]
    if missing:
        raise ValueError(f"spread must give the half-widths of K_a, omega_h and xi_h; missing {missing}")
    p0 = base.replace(M_f0=0.0)
    on_Gn = p0.nominal_as_actual()
    rms = {s: simulate(s, params=p0).rms(0, 2) for s in ("pid", "pid+dob")}
    plants = draw_plants(n, seed=seed, spread={k: spread[k] for k in ("K_a", "omega_h", "xi_h")}, base=p0)
    res = run_monte_carlo(["pid", "pid+dob"], plants, progress=False)
    return dict(rms=rms, pid_on_G_n=simulate("pid", params=on_Gn).rms(0, 2), result=res,
                ratio=res.rms[1] / res.rms[0], K_a=np.array([p.K_a for p in plants]))


def pid_dob_characteristic(params: PaperParams) -> dict:
    """The three terms of χ = 1 + C G_p + QΔ at the rightmost eigenvalue of the PID+DOB loop.

    The robustness chapter's theorem (small gain with the outer loop): the
    eigenvalues of the closed loop (:func:`ehdob_core.closed_loop_system`) are the
    zeros of χ, Δ = (G_p − G_n)/G_n, C = k_p + k_i/s + k_d s.  Returns
    ``eigenvalue`` (the one of largest real part) and ``terms``
    (1, C G_p, QΔ at it; G_p from :func:`ehdob_core.plant.plant_ss`, v → y with
    the linear load torques folded in), whose sum vanishes there.
    """
    from .plant import plant_ss
    from .simulate import closed_loop_system
    ev = np.linalg.eigvals(closed_loop_system("pid+dob", params).A)
    lam = ev[np.argmax(ev.real)]
    s_ = complex(lam)
    G_loaded = plant_ss(params)[0, 0]
    Gp, Gn, Q = (complex(np.squeeze(G(s_))) for G in (G_loaded, nominal_plant_tf(params), q_filter(params.tau)))
    C = params.k_p + params.k_i / s_ + params.k_d * s_
    return dict(eigenvalue=lam, terms=(1.0, C * Gp, Q * (Gp - Gn) / Gn))


def small_gain_peaks(params: PaperParams = PAPER) -> dict:
    """Where the factors of ‖QΔ‖∞ peak: the model error Δ(jω) and the Q-filter of Eq. (7) (exercise 2 of chapter 07).

    ``delta_max`` and ``w_delta``: max |G_p/G_n − 1| over ω on 20001 log points
    of 10⁻¹…10⁴ rad/s, and where (rad/s); ``q_max`` and ``x_q_max``: max |Q(jx)|
    of Eq. (7) with τ = 1 over 50001 points of x = ωτ in [0.01, 5], and where.
    """
    _, w_delta, delta_max = model_error_peak(np.logspace(-1, 4, 20001), params)
    q_max, x_q_max = q_peak(x=np.linspace(0.01, 5, 50001))
    return dict(delta_max=delta_max, w_delta=w_delta, q_max=q_max, x_q_max=x_q_max)


def tau_certification(taus, plants, scheme: str = "pid+dob", base: PaperParams = PAPER) -> dict:
    """The outer small-gain test against the DOB's τ, on one plant and over a set (exercise 2 of chapter 07).

    For each τ of ``taus``: ``paper`` (:func:`outer_small_gain` of ``base``),
    ``worst`` (its largest value over ``plants``) and ``n_unstable`` (how many
    of ``plants`` give an unstable loop, max Re λ ≥ 0 of
    :func:`ehdob_core.closed_loop_poles`, the switching function's integral
    state left out); arrays in the order of ``taus``.
    """
    from .model import closed_loop_poles
    taus = np.asarray(taus, float).ravel()
    if taus.size == 0 or not np.all(np.isfinite(taus) & (taus > 0)):
        raise ValueError(f"taus must be a non-empty sequence of finite values > 0 s, got {taus!r}")
    if len(plants) == 0:
        raise ValueError("plants must contain at least one PaperParams")
    paper = np.array([outer_small_gain(base.replace(tau=float(t_)), scheme) for t_ in taus])
    worst = np.array([max(outer_small_gain(p.replace(tau=float(t_)), scheme) for p in plants) for t_ in taus])
    n_unstable = np.array([sum(closed_loop_poles(scheme, p.replace(tau=float(t_))).real.max() >= 0 for p in plants)
                           for t_ in taus])
    return dict(paper=paper, worst=worst, n_unstable=n_unstable)


def failure_counts(results, schemes) -> dict[str, int]:
    """How many runs of each scheme did not complete (status ≠ OK), summed over several :class:`MonteCarloResult`."""
    results = list(results)
    return {s: int(sum(np.sum(r.failed(s)) for r in results)) for s in schemes}


def theorem_exceptions(result: MonteCarloResult, scheme: str, without: str) -> int:
    """Plants that contradict the small gain with the outer loop: ``scheme`` failed although the loop without
    the DOB (``without``, e.g. ``"pid"`` for ``"pid+dob"``) ran and :func:`outer_small_gain` < 1.

    The robustness chapter's theorem says there are none.
    """
    i, j = result.index(scheme), result.index(without)
    if not _schemes.get(scheme).has_dob or _schemes.get(without).has_dob:
        raise ValueError(f"scheme must have a DOB and without must not, got {scheme!r} and {without!r}")
    return int(np.sum(result.failed(scheme) & (result.small_gain_outer[i] < 1) & (result.status[j] == OK)))


def blowup_counts(result: MonteCarloResult, factor: float, base: PaperParams = PAPER) -> dict[str, int]:
    """Completed runs whose RMS error exceeds ``factor`` times that of the nominal plant, per scheme.

    The nominal run is :func:`ehdob_core.simulate` of each scheme on ``base``
    (t_final = the end of the result's window), its RMS e over the same window.
    """
    if not (np.isfinite(factor) and factor > 0):
        raise ValueError(f"factor must be finite and > 0, got {factor!r}")
    t0, t1 = result.window
    nominal = {s: simulate(s, t1, params=base).rms(t0, t1) for s in result.schemes}
    return {s: int(np.sum(result.rms[result.index(s)] > factor * nominal[s])) for s in result.schemes}
