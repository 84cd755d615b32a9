"""An independent closed-loop model integrated with scipy's solve_ivp (tests only).

Written from the paper's equations directly — plant Eq. (1), loads Eq. (2)
with the book's conventions, PID of Sec. 4, DOB d̂ = Q(G_n⁻¹y − v) from Q and
QG_n⁻¹ realised separately by python-control, GSMC Eqs. (9)-(10) with
sat(s/φ) — sharing no assembly code with ``ehdob_core.simulate``.  Coulomb
friction is handled exactly by event location at ẏ = 0.
"""
import numpy as np
import control as ct
from scipy.integrate import solve_ivp

DEG2RAD = np.pi / 180


def _realise(num, den):
    S = ct.ss(ct.tf(num, den))
    return S.A, S.B[:, 0], S.C[0], S.D[0, 0]


def ivp_simulate(scheme, p, t_eval, phi=None, load="paper", rtol=1e-10, atol=1e-10):
    K, wh, xi = p.plant
    A = np.array([[0, 1, 0], [0, 0, 1], [0, -wh**2, -2 * xi * wh]])
    b = np.array([0, 0, K * wh**2])
    lin = np.array([p.K_p, p.K_d, p.J]) * DEG2RAD / p.K_t if load in ("paper", "linear") else np.zeros(3)
    Mf = p.M_f0 / p.K_t if load in ("paper", "friction") else 0.0
    Am, fr = p.amplitude, p.frequency
    wr = 2 * np.pi * fr

    def ref(t):
        return np.array([Am * np.sin(wr * t), Am * wr * np.cos(wr * t), -Am * wr**2 * np.sin(wr * t),
                         -Am * wr**3 * np.cos(wr * t)])

    tau = p.tau
    den_q = np.polymul(np.polymul([tau, 1], [tau, 1]), np.polymul([tau, 1], [tau, 1]))
    Kn, wn, xin = p.nominal
    gn_den = [1 / wn**2, 2 * xin / wn, 1, 0]
    Aq, Bq, Cq, Dq = _realise([4 * tau, 1], den_q)                                   # Q
    Ag, Bg, Cg, Dg = _realise(np.polymul([4 * tau, 1], gn_den), Kn * den_q)         # Q·G_n⁻¹
    has_dob = "dob" in scheme
    nq = Aq.shape[0]
    An = np.array([[0, 1, 0], [0, 0, 1], [0, -wn**2, -2 * xin * wn]])
    bn = np.array([0, 0, Kn * wn**2])
    c, k = np.array(p.c), np.array(p.k)
    g = c @ (An - np.outer(bn, k))
    f = np.array([1 / Kn, 2 * xin / (Kn * wn), 1 / (Kn * wn**2)])
    x0 = np.array(p.x0, float)
    r0 = ref(0.0)
    s_off = c @ (r0[:3] - x0)

    # state: plant(3), integrator(1: ∫e or σ), Q-filter(nq), QG⁻¹(nq)
    def controller(t, z):
        x, integ = z[:3], z[3]
        r = ref(t)
        xe = r[:3] - x
        if scheme.startswith("pid"):
            u = p.k_p * xe[0] + p.k_i * integ + p.k_d * xe[1]
            dinteg, s = xe[0], None
        else:
            s = c @ xe - integ - s_off
            u = k @ xe + p.q * np.clip(s / phi, -1, 1) + f @ r[1:]
            dinteg = g @ xe
        if has_dob:
            zq, zg = z[4:4 + nq], z[4 + nq:]
            dhat = (Cg @ zg + Dg * x[0]) - Cq @ zq        # Dq = 0 (Q strictly proper)
            v = u - dhat
        else:
            v, dhat = u, 0.0
        return v, dinteg, dhat

    def rhs(t, z, fsign):
        x = z[:3]
        v, dinteg, _ = controller(t, z)
        d = -lin @ x - Mf * fsign
        dz = [A @ x + b * (v + d), [dinteg]]
        if has_dob:
            dz += [Aq @ z[4:4 + nq] + Bq * v, Ag @ z[4 + nq:] + Bg * x[0]]
        return np.concatenate(dz)

    z = np.concatenate([x0, [0.0]] + ([np.zeros(nq), -np.linalg.solve(Ag, Bg * x0[0])] if has_dob else []))
    # direction of motion at rest: sign of the input that is about to accelerate
    v0, _, _ = controller(0.0, z)
    fsign = np.sign(x0[1]) if x0[1] != 0 else np.sign(v0 - lin @ x0)
    t, T_end = 0.0, t_eval[-1]
    ts, ys = [], []
    while t < T_end:
        ev = lambda tt, zz, fs=fsign: zz[1]
        ev.terminal, ev.direction = True, -fsign
        te = t_eval[(t_eval >= t) & (t_eval <= T_end)]
        sol = solve_ivp(rhs, (t, T_end), z, method="DOP853", rtol=rtol, atol=atol, args=(fsign,),
                        events=ev if Mf > 0 else None, dense_output=True)
        t_stop = sol.t[-1]
        keep = te[te <= t_stop]
        if keep.size:
            ts.append(keep)
            ys.append(sol.sol(keep)[0])
        z = sol.y[:, -1]
        if sol.status == 1:   # reversal: the friction sign flips with the motion
            z[1] = 0.0
            fsign = -fsign
            t_eval = t_eval[t_eval > t_stop]
        t = t_stop
    return np.concatenate(ts), np.concatenate(ys)
