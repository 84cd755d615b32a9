"""The PID controller of Sec. 4: u = k_p e + k_i ∫e + k_d ė, e = y_d − y.

By default the derivative is taken from the measured velocity, ė = ẏ_d − ẏ
(the plant state ẏ is available, and no noise is differentiated).  With
``derivative="filtered"`` the derivative is k_d·N s/(s + N) applied to e
instead (a proper, realisable differentiator with bandwidth N rad/s).
"""
from __future__ import annotations

import numpy as np
import control as ct

from .params import PAPER, PaperParams
from .gsmc import CONTROLLER_INPUTS

__all__ = ["DERIVATIVE_MODES", "pid_ss"]

DERIVATIVE_MODES = ("velocity", "filtered")


def pid_ss(params: PaperParams = PAPER, derivative: str = "velocity", N: float = 1000.0) -> ct.StateSpace:
    """PID as named state space with inputs :data:`ehdob_core.gsmc.CONTROLLER_INPUTS`, output ``u``.

    Parameters
    ----------
    derivative : {"velocity", "filtered"}
        Source of ė (see the module docstring).
    N : float
        Derivative filter bandwidth, rad/s (``derivative="filtered"`` only).
    """
    kp, ki, kd = params.k_p, params.k_i, params.k_d
    e_row = np.zeros(9)
    e_row[0], e_row[3] = -1.0, 1.0            # e = yd − y
    if derivative == "velocity":
        edot = np.zeros(9)
        edot[1], edot[4] = -1.0, 1.0          # ė = ẏ_d − ẏ
        A = np.zeros((1, 1))
        B = e_row.reshape(1, 9)
        C = np.array([[ki]])
        D = (kp * e_row + kd * edot).reshape(1, 9)
        states = ["int_e"]
    elif derivative == "filtered":
        if not np.isfinite(N) or N <= 0:
            raise ValueError(f"N (derivative filter bandwidth, rad/s) must be finite and > 0, got {N!r}")
        # kd·N s/(s+N) = kd·(N − N²/(s+N)):  ẋ₂ = −N x₂ + e,  term = kd(N e − N² x₂)
        A = np.array([[0.0, 0.0], [0.0, -N]])
        B = np.vstack([e_row, e_row])
        C = np.array([[ki, -kd * N**2]])
        D = ((kp + kd * N) * e_row).reshape(1, 9)
        states = ["int_e", "filt"]
    else:
        raise ValueError(f"derivative must be one of {DERIVATIVE_MODES}, got {derivative!r}")
    return ct.ss(A, B, C, D, inputs=CONTROLLER_INPUTS, outputs=["u"], states=states, name="pid")
