"""The two simulation engines: continuous-time controllers, and digital ones.

Both take a checked :class:`~ehdob_core.checks.Report` (scheme, parameters,
options, the step to use) and return a :class:`~ehdob_core.results.SimResult`.
:func:`run_continuous` steps the whole loop exactly on ``h``
(:func:`ehdob_core.discretise.continuous_model`, :func:`ehdob_core.kernels.run_continuous`);
:func:`run_sampled` runs the digital controller of :mod:`ehdob_core.sampled`
at ``Ts`` and the plant exactly on ``h = Ts/M``
(:func:`ehdob_core.kernels.run_sampled`).
"""
from __future__ import annotations


import numpy as np

from . import schemes
from .checks import CHUNK, Report, peak_command_problems, stride_of, sub_steps
from .discretise import continuous_model, sampled_plant
from .kernels import MODES, run_continuous as _kernel_continuous, run_sampled as _kernel_sampled
from .model import initial_state
from .reference import SineReference
from .results import SimResult, SimulationDiverged
from .sampled import digital_controller

__all__ = ["run_continuous", "run_sampled", "divergence_limit"]


def divergence_limit(params) -> float:
    """|y| above which a run counts as diverged, deg (10³ times the scale of the scenario)."""
    return 1e3 * (params.amplitude + float(np.max(np.abs(np.asarray(params.x0, float)))) + 1.0)


def _setup(report: Report):
    """Reference, initial plant state, switch mode, boundary layer, divergence limit and noise draws."""
    p, o = report.params, report.options
    ref = SineReference(p.amplitude, p.frequency) if o.reference is None else o.reference
    mode = MODES[o.switch] if schemes.get(report.scheme).has_switching_function else 0
    phi = float(o.phi) if mode == 1 else 1.0
    return ref, np.asarray(p.x0, float), mode, phi, divergence_limit(p), np.random.default_rng(o.seed)


def _options_record(report: Report, diverged_at) -> dict:
    """The run's options as the flat dict of :attr:`SimResult.options` (only the estimator options in use)."""
    o = report.options
    c, m = o.controller, o.controller.measurement
    rec = dict(switch=o.switch, phi=o.phi, load=o.load, derivative=c.derivative, N=c.N, noise_std=o.noise_std,
               quantization=o.quantization, seed=o.seed, measurement=m.measurement, diverged_at=diverged_at)
    rec.update(m.kwargs())
    if o.digital is not None:
        d = o.digital
        rec.update(discretisation=d.discretisation, sigma_discretisation=d.sigma_discretisation,
                   dob_discretisation=d.dob_discretisation)
    return rec


def _diverged(report: Report, status: int, h: float, where: str, cause_prefix: str = ""):
    """None, or the divergence time (allow_divergence) — else SimulationDiverged naming the likely cause."""
    if status < 0:
        return None
    if not report.options.allow_divergence:
        raise SimulationDiverged(f"{where}: |y| exceeded {divergence_limit(report.params):g} deg at t = "
                                 f"{status * h:.4g} s; likely cause: {cause_prefix}{report.cause()}")
    return status * h


def _chunks(n: int):
    """(first, count) of the chunks of n steps or samples."""
    return [(k0, min(CHUNK, n - k0)) for k0 in range(0, n, CHUNK)] or [(0, 0)]


def _result(report, t, yd, signals, diverged_at, method, h, Ts, output_step) -> SimResult:
    """The SimResult of a run; its warnings are the checks' with the actuator's peak from the run itself."""
    sch = schemes.get(report.scheme)
    y, ydot, yddot, u, v, d, d_hat, s, w = signals
    res = SimResult(scheme=report.scheme, t=t, yd=yd, y=y, ydot=ydot, yddot=yddot, u=u, v=v, d=d,
                    d_hat=d_hat if sch.has_dob else None, s=s if sch.has_switching_function else None,
                    w=w if sch.has_switching_function else None, params=report.params,
                    options=_options_record(report, diverged_at), method=method, h=h, Ts=Ts,
                    output_step=output_step, report=report)
    res.problems = tuple([p for p in report.warnings if p.topic != "actuator"] + peak_command_problems(res))
    return res


def run_continuous(report: Report) -> SimResult:
    """Continuous-time controller: exact steps of the closed loop on ``report.h`` (see the module docstring)."""
    scheme, p, o, h = report.scheme, report.params, report.options, report.h
    ref, x0, mode, phi, limit, rng = _setup(report)
    mdl = continuous_model(scheme, p, o.load, o.controller, h, phi if mode == 1 else None)
    n_steps, stride = int(round(o.t_final / h)), stride_of(o.output_step, h)
    R0 = ref(np.zeros(1))[:, 0]
    z = initial_state(scheme, p, x0, o.controller, R0)
    s0 = float(np.asarray(p.c) @ (R0[:3] - x0))
    D = mdl.sys.D
    Dex, dw, df, dn = np.ascontiguousarray(D[:, :5]), D[:, 5].copy(), D[:, 6].copy(), D[:, 7].copy()
    Y = np.full((n_steps // stride + 1, mdl.sys.C.shape[0]), np.nan)      # NaN after a divergence
    W = np.full(Y.shape[0], np.nan)
    status, w_prev = -1, 0.0
    yd = np.empty(Y.shape[0])
    for k0, m in _chunks(n_steps):
        final = k0 + m == n_steps
        R = ref(np.arange(k0, k0 + m + 1) * h)
        first = -(-k0 // stride) * stride          # the first stored step of the chunk (a slice: no gather)
        chunk_yd = R[0, first - k0:m + (1 if final else 0):stride]
        yd[first // stride:first // stride + chunk_yd.size] = chunk_yd
        EX = np.ascontiguousarray(np.vstack([R, np.full(m + 1, s0)]).T)
        n_draws = m + 1 if final else m
        noise = o.noise_std * rng.standard_normal(n_draws) if o.noise_std > 0 else np.zeros(n_draws)
        status, w_prev = _kernel_continuous(
            mdl.Phi, mdl.gw, mdl.gf, mdl.gn, mdl.G0, mdl.G1, mdl.Jf, mdl.Phi_in, mdl.gf_in, mdl.gn_in, mdl.G0_in,
            mdl.G1_in, mdl.Jf_in, mdl.cs, mdl.ds, mdl.dsn, EX, noise, float(o.quantization), mdl.sys.C, Dex, dw, df,
            dn, z, w_prev, mode, phi, limit, h, k0, final, stride, Y, W)
        if status >= 0:
            break
    diverged_at = _diverged(report, status, h, scheme)
    t = np.arange(0, n_steps + 1, stride) * h            # the steps stored, k·h exactly as with every step
    method = (f"exact LTI discretisation (expm) on h = {h:g} s: reference first-order hold, switch value "
              f"held per step ({o.switch}), friction reversals located inside the step")
    return _result(report, t, yd, (*Y.T, W), diverged_at, method, h, None, stride * h)


def run_sampled(report: Report) -> SimResult:
    """Digital controller at ``Ts``, plant exact on ``h = Ts/M`` (see the module docstring)."""
    scheme, p, o = report.scheme, report.params, report.options
    Ts = o.Ts
    ref, x0, mode, phi, limit, rng = _setup(report)
    M = sub_steps(Ts, o.step)
    hh = Ts / M
    n_samples, stride = int(round(o.t_final / Ts)), stride_of(o.output_step, hh)
    cd = digital_controller(scheme, p, o.controller, o.digital)
    pl = sampled_plant(p, o.load, hh)
    R0 = ref(np.zeros(1))[:, 0]
    z0 = initial_state(scheme, p, x0, o.controller, R0)
    s0 = float(np.asarray(p.c) @ (R0[:3] - x0))
    rows = n_samples * M // stride + 1
    XP, OUT, W, F = np.full((rows, 3), np.nan), np.full((rows, cd.C.shape[0]), np.nan), np.full(rows, np.nan), \
        np.zeros(rows)
    xp, xc, status = x0.copy(), z0[3:].copy(), -1
    for k0, m in _chunks(n_samples):
        R = np.ascontiguousarray(ref(np.arange(k0, k0 + m) * Ts).T)
        noise = o.noise_std * rng.standard_normal(m) if o.noise_std > 0 else np.zeros(m)
        status = _kernel_sampled(pl.Phi, pl.gv, pl.gf, pl.Jf, cd.A, cd.B, cd.C, cd.D, cd.C[3].copy(), cd.D[3].copy(),
                                 R, noise, float(o.quantization), s0, xp, xc, M, mode, phi, limit, hh, k0,
                                 k0 + m == n_samples, stride, XP, OUT, W, F)
        if status >= 0:
            break
    diverged_at = _diverged(report, status, hh, f"{scheme} at Ts = {Ts:g} s", "sample time too long or ")
    t = np.arange(0, n_samples * M + 1, stride) * hh
    u, v, d_hat, s = OUT.T
    d = pl.sys.C[3] @ XP.T + pl.sys.D[3, 1] * F
    dig = o.digital
    sd = dig.sigma_discretisation if dig.sigma_discretisation not in (None, dig.discretisation) else None
    dd = (f", DOB {'held-command' if dig.dob_discretisation == 'held' else 'emulation'}"
          if schemes.get(scheme).has_dob else "")
    method = (f"digital controller ({dig.discretisation}" + (f", σ {sd}" if sd else "") + dd
              + f" at Ts = {Ts:g} s), plant exact on h = {hh:g} s")
    return _result(report, t, ref(t)[0], (*XP.T, u, v, d, d_hat, s, W), diverged_at, method, hh, float(Ts),
                   stride * hh)
