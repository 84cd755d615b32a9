"""The chattering-versus-accuracy chapter's figures (ehdob_core.figures.chattering) on synthetic sweeps."""
from __future__ import annotations

import matplotlib.colors as mcolors
import numpy as np
import pytest
from matplotlib.figure import Figure

from ehdob_core.figures import chattering as figs

from figure_support import legend_texts

PHIS = np.logspace(-4, 4, 9)


def sweep(scale):
    rms = scale * (1 + PHIS / 100)
    tv = 1e3 / (1 + PHIS)
    return np.column_stack([rms, tv])


CURVE = {"A": sweep(0.1), "B": sweep(0.05)}
REFS = {n: {"sgn": (0.1 * f, 1e3), "eq": (0.1 * f, 2.0), "q = 0": (0.5 * f, 1.0)} for n, f in (("A", 1), ("B", 0.5))}


def test_phi_sweep_two_panels_relative_accuracy():
    fig = figs.phi_sweep(PHIS, CURVE, REFS, 30.0)
    assert isinstance(fig, Figure) and len(fig.axes) == 2
    top, bottom = fig.axes
    assert top.get_xscale() == top.get_yscale() == "log" and bottom.get_yscale() == "linear"
    np.testing.assert_allclose(top.lines[0].get_xydata(), np.column_stack([PHIS, CURVE["A"][:, 1]]))
    np.testing.assert_allclose(bottom.lines[0].get_ydata(), CURVE["A"][:, 0] / REFS["A"]["sgn"][0])
    assert mcolors.to_rgba(top.lines[0].get_color()) == mcolors.to_rgba("C0")
    assert [ln.get_xdata()[0] for ln in top.lines if ln.get_linestyle() == ":"] == [30.0]
    assert legend_texts(top) == ["sat, scenario A", "sgn (A)", "eq (A)", "q = 0 (A)",
                                 "sat, scenario B", "sgn (B)", "eq (B)", "q = 0 (B)"]
    assert "[deg]" in bottom.get_xlabel() and top.get_ylabel() == "total variation of v, 1-2 s [V]"


def test_tradeoff_curves_markers_andlegend_texts():
    fig = figs.tradeoff(PHIS, CURVE, REFS)
    assert len(fig.axes) == 2
    for ax, name in zip(fig.axes, "AB"):
        assert ax.get_xscale() == "log"
        np.testing.assert_allclose(ax.lines[0].get_xydata(), CURVE[name][:, ::-1])
        assert [ln.get_marker() for ln in ax.lines[1:]] == ["o", "D", "s"]
        assert legend_texts(ax) == ["sat($s/\\varphi$)", "sgn", "eq", "q = 0"]
        assert [t.get_text() for t in ax.texts] == [f"$\\varphi = 10^{{{e}}}$" for e in (-4, -2, 0, 2, 4)]
        assert "[deg]" in ax.get_ylabel() and "[V]" in ax.get_xlabel()


def test_digital_layer():
    grid = np.logspace(-2, 4, 7)
    dig = {n: dict(Ts=Ts, grid=grid, vals=np.column_stack([0.1 + 0 * grid, 1e4 / (1 + grid)]), sgn=(0.1, 5e3),
                   phi_c=3.0) for n, Ts in (("A", 1e-4), ("B", 1e-3))}
    fig = figs.digital_layer(dig, PHIS, CURVE)
    assert len(fig.axes) == 2
    for ax, name in zip(fig.axes, "AB"):
        assert ax.get_xscale() == ax.get_yscale() == "log"
        np.testing.assert_allclose(ax.lines[0].get_xydata(), np.column_stack([grid, dig[name]["vals"][:, 1]]))
        np.testing.assert_allclose(ax.lines[1].get_ydata(), CURVE[name][:, 1])
        assert ax.lines[2].get_ydata()[0] == 5e3 and ax.lines[3].get_xdata()[0] == 3.0
        assert ax.get_title() == f"scenario {name}" and ax.get_xlabel() == figs.PHI_LABEL
    assert legend_texts(fig.axes[1])[0] == "sat, digital, $T_s$ = 1 ms"


@pytest.mark.parametrize("name", ["sgn", "eq", "q = 0"])
def test_reference_style_names_every_reference(name):
    colour, marker = figs.REFERENCE_STYLE[name]
    assert mcolors.is_color_like(colour) and marker in "oDs"
