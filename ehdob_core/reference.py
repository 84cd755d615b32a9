"""Reference trajectories y_d(t) with analytic derivatives up to the third.

The feed-forward ``f·ẋ_d`` of Eq. (10) needs ÿ_d and y_d⁽³⁾, so a reference
is a callable returning the stack ``[y_d, ẏ_d, ÿ_d, y_d⁽³⁾]`` (deg, deg/s, …).
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np

__all__ = ["SineReference", "FunctionReference", "as_reference"]


@dataclass(frozen=True)
class SineReference:
    """y_d = A sin(2π f t + φ) + offset (the paper's Sec. 4: A = 10°, f = 1 Hz)."""

    amplitude: float = 10.0
    frequency: float = 1.0
    phase: float = 0.0
    offset: float = 0.0

    def __post_init__(self):
        for name in ("amplitude", "frequency", "phase", "offset"):
            v = getattr(self, name)
            if not np.isfinite(v):
                raise ValueError(f"reference {name} must be finite, got {v!r}")
        if self.frequency <= 0:
            raise ValueError(f"reference frequency must be > 0 Hz, got {self.frequency!r}")

    def __call__(self, t) -> np.ndarray:
        """``[y_d, ẏ_d, ÿ_d, y_d⁽³⁾]`` at times ``t``, shape (4, len(t))."""
        t = np.asarray(t, float)
        w = 2 * np.pi * self.frequency
        ph = w * t + self.phase
        A = self.amplitude
        sn, cs = np.sin(ph), np.cos(ph)
        return np.array([A * sn + self.offset, A * w * cs, -A * w**2 * sn, -A * w**3 * cs])


@dataclass(frozen=True)
class FunctionReference:
    """A reference given by four callables (y_d and its first three derivatives)."""

    derivatives: tuple[Callable, Callable, Callable, Callable]

    def __post_init__(self):
        if len(self.derivatives) != 4 or not all(callable(f) for f in self.derivatives):
            raise ValueError("reference derivatives must be four callables (y_d, ẏ_d, ÿ_d, y_d⁽³⁾)")

    def __call__(self, t) -> np.ndarray:
        t = np.asarray(t, float)
        out = np.array([np.broadcast_to(np.asarray(f(t), float), t.shape) for f in self.derivatives])
        if not np.all(np.isfinite(out)):
            raise ValueError("reference produced non-finite values")
        return out


def as_reference(ref) -> Callable:
    """Accept a reference object, a 4-tuple of callables, or None (the paper's sine)."""
    if ref is None:
        return SineReference()
    if isinstance(ref, (SineReference, FunctionReference)):
        return ref
    if isinstance(ref, (tuple, list)):
        return FunctionReference(tuple(ref))
    if callable(ref):
        t = np.zeros(1)
        out = np.asarray(ref(t))
        if out.shape != (4, 1):
            raise ValueError("a reference callable must return [y_d, ẏ_d, ÿ_d, y_d⁽³⁾] with shape (4, len(t))")
        return ref
    raise ValueError(f"reference must be None, a SineReference, 4 callables or a callable; got {type(ref).__name__}")
