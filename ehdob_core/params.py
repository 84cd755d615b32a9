"""The paper's parameters: one source of truth.

Every number of Zheng's Section 4 lives here exactly once, as a field of the
frozen dataclass :class:`PaperParams`, together with its unit, the equation or
section it comes from and a one-line meaning (the field's ``metadata``).  The
book's notation page, the notebooks, the simulator and the tests all read
these fields; nothing else types a paper number.

Variants are made by the paper's symbol names::

    >>> from ehdob_core.params import PAPER
    >>> PAPER.replace(tau=0.03, q=1.0).tau
    0.03

Construction validates every field and raises :class:`ValueError` naming the
field and the rule it breaks.

Units (the book's choice, see :data:`CONVENTIONS`): angles in degrees, time in
seconds, the controller output ``u``/``v`` in the plant's input unit (the
paper never names it; call it "V").  The load coefficients ``J``, ``K_d``,
``K_p`` are per radian, as the paper's units (N·s²/rad, N·s/rad, N/rad) say.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .errors import check_keywords

__all__ = ["PaperParams", "PAPER", "CONVENTIONS", "parameter_table", "SYMBOLS"]


def _p(value, unit: str, source: str, meaning: str, group: str):
    """A dataclass field carrying the paper metadata of one parameter."""
    return field(default=value, metadata=dict(unit=unit, source=source, meaning=meaning, group=group))


@dataclass(frozen=True)
class PaperParams:
    """All parameters of the paper's simulation (Sec. 4), by the paper's symbols.

    Groups: actual plant (Eq. (1)), nominal model (Eq. (6)), load torques
    (Eq. (2)), disturbance observer (Eq. (7)), PID, GSMC (Eqs. (9)-(10)),
    the simulation scenario and the actuator (``v_max``, the book's
    assumption: the simulator never clips the command, it reports a command
    beyond ±v_max, see :func:`ehdob_core.checks.check`).  See :func:`parameter_table` for units and
    sources of every field.

    Notes
    -----
    ``K_p`` (position-torque coefficient, Eq. (2)) and ``k_p`` (PID
    proportional gain) are different parameters; so are ``K_d`` and ``k_d``.
    The paper uses both spellings and so do we.
    """

    # --- actual plant, Eq. (1), values Sec. 4
    K_a: float = _p(18.5, "deg/(s·V)", "Eq. (1), Sec. 4", "amplification (velocity) gain of the actual plant", "plant")
    omega_h: float = _p(95.0, "rad/s", "Eq. (1), Sec. 4", "hydraulic natural frequency of the actual plant", "plant")
    xi_h: float = _p(0.35, "1", "Eq. (1), Sec. 4", "hydraulic damping ratio of the actual plant", "plant")
    # --- nominal model, Eq. (6), values Sec. 4
    K_an: float = _p(18.0, "deg/(s·V)", "Eq. (6), Sec. 4", "nominal amplification gain", "nominal")
    omega_hn: float = _p(100.0, "rad/s", "Eq. (6), Sec. 4", "nominal hydraulic natural frequency (the paper's ω_hm in Eqs. (8), (10))", "nominal")
    xi_hn: float = _p(0.30, "1", "Eq. (6), Sec. 4", "nominal hydraulic damping ratio (the paper's ξ_hm in Eqs. (8), (10))", "nominal")
    # --- load torques, Eq. (2), values Sec. 4 (paper writes N where N·m is meant)
    J: float = _p(0.0001, "N·m·s²/rad", "Eq. (2), Sec. 4", "inertia-torque coefficient, T_J = J·ÿ", "load")
    M_f0: float = _p(3.0, "N·m", "Eq. (2), Sec. 4", "Coulomb friction torque, T_f = M_f0·sgn(ẏ)", "load")
    K_d: float = _p(0.0020, "N·m·s/rad", "Eq. (2), Sec. 4", "damping-torque coefficient, T_d = K_d·ẏ", "load")
    K_p: float = _p(0.010, "N·m/rad", "Eq. (2), Sec. 4", "position-torque coefficient, T_p = K_p·y", "load")
    K_t: float = _p(1.0, "N·m/V", "book choice (paper silent)", "torque per unit plant input: d = −T_L/K_t", "load")
    # --- disturbance observer, Eq. (7)
    tau: float = _p(0.015, "s", "Eq. (7), Sec. 4", "Q-filter time constant (paper writes s/rad)", "dob")
    # --- PID, Sec. 4
    k_p: float = _p(3.0, "V/deg", "Sec. 4", "PID proportional gain", "pid")
    k_i: float = _p(0.01, "V/(deg·s)", "Sec. 4", "PID integral gain", "pid")
    k_d: float = _p(0.2, "V·s/deg", "Sec. 4", "PID derivative gain", "pid")
    # --- GSMC, Eqs. (9)-(10), Sec. 4
    c: tuple = _p((2.0, 1.0, 1.0), "(1, s, s²)", "Eq. (9), Sec. 4", "switching-function weights c (Sec. 4 gives three; Eq. (9) prints two)", "gsmc")
    k: tuple = _p((0.3162, 0.2207, 0.0997), "(V/deg, V·s/deg, V·s²/deg)", "Eq. (10), Sec. 4", "state-feedback gain k", "gsmc")
    q: float = _p(0.5, "V", "Eq. (10), Sec. 4", "switching gain, Theorem 1 needs q > |d̃|", "gsmc")
    # --- scenario, Sec. 4
    amplitude: float = _p(10.0, "deg", "Sec. 4", "amplitude of the sine reference y_d", "scenario")
    frequency: float = _p(1.0, "Hz", "Sec. 4", "frequency of the sine reference y_d", "scenario")
    x0: tuple = _p((0.5, 0.0, 0.0), "(deg, deg/s, deg/s²)", "Sec. 4", "initial plant state [y, ẏ, ÿ]", "scenario")
    # --- actuator (the paper gives none)
    v_max: float = _p(10.0, "V", "book assumption (paper silent)",
                      "servo-valve input range ±v_max: ±10 V is the command range of servo valves with on-board "
                      "electronics (full spool opening at ±10 V); K_a·v_max = 185 deg/s is three times the "
                      "reference's peak speed", "actuator")

    # ------------------------------------------------------------------
    def __post_init__(self):
        for f in dataclasses.fields(self):
            val = getattr(self, f.name)
            if f.name in _VECTORS:
                val = _as_vector(f.name, val)
                object.__setattr__(self, f.name, val)
            else:
                if isinstance(val, bool) or not isinstance(val, (int, float, np.integer, np.floating)):
                    raise TypeError(f"{f.name} must be a real number, got {type(val).__name__} {val!r}")
                val = float(val)
                if not math.isfinite(val):
                    raise ValueError(f"{f.name} must be finite, got {val}")
                object.__setattr__(self, f.name, val)
        for name, rule, ok in _RULES:
            if not ok(getattr(self, name)):
                raise ValueError(f"{name} must satisfy {rule}, got {getattr(self, name)!r}")
        cb = self.c[2] * self.K_an * self.omega_hn**2
        if not cb > 0:
            raise ValueError(
                f"c must give c·b_n > 0 (Theorem 1 divides by it; b_n = [0, 0, K_an·ω_hn²]), "
                f"got c = {self.c}, c·b_n = {cb:g}: make c[2] positive"
            )

    def replace(self, **overrides: Any) -> "PaperParams":
        """Return a copy with fields overridden by the paper's symbol names.

        Raises
        ------
        TypeError
            If a name is not a parameter (:class:`~ehdob_core.errors.UnknownKeywordError`,
            also a ValueError; the message suggests the closest names and lists
            the valid ones).
        ValueError
            If a value breaks a rule.
        """
        check_keywords("PaperParams.replace()", overrides, SYMBOLS, "parameter name")
        return dataclasses.replace(self, **overrides)

    def as_dict(self) -> dict:
        """Field name → value (vectors as tuples)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

    # Convenience views -------------------------------------------------
    @property
    def plant(self) -> tuple[float, float, float]:
        """(K_a, ω_h, ξ_h) of the actual plant, Eq. (1)."""
        return (self.K_a, self.omega_h, self.xi_h)

    @property
    def nominal(self) -> tuple[float, float, float]:
        """(K_an, ω_hn, ξ_hn) of the nominal model, Eq. (6)."""
        return (self.K_an, self.omega_hn, self.xi_hn)

    def nominal_as_actual(self) -> "PaperParams":
        """A copy whose actual plant equals the nominal model (G_p = G_n)."""
        return self.replace(K_a=self.K_an, omega_h=self.omega_hn, xi_h=self.xi_hn)


_VECTORS = {"c": 3, "k": 3, "x0": 3}


def _as_vector(name: str, val) -> tuple:
    try:
        arr = np.asarray(val, dtype=float)
    except (TypeError, ValueError):
        raise TypeError(f"{name} must be a sequence of {_VECTORS[name]} real numbers, got {val!r}") from None
    if arr.shape != (_VECTORS[name],):
        raise ValueError(f"{name} must have length {_VECTORS[name]}, got shape {arr.shape} ({val!r})")
    if not np.all(np.isfinite(arr)):
        raise ValueError(f"{name} must be finite, got {val!r}")
    return tuple(float(x) for x in arr)


_pos = (lambda x: x > 0)
_nonneg = (lambda x: x >= 0)
_RULES = [
    ("K_a", "K_a > 0", _pos), ("omega_h", "ω_h > 0", _pos), ("xi_h", "ξ_h ≥ 0", _nonneg),
    ("K_an", "K_an > 0", _pos), ("omega_hn", "ω_hn > 0", _pos), ("xi_hn", "ξ_hn ≥ 0", _nonneg),
    ("J", "J ≥ 0", _nonneg), ("M_f0", "M_f0 ≥ 0", _nonneg), ("K_d", "K_d ≥ 0", _nonneg),
    ("K_p", "K_p ≥ 0", _nonneg), ("K_t", "K_t > 0", _pos),
    ("tau", "τ > 0", _pos),
    ("k_p", "k_p ≥ 0", _nonneg), ("k_i", "k_i ≥ 0", _nonneg), ("k_d", "k_d ≥ 0", _nonneg),
    ("q", "q ≥ 0", _nonneg),
    ("amplitude", "amplitude ≥ 0", _nonneg), ("frequency", "frequency > 0", _pos),
    ("v_max", "v_max > 0", _pos),
]

SYMBOLS: tuple[str, ...] = tuple(f.name for f in dataclasses.fields(PaperParams))

#: The parameters of the paper's Sec. 4, validated.
PAPER = PaperParams()

#: Modelling choices the paper leaves open, with the book's defaults.
CONVENTIONS = {
    "angle unit in the simulation": "degrees (Sec. 4 states the scenario in deg)",
    "load placement": ("equivalent input disturbance d = −T_L/K_t added to the plant input (Eqs. (3)-(5), (8)); "
                       "the valve-cylinder physics gives d = −(1 + s/(2ξ_hω_h))·T_L/K_t, whose lead the book drops"),
    "load sign": "opposes motion: T_L = J·ÿ + M_f0·sgn(ẏ) + K_d·ẏ + K_p·y",
    "angles inside T_L": "radians (J, K_d, K_p are per rad), so T_L uses y·π/180",
    "ω_hm, ξ_hm in Eqs. (8), (10)": "the nominal ω_hn, ξ_hn",
    "c": "three weights (Sec. 4), c·b_n = c₃·K_an·ω_hn² > 0",
    "actuator range": ("±v_max = ±10 V, the command range of servo valves with on-board electronics; the paper "
                       "gives none. Never clipped: a command beyond it is reported as a warning"),
}


def parameter_table(params: PaperParams = PAPER) -> list[dict]:
    """Rows ``{symbol, value, unit, source, meaning, group}`` for every parameter.

    This is what the book's notation page renders, so the page is generated
    from this module and never typed twice.
    """
    rows = []
    for f in dataclasses.fields(params):
        rows.append(dict(symbol=f.name, value=getattr(params, f.name), **f.metadata))
    return rows
