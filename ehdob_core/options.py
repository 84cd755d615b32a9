"""Validated simulator options: one frozen object per concern, defaults written once.

:class:`SimOptions` holds everything :func:`ehdob_core.simulate` accepts
besides the scheme and the paper's parameters; it nests
:class:`ControllerOptions` (PID derivative, state estimator:
:class:`MeasurementOptions`) and, for a digital controller,
:class:`DigitalOptions`.  Every object is frozen, validated on construction
like :class:`~ehdob_core.params.PaperParams` (``ValueError`` naming the option
and its rule; ``TypeError`` for a wrong type), hashable (a cache key) and built
from the flat keywords of ``simulate`` by :meth:`SimOptions.from_kwargs`:

    >>> from ehdob_core.options import SimOptions
    >>> SimOptions.from_kwargs(Ts=1e-4, switch="sat", phi=2.0).digital.Ts
    0.0001

Unknown keywords raise :class:`UnknownKeywordError` (a ``TypeError``, as
Python and python-control raise for unknown keywords) with a did-you-mean
suggestion: ``swtich`` → ``switch``.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field

import numpy as np

from .errors import UnknownKeywordError, check_keywords
from .gsmc import SWITCH_MODES
from .measurement import DEFAULT_OBSERVER_POLES, DEFAULT_OMEGA_F, MEASUREMENTS
from .pid import DERIVATIVE_MODES
from .plant import LOAD_MODELS
from .reference import as_reference

__all__ = ["UnknownKeywordError", "check_keywords", "real_number", "MeasurementOptions", "ControllerOptions",
           "DigitalOptions", "SimOptions", "DISCRETISATIONS", "DOB_DISCRETISATIONS", "DEFAULT_H",
           "DEFAULT_MAX_BYTES", "ROBUSTNESS", "OPTION_NAMES", "DEFAULTS", "DIGITAL_DEFAULTS"]

#: Default integration step, s (the convergence tests: halving it changes y by
#: far less than 1e-3 deg on the paper scenario).
DEFAULT_H = 1e-4
#: Controller discretisations of a digital controller (those of
#: :func:`control.sample_system` that give a causal controller); "tustin" is
#: the trapezoid rule, "euler" forward Euler.
DISCRETISATIONS = ("zoh", "foh", "tustin", "bilinear", "euler", "backward_diff")
#: How a digital controller's DOB is discretised: ``"held"`` — a discrete
#: block fed with the sampled position and the held command v_k actually
#: applied (the default); ``"emulation"`` — the continuous controller with
#: v = u − d̂ closed in continuous time, discretised as one block.
DOB_DISCRETISATIONS = ("held", "emulation")
#: What the simulator does with the *sufficient* robustness tests (the DOB's
#: small-gain test ‖QΔ‖∞ < 1): not evaluate them, report a failure as a
#: warning, or refuse the run.
ROBUSTNESS = ("ignore", "warn", "refuse")
#: Largest memory a run may allocate for its stored signals, bytes (200 MB);
#: see :attr:`SimOptions.max_bytes`.
DEFAULT_MAX_BYTES = 200_000_000


def real_number(name: str, value, rule: str, ok) -> float:
    """``value`` as a float if it is a finite real number satisfying ``ok``; else ValueError naming it."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise ValueError(f"{name} must be a real number with {rule}, got {value!r}")
    value = float(value)
    if not math.isfinite(value) or not ok(value):
        raise ValueError(f"{name} must be finite with {rule}, got {value!r}")
    return value


def _choice(name: str, value, choices) -> None:
    if value not in choices:
        raise ValueError(f"{name} must be one of {tuple(choices)}, got {value!r}")


def _setattr(obj, **values):
    for k, v in values.items():
        object.__setattr__(obj, k, v)


@dataclass(frozen=True)
class MeasurementOptions:
    """Where the controller's ẏ, ÿ come from (:mod:`ehdob_core.measurement`).

    Options of the estimator not chosen are reset to their defaults, so two
    objects describing the same estimator are equal (one cache entry).
    """

    measurement: str = "exact"                          #: "exact", "differentiator" or "observer"
    omega_f: float = DEFAULT_OMEGA_F                    #: differentiator bandwidth, rad/s
    observer_poles: tuple = DEFAULT_OBSERVER_POLES      #: observer eigenvalues, rad/s

    def __post_init__(self):
        _choice("measurement", self.measurement, MEASUREMENTS)
        omega_f = real_number("omega_f", self.omega_f, "omega_f > 0 (rad/s)", lambda x: x > 0)
        try:
            poles = np.atleast_1d(np.asarray(self.observer_poles, complex))
        except (TypeError, ValueError):
            raise ValueError(f"observer_poles must be 3 numbers, got {self.observer_poles!r}") from None
        if self.measurement == "observer" and (poles.shape != (3,) or not np.all(np.isfinite(poles))
                                               or np.any(poles.real >= 0)):
            raise ValueError(f"observer_poles must be 3 finite numbers in the open left half plane, "
                             f"got {self.observer_poles!r}")
        poles = tuple(complex(p) if p.imag else float(p.real) for p in poles)
        _setattr(self, omega_f=omega_f if self.measurement == "differentiator" else DEFAULT_OMEGA_F,
                 observer_poles=poles if self.measurement == "observer" else DEFAULT_OBSERVER_POLES)

    def kwargs(self) -> dict:
        """The keywords of :func:`ehdob_core.controller_system` for this estimator (only those in use)."""
        if self.measurement == "exact":
            return {}
        if self.measurement == "differentiator":
            return dict(measurement=self.measurement, omega_f=self.omega_f)
        return dict(measurement=self.measurement, observer_poles=self.observer_poles)


@dataclass(frozen=True)
class ControllerOptions:
    """How the outer controller is realised: the PID's derivative and the state estimator."""

    derivative: str = "velocity"        #: PID derivative source: "velocity" or "filtered"
    N: float = 1000.0                   #: derivative filter bandwidth, rad/s
    measurement: MeasurementOptions = field(default_factory=MeasurementOptions)

    def __post_init__(self):
        _choice("derivative", self.derivative, DERIVATIVE_MODES)
        _setattr(self, N=real_number("N", self.N, "N > 0 (derivative filter bandwidth, rad/s)", lambda x: x > 0))
        if not isinstance(self.measurement, MeasurementOptions):
            raise TypeError(f"measurement must be a MeasurementOptions, got {type(self.measurement).__name__}")


@dataclass(frozen=True)
class DigitalOptions:
    """A digital controller sampled at ``Ts`` (see :func:`ehdob_core.sampled.sampled_controller`)."""

    Ts: float                                   #: sample time, s
    discretisation: str = "zoh"                 #: one of DISCRETISATIONS
    sigma_discretisation: str | None = None     #: σ's own rule (default: discretisation)
    dob_discretisation: str = "held"            #: one of DOB_DISCRETISATIONS

    def __post_init__(self):
        _setattr(self, Ts=real_number("Ts", self.Ts, "Ts > 0 s (sample time)", lambda x: x > 0))
        _choice("discretisation", self.discretisation, DISCRETISATIONS)
        _choice("sigma_discretisation", self.sigma, DISCRETISATIONS)
        _choice("dob_discretisation", self.dob_discretisation, DOB_DISCRETISATIONS)

    @property
    def sigma(self) -> str:
        """The rule used for σ (``sigma_discretisation``, or ``discretisation`` if None)."""
        return self.discretisation if self.sigma_discretisation is None else self.sigma_discretisation


@dataclass(frozen=True)
class SimOptions:
    """Everything a simulation needs besides the scheme and the paper's parameters.

    See :func:`ehdob_core.simulate` for the meaning of every option; build
    from its flat keywords with :meth:`from_kwargs`.
    """

    t_final: float = 2.0
    switch: str = "sgn"
    phi: float | None = None
    load: str = "paper"
    reference: object = None
    h: float | None = None
    controller: ControllerOptions = field(default_factory=ControllerOptions)
    digital: DigitalOptions | None = None
    noise_std: float = 0.0
    quantization: float = 0.0
    seed: int = 0
    check_stability: bool = True
    allow_divergence: bool = False
    robustness: str = "ignore"
    output_step: float | None = None
    max_bytes: float = DEFAULT_MAX_BYTES

    def __post_init__(self):
        _setattr(self, t_final=real_number("t_final", self.t_final, "t_final > 0 s", lambda x: x > 0))
        _choice("switch", self.switch, SWITCH_MODES)
        if self.switch == "sat":
            _setattr(self, phi=real_number("phi", self.phi, "phi > 0 (boundary-layer width, needed for "
                                                            "switch='sat')", lambda x: x > 0))
        _choice("load", self.load, LOAD_MODELS)
        if self.h is not None:
            _setattr(self, h=real_number("h", self.h, "0 < h ≤ 1e-2 s (integration step)", lambda x: 0 < x <= 1e-2))
        for name in ("noise_std", "quantization"):
            _setattr(self, **{name: real_number(name, getattr(self, name), f"{name} ≥ 0 (deg)", lambda x: x >= 0)})
        if not isinstance(self.seed, (int, np.integer)) or isinstance(self.seed, bool):
            raise TypeError(f"seed must be an integer, got {self.seed!r}")
        _choice("robustness", self.robustness, ROBUSTNESS)
        if self.output_step is not None:
            _setattr(self, output_step=real_number("output_step", self.output_step, "output_step > 0 s (spacing "
                                                   "of the stored samples)", lambda x: x > 0))
        _setattr(self, max_bytes=real_number("max_bytes", self.max_bytes, "max_bytes > 0 (memory budget of "
                                             "the stored signals, bytes)", lambda x: x > 0))
        for name in ("check_stability", "allow_divergence"):
            if not isinstance(getattr(self, name), (bool, np.bool_)):
                raise TypeError(f"{name} must be True or False, got {getattr(self, name)!r}")
        if not isinstance(self.controller, ControllerOptions):
            raise TypeError(f"controller must be a ControllerOptions, got {type(self.controller).__name__}")
        if self.digital is not None and not isinstance(self.digital, DigitalOptions):
            raise TypeError(f"digital must be None or a DigitalOptions, got {type(self.digital).__name__}")
        if self.reference is not None:
            _setattr(self, reference=as_reference(self.reference))

    @property
    def Ts(self) -> float | None:
        """Sample time of the digital controller, s (None: continuous time)."""
        return None if self.digital is None else self.digital.Ts

    @property
    def step(self) -> float:
        """The integration step asked for, s (:data:`DEFAULT_H` unless ``h`` is given)."""
        return DEFAULT_H if self.h is None else self.h

    @classmethod
    def from_kwargs(cls, *, where: str = "SimOptions.from_kwargs()", **kw) -> "SimOptions":
        """Build from the flat keywords of :func:`ehdob_core.simulate` (unknown ones: TypeError)."""
        check_keywords(where, kw, OPTION_NAMES, "option")
        meas = {k: kw.pop(k) for k in _MEASUREMENT_NAMES if k in kw}
        ctrl = {k: kw.pop(k) for k in _CONTROLLER_NAMES if k in kw}
        dig = {k: kw.pop(k) for k in _DIGITAL_NAMES if k in kw}
        Ts = dig.pop("Ts", None)
        digital = None if Ts is None else DigitalOptions(Ts, **dig)
        return cls(controller=ControllerOptions(measurement=MeasurementOptions(**meas), **ctrl), digital=digital, **kw)

    def to_kwargs(self) -> dict:
        """The flat keywords of :func:`ehdob_core.simulate` that rebuild this object (all of them)."""
        out = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.name not in ("controller", "digital")}
        c = self.controller
        out.update(derivative=c.derivative, N=c.N, measurement=c.measurement.measurement,
                   omega_f=c.measurement.omega_f, observer_poles=c.measurement.observer_poles)
        out.update(Ts=self.Ts, **(DIGITAL_DEFAULTS if self.digital is None else
                                  {k: getattr(self.digital, k) for k in DIGITAL_DEFAULTS}))
        return out

    def replace(self, **kw) -> "SimOptions":
        """A copy with some flat keywords of :func:`ehdob_core.simulate` changed."""
        check_keywords("SimOptions.replace()", kw, OPTION_NAMES, "option")
        return SimOptions.from_kwargs(**{**self.to_kwargs(), **kw})


#: The defaults of every option (the one place they are written is the dataclasses above).
DEFAULTS = SimOptions()
#: Defaults of the digital options other than ``Ts``.
DIGITAL_DEFAULTS = {f.name: f.default for f in dataclasses.fields(DigitalOptions) if f.name != "Ts"}
_MEASUREMENT_NAMES = tuple(f.name for f in dataclasses.fields(MeasurementOptions))
_CONTROLLER_NAMES = ("derivative", "N")
_DIGITAL_NAMES = ("Ts",) + tuple(f.name for f in dataclasses.fields(DigitalOptions) if f.name != "Ts")
#: Every flat option name of :func:`ehdob_core.simulate` (besides ``scheme``, ``params`` and the parameter overrides).
OPTION_NAMES: tuple[str, ...] = (tuple(f.name for f in dataclasses.fields(SimOptions)
                                       if f.name not in ("controller", "digital"))
                                 + _CONTROLLER_NAMES + _MEASUREMENT_NAMES + _DIGITAL_NAMES)
