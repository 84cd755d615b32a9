"""Helpers of the figure tests (tests/test_figures_*.py); conftest.py closes their figures after each test."""
from __future__ import annotations

import matplotlib.colors as mcolors


def legend_texts(obj) -> list[str]:
    """The labels of a legend, in order: ``obj`` is the legend or the axes that has it."""
    legend = obj.get_legend() if hasattr(obj, "get_legend") else obj
    return [t.get_text() for t in legend.get_texts()]


def same_color(a, b) -> bool:
    """True when two matplotlib colour specifications are the same colour."""
    return mcolors.to_rgba(a) == mcolors.to_rgba(b)
