"""The digital DOB sees the command it applied (issue 14, section 1).

An independent digital loop, written here from the difference equations —
plant and loads from the paper's numbers, ZOH matrices from
``scipy.linalg.expm`` (no ``control.sample_system``, no package assembly
code), Q and Q·G_n⁻¹ realised separately in controllable canonical form, the
PID integrator and the GSMC's σ as forward sums — is compared with
``eh.simulate(..., Ts=...)`` at the sampling instants.  Linear loads only (no
Coulomb friction), so that between samples the plant is LTI and its ZOH
propagation over one sample is exact.
"""
import numpy as np
import pytest
import scipy.linalg

import ehdob_core as eh
from ehdob_core.params import PAPER
from ehdob_core.simulate import sampled_controller

TOL_DEG = 1e-6


def zoh(A, B, T):
    """Φ = e^{AT}, Γ = ∫₀ᵀ e^{Aσ}dσ B from one block exponential."""
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A, B
    E = scipy.linalg.expm(M * T)
    return E[:n, :n], E[:n, n:]


def canonical(num, den):
    """Controllable canonical realisation (A, b, c, d) of the proper num/den."""
    den = np.asarray(den, float)
    num = np.concatenate([np.zeros(len(den) - len(num)), np.asarray(num, float)]) / den[0]
    a = den / den[0]
    n = len(a) - 1
    A = np.zeros((n, n))
    A[:-1, 1:] = np.eye(n - 1)
    A[-1] = -a[:0:-1]
    b = np.zeros((n, 1))
    b[-1] = 1.0
    d = num[0]
    c = (num[1:] - d * a[1:])[::-1]
    return A, b, c, d


def independent_digital_loop(scheme, p, Ts, n_samples, phi=None):
    """y_k, v_k, d̂_k of the digital loop with the held-command DOB (ZOH), load = linear."""
    K, w, xi = p.plant
    A = np.array([[0, 1, 0], [0, 0, 1], [0, -w**2, -2 * xi * w]])
    b = np.array([[0.0], [0.0], [K * w**2]])
    l = np.array([p.K_p, p.K_d, p.J]) * np.pi / 180 / p.K_t        # d = −l·x, angles per rad
    Phi_p, Gam_p = zoh(A - b @ l[None, :], b, Ts)
    tau = p.tau
    den_q = np.polymul(np.polymul([tau, 1], [tau, 1]), np.polymul([tau, 1], [tau, 1]))
    Kn, wn, xin = p.nominal
    Aq, bq, cq, dq = canonical([4 * tau, 1], den_q)                                       # Q
    Ag, bg, cg, dg = canonical(np.polymul([4 * tau, 1], [1 / wn**2, 2 * xin / wn, 1, 0]), Kn * den_q)  # Q G_n⁻¹
    assert dq == 0
    Phi_q, Gam_q = zoh(Aq, bq, Ts)
    Phi_g, Gam_g = zoh(Ag, bg, Ts)
    An = np.array([[0, 1, 0], [0, 0, 1], [0, -wn**2, -2 * xin * wn]])
    bn = np.array([0, 0, Kn * wn**2])
    c, k = np.array(p.c), np.array(p.k)
    g = c @ (An - np.outer(bn, k))
    f = np.array([1 / Kn, 2 * xin / (Kn * wn), 1 / (Kn * wn**2)])
    Am, wr = p.amplitude, 2 * np.pi * p.frequency

    def ref(t):
        return np.array([Am * np.sin(wr * t), Am * wr * np.cos(wr * t), -Am * wr**2 * np.sin(wr * t),
                         -Am * wr**3 * np.cos(wr * t)])

    x = np.array(p.x0, float)
    xq = np.zeros(Aq.shape[0])                                    # Q at rest with v = 0
    xg = -np.linalg.solve(Ag, bg[:, 0] * x[0])                    # Q G_n⁻¹ at rest at y(0)
    integ = 0.0                                                   # ∫e (PID) or σ (GSMC)
    s0 = c @ (ref(0.0)[:3] - x)
    ys, vs, dhs = [], [], []
    for kk in range(n_samples):
        r = ref(kk * Ts)
        xe = r[:3] - x
        if scheme == "pid+dob":
            u = p.k_p * xe[0] + p.k_i * integ + p.k_d * xe[1]
            integ += Ts * xe[0]
        else:
            s = c @ xe - integ - s0
            sw = np.sign(s) if phi is None else np.clip(s / phi, -1, 1)
            u = k @ xe + p.q * sw + f @ r[1:]
            integ += Ts * (g @ xe)
        d_hat = (cg @ xg + dg * x[0]) - cq @ xq                   # Q(G_n⁻¹ y − v): no v_k term
        v = u - d_hat                                              # Eq. (19), the command applied
        ys.append(x[0]), vs.append(v), dhs.append(d_hat)
        xq = Phi_q @ xq + Gam_q[:, 0] * v                          # the DOB sees the held v_k ...
        xg = Phi_g @ xg + Gam_g[:, 0] * x[0]
        x = Phi_p @ x + Gam_p[:, 0] * v                            # ... that the plant receives
    return np.array(ys), np.array(vs), np.array(dhs)


CASES = [("pid+dob", 1e-3, {}), ("pid+dob", 2e-4, {}), ("dob+gsmc", 5e-5, dict(switch="sat", phi=10.0)),
         ("dob+gsmc", 5e-5, {})]


@pytest.mark.parametrize("scheme,Ts,kw", CASES)
def test_held_command_dob_equals_the_difference_equations(scheme, Ts, kw):
    r = eh.simulate(scheme, 1.0, Ts=Ts, load="linear", **kw)
    M = int(round(Ts / r.h))
    n = int(round(1.0 / Ts))
    y, v, d_hat = independent_digital_loop(scheme, PAPER, Ts, n, kw.get("phi"))
    assert np.max(np.abs(r.y[::M][:n] - y)) < TOL_DEG
    assert np.max(np.abs(r.v[::M][:n] - v)) < 1e-6 * max(1.0, np.max(np.abs(v)))
    assert np.max(np.abs(r.d_hat[::M][:n] - d_hat)) < 1e-6 * max(1.0, np.max(np.abs(d_hat)))
    assert np.ptp(y) > 15                                          # a real tracking run


def test_the_cross_check_can_fail_the_emulated_dob_is_another_loop():
    Ts = 1e-3
    r = eh.simulate("pid+dob", 1.0, Ts=Ts, load="linear", dob_discretisation="emulation")
    y, _, _ = independent_digital_loop("pid+dob", PAPER, Ts, 1000)
    assert np.max(np.abs(r.y[::int(round(Ts / r.h))][:1000] - y)) > 1e3 * TOL_DEG


def test_a_slow_digital_dob_is_no_better_than_the_continuous_one():
    # the emulation's warning sign (issue 14): its 1 kHz PID+DOB tracked better than the continuous one
    cont = eh.simulate("pid+dob", 2.0).rms(1, 2)
    held = eh.simulate("pid+dob", 2.0, Ts=1e-3).rms(1, 2)
    emul = eh.simulate("pid+dob", 2.0, Ts=1e-3, dob_discretisation="emulation").rms(1, 2)
    assert held > cont > emul


def test_tustin_dob_has_a_direct_term_and_its_algebraic_loop_is_solved():
    Ts = 1e-4
    ctrl = sampled_controller("pid+dob", Ts, discretisation="tustin")
    emul = sampled_controller("pid+dob", Ts, discretisation="tustin",
                                                         dob_discretisation="emulation")
    # a substitution rule s -> 2/Ts (z-1)/(z+1) commutes with the interconnection: the two constructions
    # are the same controller (same transfer function from every input to v)
    for sysd in (ctrl, emul):
        assert sysd.dt == Ts
    zs = np.exp(1j * np.linspace(0.1, 3.0, 7))
    H1 = np.array([ctrl(z)[1] for z in zs])
    H2 = np.array([emul(z)[1] for z in zs])
    np.testing.assert_allclose(H1, H2, rtol=1e-7, atol=1e-9)
    # whereas the ZOH constructions differ
    zc = sampled_controller("pid+dob", Ts)
    ze = sampled_controller("pid+dob", Ts, dob_discretisation="emulation")
    assert np.max(np.abs(np.array([zc(z)[1] for z in zs]) - np.array([ze(z)[1] for z in zs]))) > 1e-6
    # Tustin's direct term of the Q-channel, -Q(2/Ts), enters v_k = (u_k - a_k)/(1 + D_v)
    r = eh.simulate("pid+dob", 0.5, Ts=Ts, discretisation="tustin")
    np.testing.assert_allclose(r.v, r.u - r.d_hat, atol=1e-9)


def test_dob_discretisation_is_validated_and_recorded():
    with pytest.raises(ValueError, match="dob_discretisation must be one of"):
        eh.simulate("pid+dob", 0.1, Ts=1e-3, dob_discretisation="exact")
    r = eh.simulate("pid+dob", 0.1, Ts=1e-3)
    assert r.options["dob_discretisation"] == "held" and "held-command" in r.method
    assert "emulation" in eh.simulate("pid+dob", 0.1, Ts=1e-3, dob_discretisation="emulation").method


@pytest.mark.parametrize("scheme", ["pid+dob", "dob+gsmc"])
def test_held_command_loop_equals_python_controls_discrete_interconnect(scheme):
    # the same digital loop built with python-control: outer controller and DOB sampled apart, v = u - d_hat
    # closed by control.interconnect in discrete time (the ZOH DOB has no direct term in v: no algebraic loop)
    import control as ct
    from ehdob_core import dob, model, plant
    from ehdob_core.options import ControllerOptions
    Ts = 1e-4
    outer = model.outer_block(scheme, PAPER, ControllerOptions())
    outer = ct.ss(outer.A, outer.B, outer.C[[0, 3]], outer.D[[0, 3]], inputs=outer.input_labels,
                  outputs=["u", "s"], states=outer.state_labels, name="outer")
    blocks = [ct.sample_system(plant.plant_ss(PAPER), Ts), ct.sample_system(outer, Ts),
              ct.sample_system(dob.dob_ss(PAPER), Ts), ct.summing_junction(["u", "-d_hat"], "v", dt=Ts)]
    loop = ct.interconnect(blocks, inplist=["yd", "yd1", "yd2", "yd3", "s0", "w", "fric"], outlist=["y"],
                           check_unused=False)
    z = np.linalg.eigvals(model.stability_matrix(loop.A, loop.state_labels))
    rho = float(np.max(np.abs(z)))
    assert rho == pytest.approx(eh.sampled_spectral_radius(scheme, Ts), rel=1e-12)

    def distance(a, b):       # the worst-matched eigenvalue of b, relative
        return max(np.min(np.abs(a - x)) / abs(x) for x in b)
    assert distance(z, eh.sampled_poles(scheme, Ts)) < 1e-7
    assert distance(z, eh.sampled_poles(scheme, Ts, dob_discretisation="emulation")) > 1e-5
