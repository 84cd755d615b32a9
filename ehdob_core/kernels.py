"""The compiled loops of the simulator (numba): fixed exact steps and the sign decisions.

:func:`run_continuous` propagates the whole discretised closed loop
(:func:`ehdob_core.model.continuous_model`) step by step;
:func:`run_sampled` runs a digital controller at its sample time with the
plant propagated exactly on sub-steps.  Both locate a friction reversal
(sgn(ẏ) changes) inside a step and switch the Coulomb term there.  The
matrices come from :mod:`ehdob_core.model` and :mod:`ehdob_core.sampled`; the
loops only multiply and decide.
"""
from __future__ import annotations

import numba
import numpy as np

__all__ = ["run_continuous", "run_sampled", "MODES"]

#: Switch realisations understood by the kernels: relay, boundary layer, equivalent control.
MODES = {"sgn": 0, "sat": 1, "eq": 2}


@numba.njit(cache=True, inline="always")
def _sgn(x):
    return 1.0 if x > 0.0 else (-1.0 if x < 0.0 else 0.0)


@numba.njit(cache=True, inline="always")
def _switch(s, mode, phi):
    if mode == 1:
        x = s / phi
        return 1.0 if x > 1.0 else (-1.0 if x < -1.0 else x)
    return _sgn(s)


@numba.njit(cache=True)
def _crossing_fraction(v0, a0, v1, a1, h):
    """Root in (0, 1) of the cubic Hermite interpolant of the velocity over one step.

    v0, v1 are ẏ at the step ends and a0, a1 the accelerations ÿ (its
    derivative), so the root locates the friction reversal to O(h⁴).
    """
    lo, hi = 0.0, 1.0
    flo = v0
    for _ in range(40):
        x = 0.5 * (lo + hi)
        x2 = x * x
        x3 = x2 * x
        fx = ((2 * x3 - 3 * x2 + 1) * v0 + (x3 - 2 * x2 + x) * h * a0
              + (-2 * x3 + 3 * x2) * v1 + (x3 - x2) * h * a1)
        if (fx > 0.0) == (flo > 0.0):
            lo, flo = x, fx
        else:
            hi = x
    return 0.5 * (lo + hi)


@numba.njit(cache=True)
def _split_gain(Jf, alpha, out):
    """Γ((1 − α)h) by linear interpolation of the fraction table."""
    x = (1.0 - alpha) * (Jf.shape[0] - 1)
    j = int(x)
    if j >= Jf.shape[0] - 1:
        j = Jf.shape[0] - 2
    r = x - j
    for i in range(out.shape[0]):
        out[i] = (1.0 - r) * Jf[j, i] + r * Jf[j + 1, i]


@numba.njit(cache=True, inline="always")
def _reverse_friction(zn, z, f, Jf, h, jf):
    """A reversal inside the step: switch the Coulomb term f = sgn(ẏ) where ẏ = 0 (states 1, 2 = ẏ, ÿ)."""
    alpha = _crossing_fraction(z[1], z[2], zn[1], zn[2], h)
    _split_gain(Jf, alpha, jf)
    for i in range(zn.shape[0]):
        zn[i] += -2.0 * f * jf[i]


@numba.njit(cache=True, inline="always")
def _equivalent_switch(zn, cs, ds, ex_next, csgw, s_noise):
    """w in [−1, 1] that makes s at the end of the step zero (ideal sliding, Eq. (17)).

    ``s_noise`` is the measurement error's share of s, taken as held.
    """
    sp = s_noise
    for j in range(ex_next.shape[0]):
        sp += ds[j] * ex_next[j]
    for i in range(zn.shape[0]):
        sp += cs[i] * zn[i]
    w = -sp / csgw
    return 1.0 if w > 1.0 else (-1.0 if w < -1.0 else w)


@numba.njit(cache=True, inline="always")
def _measurement_error(y, noise, qstep):
    """Measured minus true position: additive noise, then an encoder of resolution qstep."""
    ym = y + noise
    if qstep > 0.0:
        ym = qstep * np.floor(ym / qstep + 0.5)
    return ym - y


@numba.njit(cache=True, inline="always")
def _add_friction(zn, g, f):
    """zn += g·f; at rest (f = sgn(ẏ) = 0) f becomes the sign of the motion that follows."""
    if f == 0.0:
        f = _sgn(zn[1])
    for i in range(zn.shape[0]):
        zn[i] += g[i] * f
    return f


@numba.njit(cache=True, inline="always")
def _propagate(Phi, gn, G0, G1, EX, k, z, nk, zn):
    """zn = Φ z + g_n n_k + G0 ex_k + G1 ex_{k+1}: one exact step without the switch and friction inputs."""
    n, nx = z.shape[0], EX.shape[1]
    for i in range(n):
        acc = gn[i] * nk
        for j in range(nx):
            acc += G0[i, j] * EX[k, j] + G1[i, j] * EX[k + 1, j]
        for j in range(n):
            acc += Phi[i, j] * z[j]
        zn[i] = acc


@numba.njit(cache=True, inline="always")
def _switching_function(z, ex, cs, ds, dsn, nk):
    """s = cs·z + ds·ex + dsn·n (Eq. (9) in the loop's coordinates)."""
    s = dsn * nk
    for j in range(ex.shape[0]):
        s += ds[j] * ex[j]
    for i in range(z.shape[0]):
        s += cs[i] * z[i]
    return s


@numba.njit(cache=True, inline="always")
def _store_outputs(Y, k, Cout, Dex, dw, df, dn, z, ex, w, f, nk):
    """Y[k] = Cout z + Dex ex + dw w + df f + dn n: the outputs at t_k with the values applied from t_k."""
    for r in range(Cout.shape[0]):
        acc = dw[r] * w + df[r] * f + dn[r] * nk
        for j in range(ex.shape[0]):
            acc += Dex[r, j] * ex[j]
        for i in range(z.shape[0]):
            acc += Cout[r, i] * z[i]
        Y[k, r] = acc


@numba.njit(cache=True)
def run_continuous(Phi, gw, gf, gn, G0, G1, Jf, Phi_in, gf_in, gn_in, G0_in, G1_in, Jf_in, cs, ds, dsn, EX,
                   NOISE, qstep, Cout, Dex, dw, df, dn, z, w_prev, mode, phi, limit, h, k0, final, stride, Y, W):
    """Fixed exact steps z⁺ = Φ z + g_w w + g_f f + G0 ex_k + G1 ex_{k+1} over one chunk of the run.

    mode 0: w = sgn(s) held over the step; mode 1: sat(s/φ) — inside the
    layer the loop w = s/φ is linear and uses its own exact matrices
    (``*_in``); mode 2: the equivalent control (w such that s⁺ = 0, clipped
    to [−1, 1]).  f = sgn(ẏ) (state 1); when ẏ changes sign inside a step,
    the reversal is located and the Coulomb term switched there.
    n_k = position measurement error (NOISE[k] plus the quantisation error
    of an encoder with step ``qstep`` if > 0), held over the step.

    The chunk holds the steps k0 … k0 + m − 1 (EX: m + 1 rows, the reference
    and s0 at their start and the end of the last; NOISE: m rows, m + 1 if
    ``final``, which also computes the outputs at the run's last instant).
    ``z`` (the state at step k0) is advanced in place.  The outputs
    Cout z + Dex ex + dw w + df f + dn n at step k are stored in
    Y[k // stride] (and w in W) when k is a multiple of ``stride``.
    Returns (status, w_prev): the step at which |y| exceeded ``limit`` (or
    −1), and the last switch value.
    """
    m, n = EX.shape[0] - 1, z.shape[0]
    csgw = 0.0
    for i in range(n):
        csgw += cs[i] * gw[i]
    zn, jf = np.empty(n), np.empty(n)
    for kk in range(m + 1 if final else m):
        k = k0 + kk
        f = _sgn(z[1])
        nk = _measurement_error(z[0], NOISE[kk], qstep)
        s = _switching_function(z, EX[kk], cs, ds, dsn, nk)
        inside = mode == 1 and abs(s) < phi
        last = final and kk == m
        f_done = False
        if inside:
            w = s / phi
            if not last:
                _propagate(Phi_in, gn_in, G0_in, G1_in, EX, kk, z, nk, zn)
                f = _add_friction(zn, gf_in, f)
        elif last:
            w = w_prev if mode == 2 else _switch(s, mode, phi)
        else:
            _propagate(Phi, gn, G0, G1, EX, kk, z, nk, zn)
            f = _add_friction(zn, gf, f)
            if mode == 2:
                w = _equivalent_switch(zn, cs, ds, EX[kk + 1], csgw, dsn * nk)
                # locate a reversal first, so that the chosen w accounts for it (s⁺ = 0 exactly)
                if f != 0.0 and _sgn(zn[1] + gw[1] * w) == -f:
                    alpha = _crossing_fraction(z[1], z[2], zn[1] + gw[1] * w, zn[2] + gw[2] * w, h)
                    _split_gain(Jf, alpha, jf)
                    for i in range(n):
                        zn[i] += -2.0 * f * jf[i]
                    f_done = True
                    w = _equivalent_switch(zn, cs, ds, EX[kk + 1], csgw, dsn * nk)
            else:
                w = _switch(s, mode, phi)
            for i in range(n):
                zn[i] += gw[i] * w
        if k % stride == 0:
            _store_outputs(Y, k // stride, Cout, Dex, dw, df, dn, z, EX[kk], w, f, nk)
            W[k // stride] = w
        w_prev = w
        if last:
            break
        if f != 0.0 and not f_done and _sgn(zn[1]) == -f:
            _reverse_friction(zn, z, f, Jf_in if inside else Jf, h, jf)
        for i in range(n):
            z[i] = zn[i]
        if not (abs(z[0]) < limit):
            return k + 1, w_prev
    return -1, w_prev


@numba.njit(cache=True, inline="always")
def _affine(M, x, N, u, out):
    """out = M x + N u (a digital controller's outputs or its next state)."""
    for r in range(M.shape[0]):
        acc = 0.0
        for i in range(x.shape[0]):
            acc += M[r, i] * x[i]
        for i in range(u.shape[0]):
            acc += N[r, i] * u[i]
        out[r] = acc


@numba.njit(cache=True, inline="always")
def _controller_sample(xc, inp, Cc, Dc, cs, ds, mode, phi, out):
    """The digital controller's outputs at a sample (u, v, d̂, s) and its switch value w (inp[7])."""
    s = 0.0
    for i in range(xc.shape[0]):
        s += cs[i] * xc[i]
    for i in range(inp.shape[0]):
        s += ds[i] * inp[i]
    w = _switch(s, mode, phi)
    inp[7] = w
    _affine(Cc, xc, Dc, inp, out)
    return w


@numba.njit(cache=True, inline="always")
def _controller_update(Phi_c, Gc, xc, inp, xcn):
    """xc ← Φ_c xc + G_c inp (the digital controller's state update)."""
    _affine(Phi_c, xc, Gc, inp, xcn)
    for r in range(xc.shape[0]):
        xc[r] = xcn[r]


@numba.njit(cache=True, inline="always")
def _plant_substep(Phi_p, gv, gf, Jf, xp, v, h, xn, jf):
    """One exact plant step with the held v and the Coulomb sign (reversal located); returns the sign used."""
    f = _sgn(xp[1])
    for r in range(xp.shape[0]):
        acc = gv[r] * v
        for i in range(xp.shape[0]):
            acc += Phi_p[r, i] * xp[i]
        xn[r] = acc
    if f == 0.0:
        f = _sgn(xn[1])      # at rest: the sign of the motion that follows
    for r in range(xp.shape[0]):
        xn[r] += gf[r] * f
    if f != 0.0 and _sgn(xn[1]) == -f:
        _reverse_friction(xn, xp, f, Jf, h, jf)
    for r in range(xp.shape[0]):
        xp[r] = xn[r]
    return f


@numba.njit(cache=True, inline="always")
def _store_sample(row, xp, out, w, f, XP, OUT, W, F):
    for r in range(xp.shape[0]):
        XP[row, r] = xp[r]
    for r in range(out.shape[0]):
        OUT[row, r] = out[r]
    W[row], F[row] = w, f


@numba.njit(cache=True)
def run_sampled(Phi_p, gv, gf, Jf, Phi_c, Gc, Cc, Dc, cs, ds, R, NOISE, qstep, s0, xp, xc, M, mode, phi,
                limit, h, k0, final, stride, XP, OUT, W, F):
    """Digital controller at Ts over one chunk of samples, plant propagated exactly on h = Ts/M.

    Controller inputs at sample k (:data:`ehdob_core.gsmc.CONTROLLER_INPUTS`):
    the measured position and the plant's ẏ, ÿ, the reference R[k − k0], the
    switch value w = switch(s_k) and s0.  The chunk holds the samples k0 …
    k0 + len(R) − 1; ``xp`` and ``xc`` (plant and controller states) are
    advanced in place.  At every sub-step j that is a multiple of ``stride``
    the row j // stride of XP (plant state at j), OUT (controller outputs of
    the sample j falls in), W (its switch value) and F (the Coulomb sign over
    the sub-step) is stored; with ``final`` also the run's last instant.
    Returns the sub-step at which |y| exceeded ``limit``, or −1.
    """
    n_chunk, npl = R.shape[0], xp.shape[0]
    inp, xn, xcn, jf = np.zeros(Gc.shape[1]), np.empty(npl), np.empty(xc.shape[0]), np.empty(npl)
    out = np.empty(Cc.shape[0])
    w, f = 0.0, 0.0
    for kk in range(n_chunk):
        k = k0 + kk
        inp[0] = xp[0] + _measurement_error(xp[0], NOISE[kk], qstep)
        inp[1], inp[2] = xp[1], xp[2]
        for i in range(4):
            inp[3 + i] = R[kk, i]
        inp[7], inp[8] = 0.0, s0
        w = _controller_sample(xc, inp, Cc, Dc, cs, ds, mode, phi, out)
        v = out[1]
        _controller_update(Phi_c, Gc, xc, inp, xcn)
        for m in range(M):
            j = k * M + m
            stored = j % stride == 0
            if stored:                 # the state at the start of the sub-step, then its Coulomb sign
                _store_sample(j // stride, xp, out, w, 0.0, XP, OUT, W, F)
            f = _plant_substep(Phi_p, gv, gf, Jf, xp, v, h, xn, jf)
            if stored:
                F[j // stride] = f
            if not (abs(xp[0]) < limit):
                if (j + 1) % stride == 0:
                    _store_sample((j + 1) // stride, xp, out, w, 0.0, XP, OUT, W, F)
                return j + 1
    j_end = (k0 + n_chunk) * M
    if final and j_end % stride == 0:   # the run's last instant, with the last sample's outputs
        _store_sample(j_end // stride, xp, out, w, f, XP, OUT, W, F)
    return -1


