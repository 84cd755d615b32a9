"""Exact discretisation of the closed loop by matrix exponentials (cached).

The simulator steps the loop of :func:`ehdob_core.model.loop_system` exactly
on a fixed step ``h``: the reference enters with a first-order hold (error
O(h²)), the switch value ``w``, the Coulomb sign and the measurement error
``n`` are held over each step, and a friction reversal inside a step is
switched at its instant with the help of :func:`fraction_table`.  Inside a
boundary layer the loop w = s/φ is linear and gets its own matrices.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg

from .cache import cached, read_only
from .model import loop_system, stability_matrix
from .options import ControllerOptions
from .params import PaperParams
from .plant import plant_ss

__all__ = ["exact_discretisation", "fraction_table", "N_FRACTIONS", "DiscreteLoop", "continuous_model",
           "SampledPlant", "sampled_plant"]

#: Resolution of the table used to split a step at a friction reversal.
N_FRACTIONS = 16


def exact_discretisation(A, B_zoh, B_foh, h):
    """Exact discretisation: Φ, Γ for held inputs, (G0, G1) for linearly interpolated inputs.

    Van Loan's block exponential of [[A, B, 0], [0, 0, I], [0, 0, 0]]·h gives
    Γ0 = ∫₀ʰ e^{Aσ}dσ B and Γ1 = ∫₀ʰ e^{Aσ}(h−σ)dσ B; a first-order hold is
    x⁺ = Φx + (Γ0 − Γ1/h) u_k + (Γ1/h) u_{k+1}.  (scipy's cont2discrete
    applies one method to all inputs; we need ZOH and FOH side by side.)
    """
    n = A.shape[0]
    B = np.hstack([B_zoh, B_foh])
    m, mf = B.shape[1], B_foh.shape[1]
    M = np.zeros((n + m + mf, n + m + mf))
    M[:n, :n] = A
    M[:n, n:n + m] = B
    M[n + m - mf:n + m, n + m:] = np.eye(mf)
    E = scipy.linalg.expm(M * h)
    Phi, G0 = E[:n, :n], E[:n, n:n + m]
    G1 = E[:n, n + m:]
    Gz = G0[:, :B_zoh.shape[1]]
    Gf0, Gf1 = G0[:, B_zoh.shape[1]:], G1
    return Phi, Gz, Gf0 - Gf1 / h, Gf1 / h


def fraction_table(A, b, h):
    """Γ(θ) = ∫₀^θ e^{Aσ} dσ b for θ = j·h/16, j = 0..16 (rows), for splitting steps.

    One matrix exponential at h/16, then Γ(θ + δ) = Γ(θ) + e^{Aθ} Γ(δ).
    """
    n = A.shape[0]
    Phi_d, G_d, _, _ = exact_discretisation(A, b.reshape(-1, 1), np.zeros((n, 0)), h / N_FRACTIONS)
    out = np.zeros((N_FRACTIONS + 1, n))
    P = np.eye(n)
    for j in range(N_FRACTIONS):
        out[j + 1] = out[j] + P @ G_d[:, 0]
        P = P @ Phi_d
    return out


@dataclass(frozen=True)
class DiscreteLoop:
    """The loop over one step h (read-only arrays; see :func:`continuous_model`).

    ``Phi, gw, gf, gn, G0, G1, Jf``: state transition, gains of the held
    switch value, Coulomb sign and measurement error, first-order-hold gains
    of the reference and s0, fraction table of the Coulomb input; the
    ``*_in`` arrays are those of the in-layer loop w = s/φ (the outer ones
    again without a boundary layer).  ``cs, ds, dsn``: s = cs·z + ds·ex + dsn·n.
    ``sys``: the continuous loop; ``eig``: its eigenvalues without σ.
    """

    sys: object
    eig: np.ndarray
    Phi: np.ndarray
    gw: np.ndarray
    gf: np.ndarray
    gn: np.ndarray
    G0: np.ndarray
    G1: np.ndarray
    Jf: np.ndarray
    Phi_in: np.ndarray
    gf_in: np.ndarray
    gn_in: np.ndarray
    G0_in: np.ndarray
    G1_in: np.ndarray
    Jf_in: np.ndarray
    cs: np.ndarray
    ds: np.ndarray
    dsn: float


@cached(64)
def continuous_model(scheme: str, params: PaperParams, load: str, copts: ControllerOptions, h: float,
                     phi: float | None = None) -> DiscreteLoop:
    """The closed loop discretised exactly on the step ``h``; with ``phi`` also the in-layer loop w = s/φ.

    Input columns of the loop: 0-4 reference and s0 (first-order hold), 5 w,
    6 fric, 7 n (held over the step).
    """
    sys = loop_system(scheme, params, load, copts)
    A, B = sys.A, sys.B
    Phi, Gz, G0, G1 = exact_discretisation(A, B[:, 5:8], B[:, :5], h)
    cs, ds = sys.C[7], sys.D[7]
    out = dict(Phi=Phi, gf=Gz[:, 1].copy(), gn=Gz[:, 2].copy(), G0=G0, G1=G1, Jf=fraction_table(A, B[:, 6], h))
    inside = dict(out)
    if phi is not None:
        A_in = A + np.outer(B[:, 5], cs) / phi
        B_in = B[:, :5] + np.outer(B[:, 5], ds[:5]) / phi
        Bz_in = np.column_stack([B[:, 6], B[:, 7] + B[:, 5] * ds[7] / phi])
        P_in, Gz_in, G0_in, G1_in = exact_discretisation(A_in, Bz_in, B_in, h)
        inside = dict(Phi=P_in, gf=Gz_in[:, 0].copy(), gn=Gz_in[:, 1].copy(), G0=G0_in, G1=G1_in,
                      Jf=fraction_table(A_in, B[:, 6], h))
    arrays = dict(eig=np.linalg.eigvals(stability_matrix(A, sys.state_labels)), gw=Gz[:, 0].copy(),
                  cs=cs.copy(), ds=ds[:5].copy(), **out, **{k + "_in": v for k, v in inside.items()})
    read_only(*arrays.values())
    return DiscreteLoop(sys=sys, dsn=float(ds[7]), **arrays)


@dataclass(frozen=True)
class SampledPlant:
    """The plant over one sub-step h of a digital run: Φ, gains of v and of the Coulomb sign, fraction table."""

    sys: object
    Phi: np.ndarray
    gv: np.ndarray
    gf: np.ndarray
    Jf: np.ndarray


@cached(64)
def sampled_plant(params: PaperParams, load: str, h: float) -> SampledPlant:
    """The plant and loads (Eqs. (1)-(2)) discretised exactly on the sub-step ``h`` (cached)."""
    pl = plant_ss(params, load)
    Phi, Gp, _, _ = exact_discretisation(pl.A, pl.B, np.zeros((3, 0)), h)
    arrays = dict(Phi=Phi, gv=Gp[:, 0].copy(), gf=Gp[:, 1].copy(), Jf=fraction_table(pl.A, pl.B[:, 1], h))
    read_only(*arrays.values())
    return SampledPlant(sys=pl, **arrays)
