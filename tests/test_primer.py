"""ehdob_core.primer: the double-integrator sliding-mode simulator against closed forms and solve_ivp."""
from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from ehdob_core import primer as P


def _after(r, t0):
    return np.searchsorted(r.t, t0 + 1e-12)


# ----------------------------------------------------------------------------- reaching
@pytest.mark.parametrize("d", [-0.6, -0.2, 0.0, 0.3, 0.6])
@pytest.mark.parametrize("x0", [(1.0, 0.0), (-0.5, 1.5), (0.2, -2.0)])
def test_reaching_time_is_exact_and_within_the_bound(d, x0):
    c, q, D = 1.5, 1.0, 0.6
    r = P.simulate(x0, c=c, q=q, d=d, t_final=6.0, h=1e-3)
    s0 = c * x0[0] + x0[1]
    assert math.isclose(r.t_reach, P.reaching_time(s0, q, d), rel_tol=1e-9, abs_tol=1e-12)
    assert r.t_reach <= P.reaching_time_bound(s0, q, D) * (1 + 1e-12)
    # the reaching condition s ṡ ≤ -η|s| along the run, with ṡ from finite differences of the exact s
    i = _after(r, r.t_reach) - 1
    s, ds = r.s[:i], np.diff(r.s[: i + 1]) / r.settings["h"]
    assert np.all(s * ds <= -P.reaching_eta(q, D) * np.abs(s) + 1e-9)


def test_reaching_phase_matches_solve_ivp_with_an_event():
    c, q, d, x0 = 2.0, 1.0, 0.4, (1.0, 0.5)

    def rhs(t, x):
        return [x[1], -c * x[1] - q * np.sign(c * x[0] + x[1]) + d]

    hit = lambda t, x: c * x[0] + x[1]   # noqa: E731
    hit.terminal = True
    sol = solve_ivp(rhs, (0, 10), x0, events=hit, rtol=1e-11, atol=1e-12, method="LSODA")
    t_hit = sol.t_events[0][0]
    r = P.simulate(x0, c=c, q=q, d=d, t_final=6.0, h=1e-3)
    assert math.isclose(r.t_reach, t_hit, rel_tol=1e-7)
    i = _after(r, t_hit)                # first grid point on the surface
    # from there on the sliding motion x1' = -c x1; compare with the event state
    x1_hit = sol.y_events[0][0][0]
    assert math.isclose(r.x1[i], x1_hit * math.exp(-c * (r.t[i] - t_hit)), rel_tol=1e-6)


# ----------------------------------------------------------------------------- sliding
@pytest.mark.parametrize("d", [0.0, 0.5, lambda t: 0.8 * np.sin(7 * t)])
def test_sliding_motion_is_invariant_to_a_matched_disturbance(d):
    c, q = 1.0, 1.0
    r = P.simulate((1.0, 0.0), c=c, q=q, d=d, t_final=5.0, h=1e-3)
    i = _after(r, r.t_reach)
    assert np.all(r.s[i:] == 0.0)
    expected = P.sliding_motion(r.x1[i], c, r.t[i:] - r.t[i])
    np.testing.assert_allclose(r.x1[i:], expected, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(r.x2[i:], -c * r.x1[i:], rtol=1e-9, atol=1e-12)
    # the applied control is the equivalent control
    np.testing.assert_allclose(r.u[i:], P.equivalent_control(r.x2[i:], r.d[i:], c), atol=1e-9)


def test_unmatched_disturbance_shifts_the_sliding_motion():
    c, d_u = 2.0, 0.2
    r = P.simulate((1.0, 0.0), c=c, q=1.0, d_u=d_u, t_final=12.0, h=1e-3)
    assert np.all(r.s[_after(r, r.t_reach):] == 0.0)      # still sliding (|c d_u| < q) ...
    assert math.isclose(r.x1[-1], P.unmatched_offset(d_u, c), rel_tol=1e-6)   # ... but x1 ↛ 0


def test_disturbance_above_q_pushes_the_state_off_the_surface():
    q = 1.0
    r = P.simulate((1.0, 0.0), c=1.0, q=q, d=lambda t: 1.5 * np.sin(2 * t), t_final=4.0, h=1e-3)
    kinds = [k for _, k in r.events]
    assert "leave" in kinds
    off = np.abs(r.s) > 0
    assert np.all(np.abs(r.d[off & (r.t > r.t_reach + 1e-3)]) > 0) and off[_after(r, r.t_reach):].any()
    # it leaves only where |d| > q (the first leave time)
    t_leave = next(t for t, k in r.events if k == "leave")
    assert abs(1.5 * math.sin(2 * (t_leave - 1e-3))) >= q - 1e-2


# ----------------------------------------------------------------------------- boundary layer
def test_boundary_layer_steady_state_and_solve_ivp():
    c, q, phi, d = 1.0, 1.0, 0.2, 0.3
    r = P.simulate((1.0, 0.0), c=c, q=q, d=d, switch="sat", phi=phi, t_final=25.0, h=1e-3)
    b = P.boundary_layer_bound(phi, q, abs(d), c)
    assert math.isclose(r.s[-1], b["s"], rel_tol=1e-9)
    assert math.isclose(r.x1[-1], b["x1"], rel_tol=1e-8)
    assert np.all(np.abs(r.s[_after(r, r.t_reach):]) <= phi * (1 + 1e-12))
    # independent solve: the sat loop has a Lipschitz right-hand side
    sol = solve_ivp(lambda t, x: [x[1], -c * x[1] - q * np.clip((c * x[0] + x[1]) / phi, -1, 1) + d],
                    (0, 5.0), [1.0, 0.0], t_eval=r.t[r.t <= 5.0], rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(r.x1[: sol.t.size], sol.y[0], atol=1e-7)
    np.testing.assert_allclose(r.x2[: sol.t.size], sol.y[1], atol=1e-7)


def test_sinusoidal_disturbance_matches_solve_ivp_to_the_hold_error():
    """d held over h is the only approximation: the difference to a continuous d shrinks like h."""
    c, q, phi = 1.0, 1.0, 0.3
    dfun = lambda t: 0.5 * np.sin(3 * t)   # noqa: E731
    sol = solve_ivp(lambda t, x: [x[1], -c * x[1] - q * np.clip((c * x[0] + x[1]) / phi, -1, 1) + dfun(t)],
                    (0, 3.0), [1.0, 0.0], dense_output=True, rtol=1e-10, atol=1e-12)
    errs = []
    for h in (2e-3, 1e-3):
        r = P.simulate((1.0, 0.0), c=c, q=q, d=dfun, switch="sat", phi=phi, t_final=3.0, h=h)
        errs.append(np.abs(r.x1 - sol.sol(r.t)[0]).max())
    assert errs[1] < 0.6 * errs[0] and errs[1] < 1e-3


# ----------------------------------------------------------------------------- sampled relay
def test_sampled_relay_chatters_in_a_band_proportional_to_Ts():
    c, q, d = 1.0, 1.0, 0.3
    amp = {}
    for Ts in (0.02, 0.01, 0.005):
        r = P.simulate((1.0, 0.0), c=c, q=q, d=d, Ts=Ts, h=Ts / 4, t_final=6.0)
        late = np.abs(r.s[r.late(0.3)]).max()
        assert late <= P.quasi_sliding_band(q, abs(d), Ts) * (1 + c * Ts)
        amp[Ts] = late
        # the relay's average is the equivalent control
        u_eq = P.equivalent_control(r.x2, r.d, c)
        sl = r.late(0.3)
        assert abs(r.u[sl].mean() - u_eq[sl].mean()) < 2 * q * Ts / 0.3 / 6.0 + 0.05 * q
    assert 1.7 < amp[0.02] / amp[0.01] < 2.3 and 1.7 < amp[0.01] / amp[0.005] < 2.3


def test_sampled_loop_is_exact_between_samples():
    """With the control held, the plant step is the exact ZOH map of the double integrator."""
    Ts, c, q = 0.01, 1.0, 1.0
    r = P.simulate((1.0, -0.5), c=c, q=q, Ts=Ts, h=Ts, t_final=0.05)
    A = np.array([[0, 1], [0, 0.0]])
    x = np.array([1.0, -0.5])
    for k in range(5):
        u = -c * x[1] - q * np.sign(c * x[0] + x[1])
        E = expm(np.block([[A, np.array([[0], [1.0]])], [np.zeros((1, 3))]]) * Ts)
        x = E[:2, :2] @ x + E[:2, 2] * u
        assert np.allclose([r.x1[k + 1], r.x2[k + 1]], x, atol=1e-13)


# ----------------------------------------------------------------------------- integral surface
def test_integral_surface_has_no_reaching_phase():
    c, k = 1.0, (1.0, 2.0)
    x0 = np.array([1.0, 0.0])
    r = P.simulate(tuple(x0), c=c, q=1.0, d=0.5, surface="integral", k=k, t_final=5.0, h=1e-3)
    assert r.t_reach == 0.0 and np.all(r.s == 0.0)
    Acl = np.array([[0, 1.0], [0, 0]]) - np.outer([0, 1.0], k)
    idx = np.arange(0, r.t.size, 250)
    expected = np.array([expm(Acl * r.t[i]) @ x0 for i in idx])
    np.testing.assert_allclose(r.x1[idx], expected[:, 0], atol=1e-9)
    np.testing.assert_allclose(r.x2[idx], expected[:, 1], atol=1e-9)
    with pytest.raises(ValueError, match="Hurwitz"):
        P.simulate(tuple(x0), surface="integral", k=(-1.0, 2.0))


def test_integral_surface_relation_to_the_state():
    """s(t) of the simulator equals Eq. (9)'s formula evaluated on the simulated x (sampled, so s ≠ 0)."""
    c, k, Ts = 1.0, (1.0, 2.0), 0.01
    r = P.simulate((1.0, 0.0), c=c, q=1.0, d=0.3, surface="integral", k=k, Ts=Ts, h=Ts / 10, t_final=2.0)
    X = np.column_stack([r.x1, r.x2])
    row = P.integral_surface_gain(c, k)
    from scipy.integrate import cumulative_trapezoid
    integral = cumulative_trapezoid(X, r.t, axis=0, initial=0.0)
    s_formula = (X - X[0]) @ np.array([c, 1.0]) - integral @ row
    np.testing.assert_allclose(r.s, s_formula, atol=5e-5)
    assert np.abs(r.s).max() > 1e-3


# ----------------------------------------------------------------------------- eq and inputs
def test_equivalent_control_keeps_s_constant():
    r = P.simulate((1.0, 0.0), c=1.0, q=1.0, d=0.4, switch="eq", t_final=2.0)
    assert np.allclose(r.s, r.s[0]) and r.s[0] == 1.0


def test_bad_inputs():
    with pytest.raises(ValueError, match="q"):
        P.simulate(q=0.0)
    with pytest.raises(ValueError, match="multiple"):
        P.simulate(Ts=0.0015, h=1e-3)
    with pytest.raises(ValueError, match="phi"):
        P.simulate(phi=0.1)
    with pytest.raises(ValueError, match="phi"):
        P.simulate(switch="sat")
    with pytest.raises(ValueError, match="switch"):
        P.simulate(switch="sign")
    with pytest.raises(TypeError, match="d"):
        P.simulate(d="0.1")
    with pytest.raises(ValueError, match="q > D"):
        P.boundary_layer_bound(0.1, 1.0, 2.0, 1.0)
    assert P.reaching_time_bound(1.0, 1.0, 1.0) == math.inf


def test_frame_slider_html_is_self_contained():
    html = P.frame_slider_html([b"\x89PNG-a", b"\x89PNG-b"], ["a", "b"], caption="cap", axis_label="φ",
                               value_labels=["0.1", "0.2"], initial=1)
    assert 'data-ehdob-frames="2"' in html and 'type="range"' in html and "http" not in html
    with pytest.raises(ValueError):
        P.frame_slider_html([], [], caption="", axis_label="", value_labels=[])


def test_boundary_layer_slider_has_one_frame_per_width():
    layer = {phi: P.simulate((1.0, 0.0), switch="sat", phi=phi, Ts=0.01, h=0.0025, d=0.5, t_final=2.0)
             for phi in (0.05, 0.2)}
    html = P.boundary_layer_slider(layer, q=1.0, D=0.5, c=1.0, t_from=1.0)
    assert 'data-ehdob-frames="2"' in html and html.count("data:image/png;base64,") == 2 + 1   # + the first shown


def test_boundary_layer_slider_bundle_carries_the_initial_frame_as_an_image():
    import base64
    layer = {phi: P.simulate((1.0, 0.0), switch="sat", phi=phi, Ts=0.01, h=0.0025, d=0.5, t_final=2.0)
             for phi in (0.05, 0.2)}
    html = P.boundary_layer_slider(layer, q=1.0, D=0.5, c=1.0, t_from=1.0, initial=1)
    b = P.boundary_layer_slider(layer, q=1.0, D=0.5, c=1.0, t_from=1.0, initial=1, bundle=True)
    assert set(b) == {"text/html", "image/png", "text/plain"} and b["text/html"] == html
    png = base64.b64decode(b["image/png"])
    assert png.startswith(b"\x89PNG") and b["image/png"] in html      # the frame the slider shows first
