"""The result of a simulation: :class:`SimResult`, and :class:`SimulationDiverged`."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .params import PaperParams

__all__ = ["SimResult", "SimulationDiverged", "SIGNALS", "windowed_rms"]

#: The stored signals of a run (arrays of the same length as ``t``; ``d_hat``, ``s``, ``w`` may be None).
SIGNALS = ("t", "yd", "y", "ydot", "yddot", "u", "v", "d", "d_hat", "s", "w")


def windowed_rms(t, x, t0=None, t1=None) -> float:
    """RMS of the samples ``x`` at times ``t`` over [t0, t1] (time-weighted: trapezoid / span)."""
    t, x = np.asarray(t, float), np.asarray(x)
    t0 = t[0] if t0 is None else t0
    t1 = t[-1] if t1 is None else t1
    m = (t >= t0 - 1e-12) & (t <= t1 + 1e-12)
    x, t = x[m], t[m]
    if t.size < 2:
        return float(abs(x[0])) if x.size else float("nan")
    return float(np.sqrt(np.trapezoid(x**2, t) / (t[-1] - t[0])))


class SimulationDiverged(RuntimeError):
    """The closed loop blew up during a simulation; the message says the likely cause."""


@dataclass
class SimResult:
    """A simulated run; angles in degrees, time in seconds, controller signals in V.

    ``d_hat`` is None without a DOB and ``s`` None without a GSMC.  ``w`` is
    the value used for sgn(s) (±1, sat(s/φ) or the equivalent control).  The
    arrays are read-only (a run may be shared by several callers).
    ``problems`` are the :class:`ehdob_core.checks.Problem` warnings of the
    run (e.g. a command beyond the actuator's range) and ``report`` the
    :class:`ehdob_core.checks.Report` of the checks made before simulating;
    ``h`` is the integration step and ``output_step`` the spacing of the
    stored samples (s).
    """

    scheme: str
    t: np.ndarray
    yd: np.ndarray
    y: np.ndarray
    ydot: np.ndarray
    yddot: np.ndarray
    u: np.ndarray
    v: np.ndarray
    d: np.ndarray
    d_hat: np.ndarray | None
    s: np.ndarray | None
    w: np.ndarray | None
    params: PaperParams
    options: dict = field(default_factory=dict)
    method: str = ""
    h: float = 0.0
    Ts: float | None = None
    problems: tuple = ()
    output_step: float | None = None
    report: object = field(default=None, repr=False, compare=False)

    def __post_init__(self):
        for name in SIGNALS:
            arr = getattr(self, name)
            if arr is not None:
                arr = np.asarray(arr)
                arr.flags.writeable = False
                setattr(self, name, arr)
        if self.output_step is None:
            self.output_step = self.h

    @property
    def e(self) -> np.ndarray:
        """Tracking error y_d − y, deg."""
        return self.yd - self.y

    def window_mask(self, t0=None, t1=None) -> np.ndarray:
        """Boolean mask of the stored samples in [t0, t1] (default the whole run); ValueError if empty."""
        t0 = self.t[0] if t0 is None else t0
        t1 = self.t[-1] if t1 is None else t1
        if not (np.isfinite(t0) and np.isfinite(t1)) or t1 < t0:
            raise ValueError(f"window must satisfy t0 ≤ t1 (finite), got t0={t0!r}, t1={t1!r}")
        if t0 < self.t[0] - 1e-12 or t1 > self.t[-1] + 1e-9:
            raise ValueError(f"window [{t0}, {t1}] is outside the simulated span [{self.t[0]}, {self.t[-1]:.6g}]")
        m = (self.t >= t0 - 1e-12) & (self.t <= t1 + 1e-12)
        if not np.any(m):
            raise ValueError(f"window [{t0}, {t1}] contains no sample (step {self.output_step:g} s)")
        return m

    _window = window_mask      # the name of earlier versions

    def rms(self, t0=None, t1=None, signal: str = "e") -> float:
        """RMS of a signal (default the tracking error) over [t0, t1] (time-weighted, trapezoid)."""
        m = self.window_mask(t0, t1)
        return windowed_rms(self.t[m], getattr(self, signal)[m])

    def max_abs(self, t0=None, t1=None, signal: str = "e") -> float:
        """max |signal| over [t0, t1] (default the tracking error)."""
        return float(np.max(np.abs(getattr(self, signal)[self.window_mask(t0, t1)])))

    def total_variation(self, t0=None, t1=None, signal: str = "v") -> float:
        """Σ|Δ signal| over [t0, t1]: a chattering measure (V)."""
        return float(np.sum(np.abs(np.diff(getattr(self, signal)[self.window_mask(t0, t1)]))))

    def switching_rate(self, t0=None, t1=None) -> float:
        """Sign changes of the switch value w per second over [t0, t1] (0 without a GSMC)."""
        if self.w is None:
            return 0.0
        m = self.window_mask(t0, t1)
        sg = np.sign(self.w[m])
        sg = sg[sg != 0]
        span = self.t[m][-1] - self.t[m][0]
        return float(np.count_nonzero(np.diff(sg)) / span) if span > 0 else 0.0
