"""How the controller learns the state x = [y, ẏ, ÿ] that Eqs. (9)-(10) need.

The paper assumes the whole state is measured.  A real servo measures the
position y only (a potentiometer or an encoder, often quantised and noisy);
ẏ and ÿ must then be reconstructed.  Three options, all LTI blocks whose
outputs are named like the controller's inputs (``y, ydot, yddot``) so that
the simulator can put them in front of any controller:

``"exact"``
    the plant state itself (the paper's assumption; noise, if any, only on y);
``"differentiator"``
    a state-variable filter: [ŷ, ŷ', ŷ''] = [1, s, s²]·F(s)·y_m with the
    binomial low-pass F(s) = ω_f³/(s + ω_f)³ — proper, no numerical
    differentiation, bandwidth ω_f;
``"observer"``
    a Luenberger observer of the nominal model (A_n, b_n) of Eq. (8), driven
    by the measured position and the control signal, with poles placed by
    :func:`control.place`.
"""
from __future__ import annotations

import numpy as np
import control as ct

from .params import PAPER, PaperParams
from .gsmc import nominal_state_matrices

__all__ = ["MEASUREMENTS", "DEFAULT_OMEGA_F", "DEFAULT_OBSERVER_POLES", "differentiator_ss", "observer_ss"]

MEASUREMENTS = ("exact", "differentiator", "observer")

#: Default state-variable-filter bandwidth, rad/s (5× the nominal ω_hn).
DEFAULT_OMEGA_F = 500.0
#: Default observer poles, rad/s (about 3-4× the nominal ω_hn).
DEFAULT_OBSERVER_POLES = (-300.0, -350.0, -400.0)


def differentiator_ss(omega_f: float = DEFAULT_OMEGA_F) -> ct.StateSpace:
    """State-variable filter with input ``y_meas`` and outputs ``y, ydot, yddot`` (estimates).

    The filter F = ω_f³/(s + ω_f)³ is realised in companion form, whose states
    are exactly the filtered position and its first two derivatives (that is
    why this realisation is written out rather than taken from ``tf2ss``).
    """
    if not np.isfinite(omega_f) or omega_f <= 0:
        raise ValueError(f"omega_f (differentiator bandwidth, rad/s) must be finite and > 0, got {omega_f!r}")
    w = float(omega_f)
    A = np.array([[0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [-w**3, -3 * w**2, -3 * w]])
    B = np.array([[0.0], [0.0], [w**3]])
    return ct.ss(A, B, np.eye(3), np.zeros((3, 1)), inputs=["y_meas"], outputs=["y", "ydot", "yddot"],
                 states=["f0", "f1", "f2"], name="differentiator")


def observer_ss(params: PaperParams = PAPER, poles=DEFAULT_OBSERVER_POLES, control_input: str = "v") -> ct.StateSpace:
    """Luenberger observer x̂' = A_n x̂ + b_n u_c + L (y_meas − x̂₁) of the nominal model.

    Parameters
    ----------
    poles : sequence of 3
        Eigenvalues of A_n − L C (open left half plane).
    control_input : str
        Name of the signal that drives the nominal model: ``"u"`` behind a
        DOB (the DOB makes the plant look like G_n from u), ``"v"`` without.
    """
    poles = np.asarray(poles, complex)
    if poles.shape != (3,) or not np.all(np.isfinite(poles)) or np.any(poles.real >= 0):
        raise ValueError(f"observer_poles must be 3 finite numbers in the open left half plane, got {poles!r}")
    A, b = nominal_state_matrices(params)
    C = np.array([[1.0, 0.0, 0.0]])
    L = np.asarray(ct.place(A.T, C.T, poles)).T          # duality: place the poles of A − L C
    B = np.column_stack([L[:, 0], b])
    return ct.ss(A - L @ C, B, np.eye(3), np.zeros((3, 2)), inputs=["y_meas", control_input],
                 outputs=["y", "ydot", "yddot"], states=["o0", "o1", "o2"], name="observer")
