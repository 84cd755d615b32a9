"""What every chapter notebook of the book does first, in one place.

A chapter starts with::

    from ehdob_core import chapter
    chapter.setup()

which

* draws figures inline whatever the environment says: a kernel started with
  ``MPLBACKEND=Agg`` (a build script, a CI runner) would otherwise draw
  nothing at all (``plt.show()`` on Agg is a no-op), so a chapter's figures
  never depend on an environment variable of whoever runs it;
* runs the small matrices of the simulator on one BLAS thread (see
  :func:`ehdob_core.simulate.single_blas_thread`);
* sets the book's figure style (sizes, fonts, the scheme colours and line
  styles of :mod:`ehdob_core.schemes`).

Outside an IPython kernel (a plain ``python`` script, the tests) it only sets
the style and the BLAS limit.
"""
from __future__ import annotations

import matplotlib as mpl

from . import schemes

__all__ = ["setup", "in_kernel", "BOOK_RC"]

#: Matplotlib settings of every figure in the book.
BOOK_RC = {
    "figure.figsize": (8.0, 3.6),
    "figure.dpi": 100,
    "savefig.dpi": 100,
    "savefig.bbox": "tight",
    "axes.grid": True,
    "grid.alpha": 0.3,
    "axes.titlesize": 11,
    "axes.labelsize": 10,
    "legend.fontsize": 9,
    "xtick.labelsize": 9,
    "ytick.labelsize": 9,
    "lines.linewidth": 1.4,
    "axes.prop_cycle": mpl.cycler(color=[s.color for s in schemes.REGISTRY.values()]),
}

_BLAS_LIMIT = None


def in_kernel() -> bool:
    """True inside an IPython kernel (Jupyter, nbval, the book build)."""
    try:
        from IPython import get_ipython
    except ImportError:          # pragma: no cover - IPython comes with ipykernel
        return False
    ip = get_ipython()
    return ip is not None and getattr(ip, "kernel", None) is not None


def setup(*, blas_threads: int = 1) -> None:
    """Prepare a chapter notebook: inline figures, one BLAS thread, the book's style.

    Parameters
    ----------
    blas_threads : int
        BLAS threads for the rest of the session (the simulator's matrices
        are 3-12 states: more threads only add synchronisation).
    """
    global _BLAS_LIMIT
    if isinstance(blas_threads, bool) or not isinstance(blas_threads, int) or blas_threads < 1:
        raise ValueError(f"blas_threads must be an integer ≥ 1, got {blas_threads!r}")
    if in_kernel():
        from IPython import get_ipython
        # "%matplotlib inline" overrides an inherited MPLBACKEND=Agg (which draws nothing)
        get_ipython().run_line_magic("matplotlib", "inline")
    mpl.rcParams.update(BOOK_RC)
    from threadpoolctl import threadpool_limits
    _BLAS_LIMIT = threadpool_limits(limits=blas_threads, user_api="blas")
