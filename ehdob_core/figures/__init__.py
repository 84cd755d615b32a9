"""The book's figures: one module per chapter, one tested function per figure.

A chapter computes with the package and narrates; the drawing of its figures
lives here, so that every figure of the book is drawn by code the tests run.
A chapter cell that shows a figure is one call and ``plt.show()``::

    from ehdob_core.figures import digital as figs
    figs.spectral_radius_vs_Ts(Ts_grid, rho, Tc)
    plt.show()

Rules of the modules below (the tests check them):

* a figure function draws what it is given (arrays, :class:`~ehdob_core.results.SimResult`
  objects, dicts of them); it does not simulate, so it can be tested on
  small synthetic data;
* it returns the :class:`matplotlib.figure.Figure` it drew (``plt.subplots``,
  so a chapter's inline backend shows it), laid out by the layout it declares
  where it creates the figure (``layout="tight"``: applied at every draw, so
  the figure is laid out at the dpi it is saved at);
* colours, line styles and labels of the schemes come from
  :mod:`ehdob_core.plotting` (the registry), the book's fonts from
  :data:`ehdob_core.chapter.BOOK_RC`;
* the docstring names the chapter's figure (``Fig. 7.1``) and what is drawn.

Modules: one per chapter, named after it (``plant_loads`` for chapter 1, ...).
"""
from __future__ import annotations

__all__: list[str] = []
