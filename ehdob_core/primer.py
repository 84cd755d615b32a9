"""Sliding mode control from scratch, on a double integrator (the primer chapter).

The plant is the simplest one that shows every phenomenon of the paper's
global sliding mode controller:

.. math::

    \\dot x_1 = x_2 + d_u(t), \\qquad \\dot x_2 = u + d(t),

a double integrator with a *matched* disturbance :math:`d` (it enters where
the control enters) and an optional *unmatched* one :math:`d_u` (it enters
the first equation, which the control cannot reach directly).  The task is
to bring :math:`\\mathbf x = [x_1\\ x_2]^T` to the origin (regulation; a
tracking error :math:`e` obeys the same equations).

Two switching functions are offered:

* ``surface="linear"``: :math:`s = c\\,x_1 + x_2` (the switching line of the
  phase plane), with the control :math:`u = -c\\,x_2 - q\\,\\mathrm{sw}(s)`;
* ``surface="integral"``: the analogue of the paper's Eq. (9),
  :math:`s = \\mathbf c[\\mathbf x(t) - \\mathbf x(0)] - \\mathbf c(\\mathbf A -
  \\mathbf b\\mathbf k)\\int_0^t \\mathbf x(\\vartheta)\\,d\\vartheta` with
  :math:`\\mathbf c = [c\\ \\ 1]`, and :math:`u = -\\mathbf k\\mathbf x -
  q\\,\\mathrm{sw}(s)`, so that :math:`s(0) = 0` by construction.

Both are written :math:`u = -\\mathbf K\\mathbf x - q\\,\\mathrm{sw}(s)` with
:math:`\\mathbf K = [0\\ \\ c]` (linear) or :math:`\\mathbf k` (integral); in
both cases

.. math::

    \\dot s = \\mathbf K\\mathbf x + u + d + c\\,d_u = \\delta(t) - q\\,\\mathrm{sw}(s),
    \\qquad \\delta = d + c\\,d_u ,

so everything about reaching and sliding is a property of the scalar
:math:`s`.  ``sw`` is the relay ``"sgn"``, the boundary layer ``"sat"``
(:math:`\\mathrm{sat}(s/\\varphi)`) or ``"eq"`` (the equivalent control
:math:`u_{eq} = -\\mathbf K\\mathbf x - \\delta`, which needs the disturbance
and is a reference, not a controller).

:func:`simulate` integrates the loop *exactly*: the disturbances are held
constant on a grid of width ``h`` (the only approximation, and none for a
constant disturbance), every sub-interval between events is a linear
system propagated with a matrix exponential, and the events (``s`` reaching
zero, ``|s|`` crossing ``φ``, ``s`` leaving the surface when
:math:`|\\delta| > q`) are located in closed form.  With ``Ts`` set, the
controller is sampled instead: ``u`` is computed from the state at
:math:`kT_s` and held (zero-order hold), the plant still propagated exactly.

The closed-form results the chapter compares with (reaching time, sliding
motion, boundary-layer error, quasi-sliding band, unmatched offset) are the
other public functions; ``tests/test_primer.py`` checks them against
:func:`simulate` and against an independent :func:`scipy.integrate.solve_ivp`
solution.
"""
from __future__ import annotations

import base64
import hashlib
import html as _html
import io
import json
import math
from dataclasses import dataclass, field
from functools import lru_cache
from typing import Callable

import numpy as np
from scipy.linalg import expm

__all__ = [
    "PrimerResult", "simulate", "switching_value", "reaching_time", "reaching_time_bound", "reaching_eta",
    "sliding_motion", "equivalent_control", "boundary_layer_bound", "quasi_sliding_band", "unmatched_offset",
    "integral_surface_gain", "phase_portrait", "frame_slider_html", "boundary_layer_slider", "figure_png",
    "fmt", "sample_time_sweep", "averaged_relay", "boundary_layer_runs",
]

SWITCHES = ("sgn", "sat", "eq")
SURFACES = ("linear", "integral")

# state z = [x1, x2, s]; inputs (held constant over a sub-interval) w = [d, d_u, 1]  (continuous)
#                                                             or w = [u, d, d_u]  (sampled)


# ---------------------------------------------------------------------------- closed forms
def reaching_eta(q: float, D: float) -> float:
    """The η of the reaching condition :math:`s\\dot s \\le -\\eta|s|` met by the relay.

    With :math:`\\dot s = \\delta - q\\,\\mathrm{sgn}(s)` and
    :math:`|\\delta| \\le D`: :math:`s\\dot s = s\\delta - q|s| \\le -(q - D)|s|`,
    so :math:`\\eta = q - D`, positive only for :math:`q > D`.
    """
    _check_positive("q", q)
    if D < 0:
        raise ValueError(f"D must be ≥ 0 (a bound on |d|), got {D!r}")
    return q - D


def reaching_time_bound(s0: float, q: float, D: float) -> float:
    """Upper bound :math:`|s(0)|/(q - D)` on the reaching time of the relay.

    From :math:`s\\dot s \\le -\\eta|s|`: :math:`d|s|/dt \\le -\\eta`, so
    :math:`|s|` reaches zero no later than :math:`|s(0)|/\\eta`.
    ``inf`` when :math:`q \\le D` (no guarantee).
    """
    eta = reaching_eta(q, D)
    return math.inf if eta <= 0 else abs(s0) / eta


def reaching_time(s0: float, q: float, delta: float) -> float:
    """Exact reaching time :math:`|s(0)|/(q - \\delta\\,\\mathrm{sgn}\\,s(0))` for a constant δ.

    ``inf`` when the constant disturbance pushes away at least as hard as
    :math:`q` pulls.
    """
    _check_positive("q", q)
    if s0 == 0:
        return 0.0
    rate = q - delta * math.copysign(1.0, s0)
    return math.inf if rate <= 0 else abs(s0) / rate


def sliding_motion(x1_r: float, c: float, t: np.ndarray) -> np.ndarray:
    """:math:`x_1(t_r + t) = x_1(t_r)\\,e^{-ct}`: the motion on the line :math:`s = cx_1 + x_2 = 0`.

    On the line :math:`x_2 = -cx_1`, so :math:`\\dot x_1 = -cx_1` whatever the
    matched disturbance: the reduced-order dynamics are set by :math:`c` alone.
    """
    _check_positive("c", c)
    return x1_r * np.exp(-c * np.asarray(t, dtype=float))


def equivalent_control(x2, d, c: float, d_u=0.0):
    """:math:`u_{eq} = -c\\,x_2 - d - c\\,d_u`: the control that keeps :math:`\\dot s = 0` (linear surface).

    Solving :math:`\\dot s = c(x_2 + d_u) + u + d = 0` for :math:`u`.  The relay
    produces it *on average*; a low-pass filter of the relay output estimates it.
    """
    return -c * np.asarray(x2) - np.asarray(d) - c * np.asarray(d_u)


def boundary_layer_bound(phi: float, q: float, D: float, c: float) -> dict:
    """Steady bounds inside the boundary layer :math:`|s| \\le \\varphi` of :math:`\\mathrm{sat}(s/\\varphi)`.

    Inside the layer :math:`\\dot s = -(q/\\varphi)s + \\delta`, a stable first-order
    filter of the disturbance: :math:`|s| \\to \\le \\varphi D/q`, and through
    :math:`\\dot x_1 = -cx_1 + s`, :math:`|x_1| \\to \\le \\varphi D/(qc)` (requires
    :math:`q > D`, else the state leaves the layer).

    Returns ``{"s": ..., "x1": ...}``.
    """
    for name, v in (("phi", phi), ("q", q), ("c", c)):
        _check_positive(name, v)
    if not D < q:
        raise ValueError(f"the layer holds the state only for q > D; got q = {q!r}, D = {D!r}")
    return {"s": phi * D / q, "x1": phi * D / (q * c)}


def quasi_sliding_band(q: float, D: float, Ts: float) -> float:
    """First-order width :math:`(q + D)T_s` of the band a sampled relay keeps :math:`s` in.

    Over one sample :math:`s` moves by :math:`T_s(\\delta - q\\,\\mathrm{sgn}\\,s_k)`
    (plus a term of order :math:`T_s^2`), so once it has crossed zero it cannot
    get further than :math:`(q + D)T_s` from it: the chattering amplitude is
    proportional to the sample time.
    """
    _check_positive("q", q)
    _check_positive("Ts", Ts)
    return (q + D) * Ts


def unmatched_offset(d_u: float, c: float) -> float:
    """:math:`x_1 \\to d_u/c`: where a constant unmatched disturbance leaves the sliding motion.

    On :math:`s = 0`, :math:`\\dot x_1 = x_2 + d_u = -cx_1 + d_u`: the sliding motion
    itself is disturbed, and no switching gain removes it.
    """
    _check_positive("c", c)
    return d_u / c


def integral_surface_gain(c: float, k) -> np.ndarray:
    """The row :math:`\\mathbf c(\\mathbf A - \\mathbf b\\mathbf k)` of the integral switching function.

    For the double integrator :math:`\\mathbf A = [[0, 1], [0, 0]]`,
    :math:`\\mathbf b = [0\\ 1]^T`, :math:`\\mathbf c = [c\\ \\ 1]`.  Raises
    ``ValueError`` unless :math:`\\mathbf A - \\mathbf b\\mathbf k` is Hurwitz
    (condition (1) of the paper's Theorem 1).
    """
    A, b = _ab()
    k = _as_gain(k)
    Acl = A - np.outer(b, k)
    if not np.all(np.linalg.eigvals(Acl).real < 0):
        raise ValueError(f"k = {k.tolist()} makes A - b k non-Hurwitz (eigenvalues {np.linalg.eigvals(Acl)})")
    return np.array([c, 1.0]) @ Acl


def switching_value(x1, x2, c: float):
    """:math:`s = c\\,x_1 + x_2` (the linear switching function; the line :math:`s = 0` is the sliding surface)."""
    return c * np.asarray(x1) + np.asarray(x2)


def phase_portrait(c: float, q: float, starts, *, t_final: float = 4.0, h: float = 1e-3, d=0.0) -> list:
    """Relay trajectories from several initial states, for a phase-plane figure: a list of :class:`PrimerResult`."""
    return [simulate(tuple(x0), c=c, q=q, d=d, t_final=t_final, h=h) for x0 in starts]


# ---------------------------------------------------------------------------- the simulator
@dataclass(frozen=True)
class PrimerResult:
    """What :func:`simulate` returns (arrays on the output grid ``t``, step ``h``).

    ``u`` is the control applied at each grid time (in sliding, the ideal
    relay's equivalent control).  ``t_reach`` is the first time ``s`` reached
    zero (relay) or entered the layer ``|s| ≤ φ`` (``sat``); ``nan`` if never,
    0 if it started there.  ``events`` lists ``(time, kind)`` for every
    located event (``"reach"``, ``"leave"``, ``"enter-layer"``, ``"exit-layer"``).
    """

    t: np.ndarray
    x1: np.ndarray
    x2: np.ndarray
    s: np.ndarray
    u: np.ndarray
    d: np.ndarray
    d_u: np.ndarray
    t_reach: float
    events: tuple = ()
    settings: dict = field(default_factory=dict)

    def late(self, fraction: float = 0.5) -> slice:
        """Slice of the last ``fraction`` of the run (steady state)."""
        return slice(int(len(self.t) * (1 - fraction)), None)

    def switch_count(self) -> int:
        """Number of sign changes of ``s`` on the output grid (a chattering count)."""
        sg = np.sign(self.s)
        sg = sg[sg != 0]
        return int(np.count_nonzero(np.diff(sg)))


def _check_positive(name, v):
    if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)):
        raise TypeError(f"{name} must be a number, got {type(v).__name__}")
    if not (math.isfinite(v) and v > 0):
        raise ValueError(f"{name} must be a finite number > 0, got {v!r}")


def _check_sweep(name: str, item: str, values, substeps) -> list:
    """``values`` (a sweep of ``item``) as a non-empty list of numbers > 0; ``substeps`` an integer ≥ 1."""
    if isinstance(substeps, bool) or not isinstance(substeps, (int, np.integer)) or substeps < 1:
        raise ValueError(f"substeps must be an integer ≥ 1, got {substeps!r}")
    values = list(values)
    if not values:
        raise ValueError(f"{name} must name at least one value of {item}")
    for v in values:
        _check_positive(item, v)
    return values


def _ab():
    return np.array([[0.0, 1.0], [0.0, 0.0]]), np.array([0.0, 1.0])


def _as_gain(k) -> np.ndarray:
    k = np.asarray(k, dtype=float).reshape(-1)
    if k.shape != (2,) or not np.all(np.isfinite(k)):
        raise ValueError(f"k must be two finite numbers [k1, k2], got {k!r}")
    return k


def _signal(name, v) -> Callable[[float], float]:
    if callable(v):
        return v
    if isinstance(v, bool) or not isinstance(v, (int, float, np.floating, np.integer)) or not math.isfinite(v):
        raise TypeError(f"{name} must be a finite number or a function of t, got {v!r}")
    value = float(v)
    return lambda t: value


@lru_cache(maxsize=256)
def _propagator(M_key: tuple, n_in: int, tau: float):
    """(Φ, Γ) of ż = F z + G w over tau, w constant (exact, via one matrix exponential)."""
    n = 3
    big = np.zeros((n + n_in, n + n_in))
    big[:n, :] = np.array(M_key).reshape(n, n + n_in)
    E = expm(big * tau)
    Phi, Gam = E[:n, :n], E[:n, n:]
    Phi.setflags(write=False)
    Gam.setflags(write=False)
    return Phi, Gam


def _regime_matrix(regime: str, K: np.ndarray, c: float, q: float, phi: float | None) -> tuple:
    """[F | G] (3 × 6) of the continuous-time loop in one regime, inputs w = [d, d_u, 1]."""
    k1, k2 = K
    F = np.zeros((3, 3))
    G = np.zeros((3, 3))
    F[0, 1] = 1.0
    G[0, 1] = 1.0                          # x1' = x2 + d_u
    F[1, 0], F[1, 1] = -k1, -k2             # x2' = -K x + ...
    if regime in ("reach+", "reach-"):
        sg = 1.0 if regime == "reach+" else -1.0
        G[1] = (1.0, 0.0, -q * sg)          #        + d - q sg
        G[2] = (1.0, c, -q * sg)            # s' = δ - q sg
    elif regime == "slide":                 # u = u_eq: x2' = -K x - c d_u, s' = 0
        G[1] = (0.0, -c, 0.0)
    elif regime == "layer":
        a = q / phi
        F[1, 2] = -a
        G[1] = (1.0, 0.0, 0.0)              # x2' = -K x - (q/φ) s + d
        F[2, 2] = -a
        G[2] = (1.0, c, 0.0)                # s' = -(q/φ) s + δ
    else:                                   # pragma: no cover - internal
        raise AssertionError(regime)
    return tuple(np.hstack([F, G]).ravel())


def _sampled_matrix(K: np.ndarray, c: float) -> tuple:
    """[F | G] of the loop between samples, inputs w = [u, d, d_u] held: s' = K x + u + d + c d_u."""
    F = np.zeros((3, 3))
    G = np.zeros((3, 3))
    F[0, 1] = 1.0
    G[0, 2] = 1.0
    G[1, 0] = G[1, 1] = 1.0
    F[2, 0], F[2, 1] = K
    G[2] = (1.0, 1.0, c)
    return tuple(np.hstack([F, G]).ravel())


def _sw(s: float, switch: str, phi: float | None) -> float:
    if switch == "sgn":
        return float(np.sign(s))
    return float(np.clip(s / phi, -1.0, 1.0))


def simulate(x0=(1.0, 0.0), *, c: float = 1.0, q: float = 1.0, d=0.0, d_u=0.0, switch: str = "sgn",
             phi: float | None = None, surface: str = "linear", k=None, Ts: float | None = None,
             t_final: float = 5.0, h: float = 1e-3) -> PrimerResult:
    """Simulate the double integrator under sliding mode control, exactly.

    Parameters
    ----------
    x0 : pair of float
        Initial state :math:`[x_1(0)\\ x_2(0)]`.
    c : float
        Slope of the switching line :math:`s = cx_1 + x_2` (> 0); also
        :math:`c_1` of :math:`\\mathbf c = [c\\ \\ 1]` for the integral surface.
    q : float
        Switching gain (> 0).
    d, d_u : float or callable
        Matched and unmatched disturbance (a constant or a function of
        :math:`t`), held constant over each step ``h``.
    switch : {"sgn", "sat", "eq"}
        Relay, boundary layer :math:`\\mathrm{sat}(s/\\varphi)` or equivalent control.
    phi : float
        Boundary-layer width :math:`\\varphi` (``switch="sat"`` only).
    surface : {"linear", "integral"}
        :math:`s = cx_1 + x_2` with :math:`u = -cx_2 - q\\,\\mathrm{sw}(s)`, or the
        integral switching function (paper's Eq. (9)) with
        :math:`u = -\\mathbf k\\mathbf x - q\\,\\mathrm{sw}(s)` and :math:`s(0) = 0`.
    k : pair of float
        State feedback of the integral surface (default :math:`[c^2\\ \\ 2c]`: a double
        pole of :math:`\\mathbf A - \\mathbf b\\mathbf k` at :math:`-c`).
    Ts : float, optional
        Sample time of a digital controller (zero-order hold); a multiple of
        ``h``.  ``None``: continuous-time control with exact event location.
    t_final, h : float
        Final time and output/disturbance grid step.

    Returns
    -------
    PrimerResult
    """
    x0 = np.asarray(x0, dtype=float).reshape(-1)
    K, m = _check_args(x0, c, q, switch, phi, surface, k, Ts, t_final, h)
    dfun, dufun = _signal("d", d), _signal("d_u", d_u)

    n = int(round(t_final / h))
    t = np.arange(n + 1) * h
    dv = np.array([dfun(ti) for ti in t[:-1]] + [dfun(t[-1])], dtype=float)
    duv = np.array([dufun(ti) for ti in t[:-1]] + [dufun(t[-1])], dtype=float)
    Z = np.empty((n + 1, 3))
    U = np.empty(n + 1)
    s0 = float(c * x0[0] + x0[1]) if surface == "linear" else 0.0
    z = np.array([x0[0], x0[1], s0])
    Z[0] = z
    settings = dict(x0=tuple(x0), c=c, q=q, switch=switch, phi=phi, surface=surface, k=tuple(K), Ts=Ts,
                    t_final=t_final, h=h)

    if m is not None:
        return _run_sampled(z, Z, U, t, dv, duv, K, c, q, switch, phi, m, s0, h, settings)
    return _run_continuous(z, Z, U, t, dv, duv, K, c, q, switch, phi, s0, h, settings)


def _check_args(x0, c, q, switch, phi, surface, k, Ts, t_final, h):
    """Validate :func:`simulate`'s arguments; return the state feedback K and the samples per period m."""
    if x0.shape != (2,) or not np.all(np.isfinite(x0)):
        raise ValueError(f"x0 must be two finite numbers [x1, x2], got {x0!r}")
    for name, v in (("c", c), ("q", q), ("t_final", t_final), ("h", h)):
        _check_positive(name, v)
    if switch not in SWITCHES:
        raise ValueError(f"switch must be one of {SWITCHES}, got {switch!r}")
    if surface not in SURFACES:
        raise ValueError(f"surface must be one of {SURFACES}, got {surface!r}")
    if switch == "sat":
        if phi is None:
            raise ValueError("switch='sat' needs phi, the width of the boundary layer (> 0)")
        _check_positive("phi", phi)
    elif phi is not None:
        raise ValueError("phi is the width of the boundary layer: give it only with switch='sat'")
    if surface == "linear":
        if k is not None:
            raise ValueError("k is the gain of the integral surface: give it only with surface='integral'")
        K = np.array([0.0, c])
    else:
        K = _as_gain([c * c, 2 * c] if k is None else k)
        integral_surface_gain(c, K)          # raises unless A - b k is Hurwitz
    m = None
    if Ts is not None:
        _check_positive("Ts", Ts)
        m = round(Ts / h)
        if m < 1 or not math.isclose(m * h, Ts, rel_tol=1e-9):
            raise ValueError(f"Ts must be a whole multiple of h = {h!r}, got Ts = {Ts!r}")
    return K, m


def _run_sampled(z, Z, U, t, dv, duv, K, c, q, switch, phi, m, s0, h, settings) -> PrimerResult:
    """The digital controller (zero-order hold, one update every m steps of the grid t)."""
    n = len(t) - 1
    key = _sampled_matrix(K, c)
    Phi, Gam = _propagator(key, 3, h)
    u = 0.0
    for i in range(n):
        if i % m == 0:
            delta = dv[i] + c * duv[i]
            u = float(-K @ z[:2]) - (delta if switch == "eq" else q * _sw(z[2], switch, phi))
        U[i] = u
        z = Phi @ z + Gam @ np.array([u, dv[i], duv[i]])
        Z[i + 1] = z
    U[n] = U[n - 1]
    sgn_changes = np.nonzero(np.diff(np.sign(Z[:, 2])))[0]
    if switch == "sat":
        inside = np.nonzero(np.abs(Z[:, 2]) <= phi)[0]
        t_reach = float(t[inside[0]]) if inside.size else math.nan
    else:
        t_reach = 0.0 if s0 == 0 else (float(t[sgn_changes[0] + 1]) if sgn_changes.size else math.nan)
    return PrimerResult(t, Z[:, 0], Z[:, 1], Z[:, 2], U, dv, duv, t_reach, (), settings)


def _run_continuous(z, Z, U, t, dv, duv, K, c, q, switch, phi, s0, h, settings) -> PrimerResult:
    """Continuous-time control: each regime is linear, events (reaching, leaving, the layer) in closed form."""
    n = len(t) - 1
    events: list = []
    t_reach = math.nan
    if switch == "sat" and abs(s0) <= phi:
        t_reach = 0.0
    elif switch == "sgn" and s0 == 0.0:
        t_reach = 0.0
    keys = {r: _regime_matrix(r, K, c, q, phi) for r in ("reach+", "reach-", "slide")
            + (("layer",) if switch == "sat" else ())}
    full_step = {r: _propagator(key, 3, float(h)) for r, key in keys.items()}   # the common case
    for i in range(n):
        d_i, du_i = dv[i], duv[i]
        delta = d_i + c * du_i
        w = np.array([d_i, du_i, 1.0])
        U[i] = _control(z, K, q, switch, phi, delta)
        remaining = h
        t_now = t[i]
        for _ in range(8):                 # at most a few events per step
            regime, t_event, kind = _next_event(z[2], switch, q, phi, delta, remaining)
            tau = remaining if t_event is None else t_event
            if tau > 0:
                Phi, Gam = (full_step[regime] if tau == h else _propagator(keys[regime], 3, float(tau)))
                z = Phi @ z + Gam @ w
            if regime == "slide" and switch == "sgn":
                z[2] = 0.0
            if t_event is None:
                if kind == "leave":
                    events.append((t_now, "leave"))
                break
            t_now += tau
            remaining -= tau
            if kind == "reach":
                z[2] = 0.0
            elif kind in ("enter-layer", "exit-layer"):
                z[2] = math.copysign(phi, z[2])
            events.append((t_now, kind))
            if kind in ("reach", "enter-layer") and math.isnan(t_reach):
                t_reach = t_now
            if remaining <= 1e-15 * h:
                break
        Z[i + 1] = z
    U[n] = _control(z, K, q, switch, phi, dv[n] + c * duv[n])
    return PrimerResult(t, Z[:, 0], Z[:, 1], Z[:, 2], U, dv, duv, t_reach, tuple(events), settings)


def _control(z, K, q, switch, phi, delta) -> float:
    """The applied control at state z (continuous time; in sliding, the relay's equivalent control)."""
    u_lin = float(-K @ z[:2])
    if switch == "eq" or (switch == "sgn" and z[2] == 0.0 and abs(delta) <= q):
        return u_lin - delta
    return u_lin - q * _sw(z[2], switch, phi)


def _next_event(s: float, switch: str, q: float, phi, delta: float, horizon: float):
    """(regime, time of the next event or None, kind) for constant δ over ``horizon``."""
    if switch == "eq":
        return "slide", None, None
    if switch == "sgn":
        if s == 0.0:
            if abs(delta) <= q:
                return "slide", None, None
            regime = "reach+" if delta > 0 else "reach-"       # pushed off the surface: |δ| > q
            return regime, None, "leave"
        regime = "reach+" if s > 0 else "reach-"
        sg = 1.0 if s > 0 else -1.0
        rate = delta - q * sg
        if rate * sg < 0:                                      # moving towards the surface
            t_hit = -s / rate
            if t_hit <= horizon:
                return regime, t_hit, "reach"
        return regime, None, None
    # boundary layer
    sg = 1.0 if s > 0 else -1.0
    if abs(s) > phi or (abs(s) == phi and (delta - q * sg) * sg > 0):
        regime = "reach+" if s > 0 else "reach-"
        rate = delta - q * sg
        if rate * sg < 0:
            t_hit = (sg * phi - s) / rate
            if t_hit <= horizon:
                return regime, max(t_hit, 0.0), "enter-layer"
        return regime, None, None
    a = q / phi
    s_inf = delta / a
    if abs(s_inf) > phi:                                       # the layer cannot hold: |δ| > q
        edge = math.copysign(phi, s_inf)
        ratio = (edge - s_inf) / (s - s_inf)
        if 0 < ratio < 1:
            t_hit = -math.log(ratio) / a
            if t_hit <= horizon:
                return "layer", t_hit, "exit-layer"
    return "layer", None, None


# ---------------------------------------------------------------------------- text and slider
def fmt(value: float, spec: str = ".3g") -> str:
    """A number formatted for the text (a string, so MyST-NB's ``{eval}`` and JupyterLab show the same)."""
    return format(value, spec)


def frame_slider_html(pngs: list[bytes], labels: list[str], *, caption: str, axis_label: str,
                      value_labels: list[str], initial: int = 0, alts: list[str] | None = None) -> str:
    """A one-axis kernel-free slider over precomputed PNG frames (self-contained HTML, no external resource).

    Follows the contract of the book's other sliders (``ehdob_core.frames``): a
    container ``[data-ehdob-frames=N]`` holding an ``<input type=range>``, the
    displayed ``<img>`` and a label, so the browser tests drive it the same way.

    .. note:: TEMPORARY: to be replaced by the generic ``ehdob_core.kernel_free``
       module once it is on main.
    """
    if not pngs or len(pngs) != len(labels) or len(labels) != len(value_labels):
        raise ValueError("pngs, labels and value_labels must be non-empty and of equal length")
    if not 0 <= initial < len(pngs):
        raise ValueError(f"initial must index a frame (0..{len(pngs) - 1}), got {initial!r}")
    alts = alts or labels
    payload = dict(frames=[dict(src="data:image/png;base64," + base64.b64encode(p).decode("ascii"),
                                label=lab, alt=alt, value=v)
                           for p, lab, alt, v in zip(pngs, labels, alts, value_labels)])
    blob = json.dumps(payload, ensure_ascii=False, separators=(",", ":")).replace("</", "<\\/")
    uid = "ehdob-primer-" + hashlib.sha1(blob.encode("utf8")).hexdigest()[:10]
    f0 = payload["frames"][initial]
    e = _html.escape
    return (
        f'<div class="ehdob-frames" id="{uid}" data-ehdob-frames="{len(pngs)}" '
        'style="border:1px solid #ccc;border-radius:6px;padding:.6em .8em;margin:.5em 0;max-width:680px">'
        f'<div style="font-weight:600;margin-bottom:.3em">{e(caption)}</div>'
        '<label style="display:flex;align-items:center;gap:.5em">'
        f'<span>{e(axis_label)}</span>'
        f'<input type="range" class="ehdob-frame-slider" min="0" max="{len(pngs) - 1}" step="1" '
        f'value="{initial}" aria-label="{e(axis_label)}" style="width:16em">'
        f'<output class="ehdob-frame-value">{e(f0["value"])}</output></label>'
        f'<img class="ehdob-frame-img" src="{f0["src"]}" alt="{e(f0["alt"])}" '
        'style="width:100%;height:auto;display:block;margin:.4em 0">'
        f'<div class="ehdob-frame-label">{e(f0["label"])}</div>'
        f'<script type="application/json" class="ehdob-frames-data">{blob}</script>'
        '<script>(function(){var r=document.getElementById("' + uid + '");'
        'if(!r||r.getAttribute("data-ehdob-ready"))return;r.setAttribute("data-ehdob-ready","1");'
        'var D=JSON.parse(r.querySelector("script.ehdob-frames-data").textContent).frames;'
        'var s=r.querySelector("input"),o=r.querySelector("output"),i=r.querySelector("img"),'
        'l=r.querySelector(".ehdob-frame-label");function show(){var f=D[parseInt(s.value,10)];'
        'i.setAttribute("src",f.src);i.setAttribute("alt",f.alt);o.textContent=f.value;l.textContent=f.label;'
        'r.setAttribute("data-ehdob-frame-index",s.value);}'
        's.addEventListener("input",show);s.addEventListener("change",show);show();})();</script>'
        '</div>'
    )


def boundary_layer_slider(layer: dict, *, q: float, D: float, c: float, t_from: float = 6.0,
                          initial: int | None = None, bundle: bool = False):
    """The primer's kernel-free slider: one precomputed frame per boundary-layer width φ.

    ``layer`` maps φ to the :class:`PrimerResult` of a run with ``switch="sat"``;
    each frame shows the position (with the bound :math:`\\varphi D/(qc)`) and the
    control after ``t_from``.  Returns the HTML of :func:`frame_slider_html`; with
    ``bundle=True`` a MIME bundle for ``display(..., raw=True)`` instead: that HTML
    plus the initial frame as ``image/png`` (for outputs without HTML, the PDF, and
    so that the figure cell counts as drawn), like ``kernel_free`` sliders.
    Drawn on :class:`matplotlib.figure.Figure` objects (no pyplot state is touched).
    """
    from matplotlib.figure import Figure

    phis = list(layer)
    if not phis:
        raise ValueError("layer must map at least one φ to a PrimerResult")
    y_top = 1.1 * max(boundary_layer_bound(phi, q, D, c)["x1"] for phi in phis)
    pngs, labels = [], []
    for phi, r in layer.items():
        fig = Figure(figsize=(8, 2.8))
        a1, a2 = fig.subplots(1, 2)
        sl = r.t > t_from
        bound = boundary_layer_bound(phi, q, D, c)["x1"]
        a1.plot(r.t[sl], r.x1[sl])
        a1.axhline(bound, color="k", lw=0.7, ls=":")
        a1.set_ylim(-0.05 * y_top, y_top)
        a1.set_title("position $x_1$ (dotted: bound φD/(qc))")
        a2.step(r.t[sl], r.u[sl], where="post")
        a2.set_ylim(-1.6 * q, 0.6 * q)
        a2.set_title("control u")
        for a in (a1, a2):
            a.set_xlabel("t [s]")
            a.grid(True, alpha=0.3)
        fig.tight_layout()
        pngs.append(figure_png(fig))
        labels.append(f"φ = {phi:g}: x₁ → {r.x1[-1]:.4f}, bound φD/(qc) = {bound:.4f}")
    initial = len(phis) // 2 if initial is None else initial
    html = frame_slider_html(
        pngs, labels, caption="Boundary-layer width φ (precomputed frames, no kernel needed)",
        axis_label="φ", value_labels=[f"{p:g}" for p in phis], initial=initial,
        alts=[f"Position and control of the sampled boundary-layer controller for width φ = {p:g}" for p in phis])
    if not bundle:
        return html
    return {"text/html": html, "image/png": base64.b64encode(pngs[initial]).decode("ascii"),
            "text/plain": f"<boundary-layer slider: {len(phis)} frames, φ = {phis[initial]:g} shown>"}


def figure_png(fig, dpi: int = 80) -> bytes:
    """A matplotlib figure as PNG bytes (for :func:`frame_slider_html`)."""
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=dpi)
    return buf.getvalue()


def sample_time_sweep(Ts_list, x0=(2.0, 0.0), *, c: float = 1.0, q: float = 1.0, d=0.0, t_final: float = 8.0,
                      substeps: int = 4) -> dict:
    """Sampled relay runs for several sample times: ``{Ts: PrimerResult}`` (the quasi-sliding band).

    Each run is :func:`simulate` with ``Ts`` and the step ``h = Ts/substeps``;
    the band ``max |s|`` of the late part of each run grows in proportion
    to T_s, bounded by :func:`quasi_sliding_band`.

    Parameters
    ----------
    Ts_list : sequence of float
        Sample times, > 0.
    x0 : (float, float)
        Initial state (x₁, x₂).
    c, q : float
        Slope of the switching line and relay gain.
    d : float or callable
        Matched disturbance, as in :func:`simulate`.
    t_final : float
        Duration of each run.
    substeps : int
        Simulator steps per sample, ≥ 1.
    """
    Ts_list = _check_sweep("Ts_list", "Ts", Ts_list, substeps)
    return {T: simulate(tuple(x0), c=c, q=q, d=d, Ts=T, h=T / substeps, t_final=t_final) for T in Ts_list}


def averaged_relay(result: PrimerResult, c: float, window: float = 0.2, margin: float = 0.5) -> dict:
    """The relay's control averaged over a moving window, against the equivalent control (the primer, Fig. 3.3).

    While sliding, the relay's mean value is the equivalent control
    :math:`u_{eq} = -c\\,x_2 - d` (:func:`equivalent_control`, linear surface,
    no unmatched disturbance): the moving average of ``u`` over ``window``
    seconds (``numpy.convolve``, mode ``"same"``) is compared with it from
    ``margin`` s after reaching to ``margin`` s before the end.

    Parameters
    ----------
    result : PrimerResult
        A relay run of :func:`simulate` that reaches the surface.
    c : float
        Slope of the switching line, as in the run.
    window : float
        Width of the moving average, s, at least one step ``h`` of the run.
    margin : float
        Time left out after reaching and before the end, s, ≥ 0.

    Returns
    -------
    dict
        ``u_avg`` and ``u_eq`` on the run's grid, and ``rms``, the RMS of their
        difference over the sliding part.
    """
    h = result.settings["h"]
    if not np.isfinite(window) or window < h:
        raise ValueError(f"window must be at least the step h = {h:g} s, got {window!r}")
    if not np.isfinite(margin) or margin < 0:
        raise ValueError(f"margin must be finite and ≥ 0 s, got {margin!r}")
    on = (result.t > result.t_reach + margin) & (result.t < result.t[-1] - margin)
    if not on.any():
        raise ValueError("the run has no sliding part between the margins (did it reach the surface?)")
    u_eq = equivalent_control(result.x2, result.d, c)
    win = int(window / h)
    u_avg = np.convolve(result.u, np.ones(win) / win, mode="same")
    return dict(u_avg=u_avg, u_eq=u_eq, rms=float(np.sqrt(np.mean((u_avg[on] - u_eq[on]) ** 2))))


def boundary_layer_runs(phis, x0=(2.0, 0.0), *, c: float = 1.0, q: float = 1.0, d=0.0, Ts: float = 0.01,
                        t_final: float = 12.0, substeps: int = 4) -> dict:
    """Sampled runs with the boundary layer sat(s/φ) for several widths φ: ``{phi: PrimerResult}`` (Fig. 3.6).

    Each run is :func:`simulate` with ``switch="sat"``, ``Ts`` and the step
    ``h = Ts/substeps``; a layer wider than q·T_s stops the switching and
    leaves the error of :func:`boundary_layer_bound`.

    Parameters
    ----------
    phis : sequence of float
        Layer widths φ, > 0.
    Ts : float
        Sample time, s, > 0.
    x0, c, q, d, t_final, substeps
        As in :func:`sample_time_sweep` (q: the switching gain).
    """
    phis = _check_sweep("phis", "phi", phis, substeps)
    _check_positive("Ts", Ts)
    return {phi: simulate(tuple(x0), c=c, q=q, d=d, switch="sat", phi=phi, Ts=Ts, h=Ts / substeps, t_final=t_final)
            for phi in phis}
