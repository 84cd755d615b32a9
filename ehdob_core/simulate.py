"""Closed-loop simulation of PID, PID+DOB, GSMC and DOB+GSMC (Sec. 4): options in, result out.

Method
------
Between switching instants the whole closed loop — plant (Eq. (1)) with the
linear load torques (Eq. (2)), DOB (Eqs. (3)-(7)), GSMC (Eqs. (9)-(10)) or
PID, and an optional state estimator (:mod:`ehdob_core.measurement`) — is
linear time-invariant, driven by the reference, by the switch value ``w``
(sgn(s), sat(s/φ) or the equivalent control), by the Coulomb sign sgn(ẏ) and
by the position-measurement error ``n`` (:mod:`ehdob_core.model`).  The loop
is discretised *exactly* on a fixed step ``h`` with the matrix exponential
(:mod:`ehdob_core.discretise`): the reference enters with a first-order hold
(error O(h²)), ``w`` and ``n`` are held over each step, and a friction
reversal inside a step is located (cubic Hermite root of ẏ) and the Coulomb
term switched there.  Inside a boundary layer the loop w = s/φ is linear and
has its own exact matrices.  A small compiled loop (numba,
:mod:`ehdob_core.kernels`) does the 8-12-state recursion and the sign
decisions, so a 2-s run takes a few milliseconds.  The default step
(:data:`DEFAULT_H`) comes from a convergence study and a cross-check against
``scipy.integrate.solve_ivp`` (tests); the method and step are recorded in
:attr:`SimResult.method` and :attr:`SimResult.h`.

Digital controllers (``Ts=...``, :mod:`ehdob_core.sampled`) are discretised at
``Ts`` by :func:`control.sample_system` (zero-order hold by default); their
output is held between samples while the plant is propagated exactly on
``h = Ts/M``.  A digital DOB is a discrete block fed with the sampled position
and the held command v_k the plant receives (``dob_discretisation="held"``);
``"emulation"`` discretises the continuous DOB loop instead.

``switch="eq"`` realises ideal sliding: on each step the switch value is the
one that puts s back on zero at the end of the step (clipped to [−1, 1]), i.e.
the equivalent control of Eq. (17), which is what "no obvious chattering"
can only mean for a continuous-time sgn.

:func:`simulate` validates its keywords into a
:class:`~ehdob_core.options.SimOptions`, runs the one check path
(:func:`ehdob_core.checks.check`) and hands the checked report to one of the
two engines (:mod:`ehdob_core.engines`); :func:`run` does the same from an
options object.  This module also gathers the simulator's public names.
"""
from __future__ import annotations

from . import schemes
from .blas import single_blas_thread, single_threaded
from .checks import SimulationRefused, check
from .engines import run_continuous, run_sampled
from .model import (closed_loop_interconnect, closed_loop_poles, closed_loop_system, controller_options,
                    controller_system, initial_state)
from .options import (DEFAULT_H, DEFAULTS, DIGITAL_DEFAULTS, DISCRETISATIONS, DOB_DISCRETISATIONS, OPTION_NAMES,
                      SimOptions, check_keywords)
from .params import PAPER, SYMBOLS, PaperParams
from .results import SimResult, SimulationDiverged
from .sampled import critical_sample_time, sampled_controller, sampled_poles, sampled_spectral_radius

__all__ = ["SCHEMES", "SimulationDiverged", "SimulationRefused", "SimResult", "simulate", "run",
           "closed_loop_system", "closed_loop_interconnect", "closed_loop_poles", "controller_system",
           "sampled_controller", "sampled_poles", "sampled_spectral_radius", "single_blas_thread",
           "DISCRETISATIONS", "DOB_DISCRETISATIONS", "critical_sample_time", "DEFAULT_H"]

SCHEMES = schemes.SCHEMES
_C, _M = DEFAULTS.controller, DEFAULTS.controller.measurement


@single_threaded
def run(scheme: str, params: PaperParams = PAPER, options: SimOptions | None = None, **overrides) -> SimResult:
    """Simulate ``scheme`` with a :class:`~ehdob_core.options.SimOptions` (see :func:`simulate`).

    ``**overrides`` replace fields of ``params`` by the paper's symbols.
    """
    schemes.check_scheme(scheme)
    if not isinstance(params, PaperParams):
        raise TypeError(f"params must be a PaperParams, got {type(params).__name__}")
    check_keywords("simulate()", overrides, SYMBOLS, "parameter name (or option)", suggest=SYMBOLS + OPTION_NAMES)
    params = params.replace(**overrides) if overrides else params
    report = check(scheme, params, SimOptions() if options is None else options)
    report.raise_errors()
    return (run_continuous if report.options.digital is None else run_sampled)(report)


def simulate(scheme: str, t_final: float = DEFAULTS.t_final, *, Ts: float | None = None,
             switch: str = DEFAULTS.switch, phi: float | None = DEFAULTS.phi, load: str = DEFAULTS.load,
             reference=DEFAULTS.reference, derivative: str = _C.derivative, N: float = _C.N,
             h: float | None = DEFAULTS.h, measurement: str = _M.measurement, omega_f: float = _M.omega_f,
             observer_poles=_M.observer_poles, noise_std: float = DEFAULTS.noise_std,
             quantization: float = DEFAULTS.quantization, seed: int = DEFAULTS.seed,
             discretisation: str = DIGITAL_DEFAULTS["discretisation"],
             sigma_discretisation: str | None = DIGITAL_DEFAULTS["sigma_discretisation"],
             dob_discretisation: str = DIGITAL_DEFAULTS["dob_discretisation"],
             check_stability: bool = DEFAULTS.check_stability, allow_divergence: bool = DEFAULTS.allow_divergence,
             robustness: str = DEFAULTS.robustness, output_step: float | None = DEFAULTS.output_step,
             max_bytes: float = DEFAULTS.max_bytes, params: PaperParams = PAPER, **overrides) -> SimResult:
    """Simulate one control scheme on the paper's scenario (or a variant).

    Parameters
    ----------
    scheme : {"pid", "pid+dob", "gsmc", "dob+gsmc"}
        ``"gsmc"`` has no DOB (it isolates what the DOB adds); ``"dob+gsmc"``
        is the paper's proposal, v = u − d̂ (Eq. (19)).
    t_final : float
        Simulated time, s.
    Ts : float, optional
        Sample time of a digital controller (ZOH); None = continuous time.
    switch : {"sgn", "sat", "eq"}
        Realisation of sgn(s) in Eq. (10): relay, boundary layer sat(s/φ), or
        the equivalent control of ideal sliding (continuous time only).
    phi : float, optional
        Boundary-layer width (``switch="sat"``), in the unit of s.
    load : {"paper", "none", "friction", "linear", "reversed"}
        Which torques of Eq. (2) act (see :data:`ehdob_core.plant.LOAD_MODELS`).
    reference : optional
        None (the paper's sine with ``amplitude``/``frequency``), a
        :class:`~ehdob_core.reference.SineReference`, or four callables.
    derivative : {"velocity", "filtered"}
        PID derivative source: the measured velocity, or k_d·N s/(s + N)
        applied to the error.
    N : float
        Bandwidth of the filtered derivative, rad/s.
    h : float, optional
        Integration step, s (default :data:`DEFAULT_H`; with ``Ts`` it is
        rounded down so that Ts/h is an integer).
    measurement : {"exact", "differentiator", "observer"}
        Where the controller's ẏ, ÿ come from (:mod:`ehdob_core.measurement`):
        the plant state (the paper), a state-variable filter, or a
        Luenberger observer.
    omega_f : float
        Bandwidth of the state-variable filter, rad/s (``measurement="differentiator"``).
    observer_poles : sequence of 3
        Eigenvalues of the observer, rad/s (``measurement="observer"``).
    noise_std : float
        Standard deviation of white noise on the measured position, deg: one
        draw per integration step (continuous) or per sample (``Ts``), held
        over it — so the noise has no power above π/h (or π/Ts), and an
        estimator with bandwidth near 1/h sees a band-limited noise.
    quantization : float
        Position-encoder resolution, deg (0 = none).
    seed : int
        Seed of the noise generator (runs are reproducible).
    discretisation : str
        With ``Ts``: how the controller is discretised, one of
        :data:`DISCRETISATIONS` (see :func:`sampled_controller`); default the
        zero-order hold.
    sigma_discretisation : str, optional
        With ``Ts``: the rule for the switching function's integral σ alone
        (default: ``discretisation``).
    dob_discretisation : {"held", "emulation"}
        With ``Ts`` and a DOB: ``"held"`` (default) computes d̂ from the
        sampled position and the held command v_k actually applied;
        ``"emulation"`` discretises the continuous DOB loop instead (see
        :func:`sampled_controller`).
    check_stability : bool
        Refuse (ValueError) a loop that is unstable with the switching terms
        frozen (continuous eigenvalues, or the sampled spectral radius with
        ``Ts``).  ``False`` runs it anyway — to watch it blow up.
    allow_divergence : bool
        When |y| exceeds the blow-up limit: False raises
        :class:`SimulationDiverged`; True returns the run cut there (NaN
        afterwards) with ``options["diverged_at"]`` the time, s.
    robustness : {"ignore", "warn", "refuse"}
        The DOB's small-gain test ‖QΔ‖∞ < 1, a *sufficient* condition of
        robust stability (:func:`ehdob_core.dob.small_gain_margin`): not
        evaluated (default), a failure reported in ``result.problems``, or a
        failure refused (``SimulationRefused``, a ValueError).
    output_step : float, optional
        Spacing of the stored samples, s, rounded to a multiple of the
        integration step (None: every step).  The run is computed on ``h`` all
        the same; only every n-th sample is kept, so a 100-s run needs little
        memory.  The metrics (RMS, total variation, switching rate) are those
        of the stored samples.
    max_bytes : float
        Memory budget of the stored signals, bytes (default
        :data:`ehdob_core.options.DEFAULT_MAX_BYTES`, 200 MB, about 1.5 million
        stored samples): a run that would need more is refused before anything
        is allocated, with its size and how to reduce it.
    params : PaperParams
        Base parameters; ``**overrides`` replace any of them by the paper's
        symbol (``tau``, ``q``, ``k``, ``K_a``, ``x0``, ...).

    Returns
    -------
    SimResult
        With ``report`` the :class:`~ehdob_core.checks.Report` of the checks
        made before simulating and ``problems`` its warnings.

    Raises
    ------
    ValueError
        Unknown scheme, bad option or parameter value, or a setting
        :func:`ehdob_core.checks.check` refuses
        (:class:`~ehdob_core.checks.SimulationRefused`: e.g. a loop that is
        unstable before simulating, ``Ts`` too long for the gains).
    TypeError
        An unknown keyword (with the closest valid names), or ``params`` not
        a :class:`~ehdob_core.params.PaperParams`.
    SimulationDiverged
        If the response blows up during the run.
    """
    if not isinstance(params, PaperParams):
        raise TypeError(f"params must be a PaperParams, got {type(params).__name__}")
    # every keyword but scheme, params and the overrides is an option (defaults: ehdob_core.options.DEFAULTS)
    options = {name: value for name, value in locals().items() if name in OPTION_NAMES}
    return run(scheme, params, SimOptions.from_kwargs(where="simulate()", **options), **overrides)


def _initial_state(scheme, params, x0, derivative, N, ref0, **measurement):
    """The loop's initial state (:func:`ehdob_core.model.initial_state`) by the keywords of earlier versions."""
    return initial_state(scheme, params, x0, controller_options(derivative, N, **measurement), ref0)
