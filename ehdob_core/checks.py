"""One check path: every problem of a (scheme, parameters, options) before simulating.

:func:`check` returns a :class:`Report`: the list of :class:`Problem` found
(``"error"``: the simulator refuses; ``"warning"``: reported, the run goes
ahead) and the numbers the tests computed on the way (closed-loop
eigenvalues, the sampled spectral radius, the DOB's small-gain number, the
integration step to use).  :func:`ehdob_core.simulate` calls it once and
hands the report on (on the result, or on the :class:`SimulationRefused`
it raises); the dashboard, the frames, the Monte Carlo and the command line
all go through it, and nothing recomputes it.

The tests, in the order they are made:

* structure: switch realisation against a digital controller, the run
  length against the step and the sample time, the validated τ range of the
  DOB, Theorem 1's conditions on k and c (A_n − b_n k Hurwitz, c·b_n > 0),
  amplitudes that overflow the divergence test;
* robustness (only with ``robustness="warn"`` or ``"refuse"``): the DOB's
  small-gain test ‖QΔ‖∞ < 1 (:func:`ehdob_core.dob.small_gain_margin`), a
  *sufficient* condition;
* stability (skipped after a structural error): the continuous loop's
  eigenvalues with the switching frozen (and the step against its fastest
  mode), or the sampled loop's spectral radius at ``Ts``;
* memory: the stored samples must fit in ``max_bytes`` (refused before
  anything is allocated; ``output_step`` stores every n-th step);
* the actuator (a warning): the command at t = 0, computed exactly, against
  the servo-valve range ±``v_max``; after the run
  :func:`peak_command_problems` compares the peak of the command.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .blas import single_threaded
from . import schemes
from .dob import small_gain_margin
from .gsmc import check_theorem1
from .gsmc import CONTROLLER_INPUTS
from .model import LOOP_OUTPUTS, initial_state, loop_system, stability_matrix
from .options import SimOptions
from .params import PAPER, PaperParams
from .reference import SineReference
from .sampled import critical_sample_time, digital_controller, loop_spectral_radius

__all__ = ["Problem", "Report", "SimulationRefused", "check", "peak_command_problems", "TAU_MIN", "H_LAMBDA_MAX",
           "BYTES_PER_SAMPLE", "CHUNK", "sub_steps", "stride_of", "stored_samples"]

#: Smallest τ with which the simulator is validated against solve_ivp (tests).
TAU_MIN = 1e-4
#: Largest h·|λ|max (fastest closed-loop mode) for the step: the linear part
#: is exact at any h, but the held switch, friction and measurement inputs
#: are not; measured against solve_ivp and h/10, h·|λ| = 3 and 10 are still
#: accurate to 3e-4 and 1e-5 deg.  Above this bound the default step is
#: refined and an explicit h is refused.
H_LAMBDA_MAX = 20.0


#: Memory per stored sample of a run, bytes: 16 float64 (the signals of the result, the reference and the
#: kernel's output rows), an estimate on the safe side.
BYTES_PER_SAMPLE = 128
#: Steps (or samples) per call of a kernel: the reference and the noise are computed per chunk, so that a
#: long run with a coarse ``output_step`` needs little memory.
CHUNK = 1 << 16


def sub_steps(Ts: float, h: float) -> int:
    """Plant sub-steps per sample of a digital run: the smallest M with Ts/M ≤ h."""
    return max(1, int(math.ceil(Ts / h - 1e-9)))


def stride_of(output_step, h: float) -> int:
    """Stored samples are every ``stride``-th step: round(output_step / h), at least 1 (every step for None)."""
    return 1 if output_step is None else max(1, int(round(output_step / h)))


def stored_samples(opts: SimOptions, h: float) -> tuple[int, float]:
    """(number of stored samples, their spacing in s) of a run with step ``h`` (the engines' grid)."""
    if opts.digital is None:
        stride = stride_of(opts.output_step, h)
        return int(round(opts.t_final / h)) // stride + 1, stride * h
    M = sub_steps(opts.Ts, opts.step)
    hh = opts.Ts / M
    stride = stride_of(opts.output_step, hh)
    return int(round(opts.t_final / opts.Ts)) * M // stride + 1, stride * hh


@dataclass(frozen=True)
class Problem:
    """One finding of :func:`check`: ``severity`` "error" (refused) or "warning", a ``topic``, a message."""

    severity: str
    topic: str
    message: str
    value: float | None = None

    def __str__(self):
        return self.message


@dataclass(frozen=True)
class Report:
    """What :func:`check` found for one scheme, parameter set and options.

    ``problems``: every :class:`Problem`; ``h``: the integration step to use
    (the default refined for very fast modes); ``eigenvalues``: of the
    continuous loop without σ (continuous controllers); ``spectral_radius``:
    of the sampled loop (digital controllers); ``small_gain``: ‖QΔ‖∞ (DOB
    schemes, when the robustness test was asked for).
    """

    scheme: str
    params: PaperParams
    options: SimOptions
    problems: tuple = ()
    h: float | None = None
    eigenvalues: np.ndarray | None = None
    spectral_radius: float | None = None
    small_gain: float | None = None

    @property
    def errors(self) -> list[Problem]:
        """The problems that make the simulator refuse."""
        return [p for p in self.problems if p.severity == "error"]

    @property
    def warnings(self) -> list[Problem]:
        """The problems reported without refusing."""
        return [p for p in self.problems if p.severity == "warning"]

    @property
    def ok(self) -> bool:
        """True if nothing makes the simulator refuse."""
        return not self.errors

    def cause(self) -> str:
        """The likely cause of an instability or a divergence (the estimator's lag, the DOB's small gain)."""
        return _cause(self.scheme, self.params, self.options, self.small_gain)

    def raise_errors(self) -> None:
        """Raise :class:`SimulationRefused` (a ValueError) with every error, if there is one."""
        if self.errors:
            raise SimulationRefused("; ".join(p.message for p in self.errors), self)


class SimulationRefused(ValueError):
    """The simulator refused a run before simulating; ``report`` is the :class:`Report` of :func:`check`."""

    def __init__(self, message: str, report: Report):
        super().__init__(message)
        self.report = report


def _structure(scheme, params, opts, h) -> list:
    sch, out = schemes.get(scheme), []
    err = lambda topic, msg: out.append(Problem("error", topic, msg))     # noqa: E731
    if opts.digital is not None and opts.switch == "eq":
        err("switch", "switch='eq' (ideal sliding) is a continuous-time notion; use Ts=None or 'sgn'/'sat'")
    if opts.t_final < h:
        err("t_final", f"t_final = {opts.t_final:g} s must be at least one integration step h = {h:g} s")
    if opts.digital is not None and opts.Ts > opts.t_final:
        err("Ts", f"Ts = {opts.Ts:g} s must not exceed t_final = {opts.t_final:g} s")
    if sch.has_dob and params.tau < TAU_MIN:
        err("tau", f"tau = {params.tau:g} s is below {TAU_MIN:g} s, the range in which the simulator is "
                   f"validated: the DOB's realisation has terms in 1/τ⁴ and its matrix exponential loses "
                   f"accuracy there")
    if sch.has_switching_function:
        chk = check_theorem1(params)
        if not chk.ok:
            err("theorem1", "k / c violate Theorem 1: " + "; ".join(chk.messages))
    x0 = np.asarray(params.x0, float)
    if not math.isfinite(1e3 * (params.amplitude + float(np.max(np.abs(x0))) + 1.0)):
        err("amplitude", "amplitude and x0 are too large to detect a divergence (their scale overflows)")
    return out


def _robustness(scheme, params, opts) -> tuple[list, float | None]:
    if opts.robustness == "ignore" or not schemes.get(scheme).has_dob:
        return [], None
    sg = small_gain_margin(params)
    if sg < 1:
        return [], sg
    sev = "error" if opts.robustness == "refuse" else "warning"
    return [Problem(sev, "small_gain", f"inner DOB loop not robustly stable: small-gain test ‖QΔ‖∞ = {sg:.3g} "
                                       f"≥ 1 at τ = {params.tau:.4g} s (model error too large for this Q "
                                       f"bandwidth: increase τ, or reduce the plant/model mismatch)", sg)], sg


def _cause(scheme, params, opts, small_gain) -> str:
    causes = []
    m = opts.controller.measurement
    if m.measurement != "exact":
        what = (f"omega_f = {m.omega_f:g} rad/s" if m.measurement == "differentiator"
                else f"observer_poles = {m.observer_poles}")
        causes.append(f"the lag of the {m.measurement} state estimate ({what}; try a faster one)")
    if schemes.get(scheme).has_dob:
        sg = small_gain_margin(params) if small_gain is None else small_gain
        if sg >= 1:
            causes.append(f"the DOB inner loop fails the small-gain test ‖QΔ‖∞ = {sg:.3g} ≥ 1 for τ = {params.tau:g} s")
    return "; ".join(causes) or "the gains for this plant (k_p, k_i, k_d or k)"


def _continuous_stability(scheme, params, opts, cause) -> tuple[list, float, np.ndarray]:
    sys = loop_system(scheme, params, opts.load, opts.controller)
    eig = np.linalg.eigvals(stability_matrix(sys.A, sys.state_labels))
    fastest, h, out = float(np.max(np.abs(eig))), opts.step, []
    if h * fastest > H_LAMBDA_MAX:
        if opts.h is not None:
            out.append(Problem("error", "h", f"h = {h:g} s is too long for this loop's fastest mode ({fastest:.4g} "
                                             f"rad/s): need h·|λ|max ≤ {H_LAMBDA_MAX:g}, i.e. h ≤ "
                                             f"{H_LAMBDA_MAX / fastest:.3g} s", h))
        else:         # refine the default step (recorded in the result's .h), dividing t_final exactly
            h = opts.t_final / math.ceil(opts.t_final * fastest / H_LAMBDA_MAX)
    if np.max(eig.real) >= 0:
        worst = eig[np.argmax(eig.real)]
        out.append(Problem("error" if opts.check_stability else "warning", "stability",
                           f"the {scheme} closed loop (switching terms frozen) is unstable, eigenvalue "
                           f"{worst:.4g}; likely cause: {cause()}", float(worst.real)))
    return out, h, eig


def _sampled_stability(scheme, params, opts, cause) -> tuple[list, float]:
    rho, _ = loop_spectral_radius(scheme, params, opts.load, opts.controller, opts.digital)
    if rho < 1:
        return [], rho
    if not opts.check_stability:
        return [Problem("warning", "sampling", f"sampling too slow: the {scheme} loop sampled at Ts = "
                                               f"{opts.Ts:g} s has spectral radius {rho:.4g} ≥ 1", rho)], rho
    d, c = opts.digital, opts.controller
    tc = critical_sample_time(scheme, params, opts.load, derivative=c.derivative, N=c.N,
                              discretisation=d.discretisation, sigma_discretisation=d.sigma_discretisation,
                              dob_discretisation=d.dob_discretisation, **c.measurement.kwargs())
    return [Problem("error", "sampling", f"sampling too slow: Ts = {opts.Ts:g} s is too long for the {scheme} "
                                         f"loop: sampled closed loop (switching frozen) has spectral radius "
                                         f"{rho:.4g} ≥ 1; it is stable for Ts < {tc:.4g} s with these gains "
                                         f"(check_stability=False runs it anyway; likely cause: {cause()})",
                    rho)], rho


def _memory(opts, h) -> list:
    rows, spacing = stored_samples(opts, h)
    fixed = CHUNK * 56                        # the reference, noise and input rows of one chunk
    need = rows * BYTES_PER_SAMPLE + fixed
    if need <= opts.max_bytes:
        return []
    room = (0.9 * opts.max_bytes - fixed) / BYTES_PER_SAMPLE      # samples that fit, with a 10 % margin
    hint = (f"store every n-th sample with output_step (e.g. output_step={math.ceil(rows / room) * spacing:.3g} s), "
            f"shorten t_final, or raise max_bytes" if room >= 2 else "raise max_bytes")
    return [Problem("error", "memory", f"this run would store {rows:,} samples ({need / 1e6:,.1f} MB) above the "
                                       f"memory budget max_bytes = {opts.max_bytes / 1e6:,.1f} MB: {hint}", need)]


def _initial_command(scheme, params, opts) -> float:
    """v(0) exactly, before simulating: s(0) = 0 (Eq. (9)) so the switch value is 0, d̂(0) = 0."""
    ref = SineReference(params.amplitude, params.frequency) if opts.reference is None else opts.reference
    R0 = ref(np.zeros(1))[:, 0]
    x0 = np.asarray(params.x0, float)
    z0 = initial_state(scheme, params, x0, opts.controller, R0)
    s0 = float(np.asarray(params.c) @ (R0[:3] - x0))
    if opts.digital is None:
        sys = loop_system(scheme, params, opts.load, opts.controller)
        i = LOOP_OUTPUTS.index("v")
        ex = np.concatenate([R0, [s0, 0.0, np.sign(x0[1]), 0.0]])
        return float(sys.C[i] @ z0 + sys.D[i] @ ex)
    ctrl = digital_controller(scheme, params, opts.controller, opts.digital)
    inp = np.concatenate([x0, R0, [0.0, s0]])
    assert inp.size == len(CONTROLLER_INPUTS)
    return float(ctrl.C[1] @ z0[3:] + ctrl.D[1] @ inp)


def _actuator(scheme, params, opts) -> list:
    v0 = _initial_command(scheme, params, opts)
    if abs(v0) <= params.v_max:
        return []
    return [Problem("warning", "actuator", f"the command at t = 0 is v(0) = {v0:.4g} V, beyond the servo-valve "
                                           f"input range ±{params.v_max:g} V (v_max, the book's assumption)", v0)]


def peak_command_problems(result) -> list:
    """The warning of a run whose command v leaves the servo-valve range ±v_max (after simulating).

    The check before simulating can only compute v(0) exactly; the peak over
    the run needs the run (the engines add this warning to ``result.problems``
    in place of the v(0) one).
    """
    a = np.abs(np.asarray(result.v))
    v_max = result.params.v_max
    beyond = a > v_max                               # (NaN after a divergence compares False)
    if not beyond.any():
        return []
    i = int(np.nanargmax(a))
    share = float(np.count_nonzero(beyond) / np.count_nonzero(np.isfinite(a)))
    return [Problem("warning", "actuator", f"the command peaks at |v| = {a[i]:.4g} V at t = {result.t[i]:.4g} s, "
                                           f"beyond the servo-valve input range ±{v_max:g} V (v_max, the book's "
                                           f"assumption; {100 * share:.2g} % of the samples are beyond it)",
                    float(a[i]))]


@single_threaded
def check(scheme: str, params: PaperParams = PAPER, options: SimOptions | None = None) -> Report:
    """Every problem of simulating ``scheme`` with ``params`` and ``options``, before simulating.

    Parameters
    ----------
    scheme : str
        A scheme of :data:`ehdob_core.schemes.SCHEMES` (ValueError otherwise).
    params : PaperParams
    options : SimOptions, optional
        Default :class:`~ehdob_core.options.SimOptions` ().

    Returns
    -------
    Report
        Its ``problems`` list every finding (see the module docstring);
        :meth:`Report.raise_errors` raises them.
    """
    schemes.check_scheme(scheme)
    if not isinstance(params, PaperParams):
        raise TypeError(f"params must be a PaperParams, got {type(params).__name__}")
    opts = SimOptions() if options is None else options
    if not isinstance(opts, SimOptions):
        raise TypeError(f"options must be a SimOptions, got {type(opts).__name__}")
    problems = _structure(scheme, params, opts, opts.step)
    robust, sg = _robustness(scheme, params, opts)
    problems += robust
    report = dict(scheme=scheme, params=params, options=opts, small_gain=sg, h=opts.step)
    if any(p.severity == "error" for p in problems):        # the loop itself is not worth testing
        return Report(problems=tuple(problems), **report)
    cause = lambda: _cause(scheme, params, opts, sg)     # noqa: E731  (only computed for a message)
    if opts.digital is None:
        found, report["h"], report["eigenvalues"] = _continuous_stability(scheme, params, opts, cause)
    else:
        found, report["spectral_radius"] = _sampled_stability(scheme, params, opts, cause)
    found += _memory(opts, report["h"]) + _actuator(scheme, params, opts)
    return Report(problems=tuple(problems + found), **report)
