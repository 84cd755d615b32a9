"""What the better-gains, chattering and measuring chapters added to the package.

Each function against theory or an independent computation.
"""
import numpy as np
import pytest
import scipy.optimize

import ehdob_core as eh
from ehdob_core import analysis as an, chapter, gsmc
from ehdob_core.params import PAPER


def _pid_characteristic_polynomial(N, p=PAPER):
    # 1 + C G_p = 0 without loads, C = k_p + k_i/s + k_d N s/(s + N), G_p of Eq. (1), written out by hand
    w, xi, K = p.omega_h, p.xi_h, p.K_a
    left = np.polymul(np.polymul([1.0, 0.0], [1.0, N]), [1.0, 2 * xi * w, w * w, 0.0])     # s (s + N) s (s² + ...)
    num = np.polyadd(np.polyadd(p.k_p * np.array([1.0, N, 0.0]), p.k_i * np.array([0.0, 1.0, N])),
                     p.k_d * N * np.array([1.0, 0.0, 0.0]))
    return np.polyadd(left, K * w * w * num)


def test_filtered_derivative_limit_is_the_root_of_the_characteristic_polynomial():
    def max_re(log_n):
        return np.max(np.roots(_pid_characteristic_polynomial(np.exp(log_n))).real)
    independent = np.exp(scipy.optimize.brentq(max_re, np.log(100.0), np.log(1e4), xtol=1e-10))
    assert an.filtered_derivative_limit("pid", load="none") == pytest.approx(independent, rel=1e-5)


def test_simulate_refuses_a_derivative_filter_below_the_limit():
    n_star = an.filtered_derivative_limit("pid")
    with pytest.raises(ValueError, match="unstable"):
        eh.simulate("pid", 0.01, derivative="filtered", N=0.99 * n_star)
    assert np.all(np.isfinite(eh.simulate("pid", 0.01, derivative="filtered", N=1.01 * n_star).y))
    with pytest.raises(ValueError, match="outer controller"):
        an.filtered_derivative_limit("dob+gsmc")


def test_gain_design_metrics_of_three_equal_poles():
    w0 = 150.0
    m = an.gain_design_metrics(gsmc.equal_pole_gain(PAPER, w0))
    K, w, xi = PAPER.nominal
    assert m["slowest"] == pytest.approx(w0, rel=1e-4)                 # a triple root: split by ~eps^(1/3)
    assert m["k3"] == pytest.approx((3 * w0 - 2 * xi * w) / (K * w * w), rel=1e-12)
    # the digital chapter's rule T_c ≈ 2/(K_a ω_h² k3), an independent estimate
    assert m["Tc"] == pytest.approx(2 / (PAPER.K_a * PAPER.omega_h**2 * m["k3"]), rel=0.05)
    # the peak of |v| over the run is at least the closed-form v(0)
    assert m["peak_v"] >= abs(gsmc.initial_control(PAPER, gsmc.equal_pole_gain(PAPER, w0))) * (1 - 1e-9)
    with pytest.raises(ValueError, match="three entries"):
        an.gain_design_metrics((1.0, 2.0))


def test_table_markdown_and_html():
    t = chapter.table(["scheme", "RMS | deg"], [["pid", "1.420"], ["a|b", 2]])
    md = t._repr_markdown_()
    assert md.splitlines()[:2] == ["| scheme | RMS \\| deg |", "|:---|---:|"]
    html = t._repr_html_()
    assert html.count("<tr>") == 3 and ">1.420</td>" in html and "text-align:right" in html
    assert ">a|b</td>" in html and "padding" in html                    # one cell; padded
    assert chapter.table(["a", "b"], [["x", "y"]], align="rl")._repr_markdown_().splitlines()[1] == "|---:|:---|"
    with pytest.raises(ValueError, match="row 1 has 1"):
        chapter.table(["a", "b"], [["x", "y"], ["z"]])
    with pytest.raises(ValueError, match="align"):
        chapter.table(["a", "b"], [["x", "y"]], align="c")
