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
  styles of :mod:`ehdob_core.schemes`);
* in a live Jupyter server, keeps the arrow keys in a focused slider
  (Notebook 7's command mode would take them) and keeps the end of a slider's
  mouse drag from restyling the whole page (:func:`ehdob_core.sliders.live_page_fix`).

Outside an IPython kernel (a plain ``python`` script, the tests) it only sets
the style and the BLAS limit.
"""
from __future__ import annotations

import math

import matplotlib as mpl
import numpy as np

from . import schemes

__all__ = [
    "setup", "in_kernel", "BOOK_RC", "fmt_complex", "fmt_poles", "fmt_sci", "fmt_us", "show_terms", "table",
]

#: Matplotlib settings of every figure in the book.
BOOK_RC = {
    "figure.figsize": (8.0, 3.6),
    "figure.dpi": 100,
    "savefig.dpi": 100,
    "savefig.bbox": "tight",
    "axes.grid": True,
    "grid.alpha": 0.3,
    # a figure is drawn about 1.2-1.5 times wider than the text column shows it: fonts a size up,
    # so that ticks and legends stay readable on the page
    "font.size": 11.5,
    "axes.titlesize": 12.5,
    "axes.labelsize": 12,
    "legend.fontsize": 10.5,
    "xtick.labelsize": 11,
    "ytick.labelsize": 11,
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
    if in_kernel():
        from .kernel_free import in_live_jupyter
        if in_live_jupyter():
            # Notebook 7 takes the arrow keys before a focused slider, and a slider's mouse drag
            # restyles the whole page when it ends; this fixes both (a script output, shown only
            # in a Jupyter server, never in the book)
            from IPython.display import display
            from .sliders import live_page_fix
            display(live_page_fix())


def fmt_complex(z, digits: int = 3) -> str:
    """A complex number as a reader writes it: ``-1.381 ± 1.120j`` style pieces, ``-18003``, ``0``.

    Used instead of numpy's repr (``[-1.799954e+04+0.j ...]``) in printed
    output and figure titles.
    """
    z = complex(z)
    re_, im_ = z.real, z.imag
    if abs(re_) < 10 ** -(digits + 3):
        re_ = 0.0
    r = _fmt_real(re_, digits)
    if abs(im_) < 10 ** -(digits + 3) * max(1.0, abs(z)):
        return r
    return f"{r} {'+' if im_ > 0 else '−'} {_fmt_real(abs(im_), digits)}j"


def fmt_poles(poles, digits: int = 3) -> str:
    """Poles (or eigenvalues) as ``a ± bj`` pairs and reals, sorted by real part, comma-separated."""
    p = np.asarray(poles, complex).ravel()
    p = p[np.lexsort((-np.abs(p.imag), -p.real))]
    out, used = [], np.zeros(p.size, bool)
    tol = 10 ** -(digits + 2)
    for i, z in enumerate(p):
        if used[i]:
            continue
        used[i] = True
        if abs(z.imag) > tol * max(1.0, abs(z)):
            j = next((j for j in range(p.size) if not used[j] and abs(p[j] - z.conjugate()) <= tol * max(1.0, abs(z))),
                     None)
            if j is not None:
                used[j] = True
                out.append(f"{_fmt_real(z.real, digits)} ± {_fmt_real(abs(z.imag), digits)}j")
                continue
        out.append(fmt_complex(z, digits))
    return ", ".join(out)


def _fmt_real(x: float, digits: int) -> str:
    """``x`` with ``digits`` significant decimals, a true minus sign, no exponent for ordinary sizes."""
    if x == 0:
        return "0"
    ax = abs(x)
    if 1e-3 <= ax < 1e6:
        dec = max(0, digits - int(math.floor(math.log10(ax))) - 1)
        s = f"{ax:.{dec}f}"
    else:
        s = f"{ax:.{digits - 1}e}"
    return ("−" if x < 0 else "") + s


_SUPERSCRIPT = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def fmt_sci(x: float, digits: int = 1) -> str:
    """A number in scientific notation for the text: ``9.2 × 10⁻⁶``, not Python's ``9.2e-06``.

    ``digits`` decimals of the mantissa; a negative number gets a true minus sign.
    """
    m, e = f"{abs(float(x)):.{digits}e}".split("e")
    return ("−" if x < 0 else "") + f"{m} × 10{str(int(e)).translate(_SUPERSCRIPT)}"


def fmt_us(t: float) -> str:
    """A time in seconds written in microseconds for the text: ``50 µs``, not ``5e-05 s``."""
    return f"{1e6 * float(t):.3g} µs"


def show_terms(lhs: str, expr, per_line: int = 2):
    """Display a long sympy sum over several lines: ``lhs = t1 + t2`` / ``+ t3 + t4`` ...

    A long symbolic result printed on one line is wider than the page; this
    shows the same expression term by term in an ``aligned`` block (the terms
    in sympy's own order, so nothing is rearranged by hand).  Returns the
    LaTeX string (also displayed when inside IPython).
    """
    import sympy as sp

    if isinstance(per_line, bool) or not isinstance(per_line, int) or per_line < 1:
        raise ValueError(f"per_line must be an integer ≥ 1, got {per_line!r}")
    terms = sp.Add.make_args(sp.sympify(expr))
    terms = sp.Add(*terms).as_ordered_terms() if len(terms) > 1 else list(terms)
    rows = []
    for i in range(0, len(terms), per_line):
        chunk = ""
        for j, t in enumerate(terms[i:i + per_line]):
            tex = sp.latex(t)
            if i + j == 0:
                chunk += tex
            elif tex.startswith("-"):
                chunk += " - " + tex[1:]
            else:
                chunk += " + " + tex
        rows.append(chunk)
    body = (lhs + " &= " + rows[0] + "".join(r" \\ &\quad " + r for r in rows[1:]))
    tex = r"\begin{aligned}" + body + r"\end{aligned}"
    if in_kernel():
        from IPython.display import Math, display
        display(Math(tex))
    return tex


def table(headers, rows, align=None):
    """A small table for a chapter page: Markdown in Jupyter, HTML in the built book.

    Parameters
    ----------
    headers : sequence of str
        Column titles.
    rows : sequence of sequences
        One sequence of cells per row, as many as ``headers``; a cell is shown
        as ``str(cell)`` (format numbers first, e.g. with an f-string).
    align : str, optional
        One letter per column, ``"l"`` (left) or ``"r"`` (right); default: the
        first column left, the others right.

    Returns
    -------
    ehdob_core.reproduce.Table
        Displayed as a pipe table (``_repr_markdown_``) and as HTML
        (``_repr_html_``: MyST-NB renders Markdown outputs without tables).
    """
    from .reproduce import Table

    class _Padded(Table):
        # the book has no table style of its own for these: pad the cells so columns stay apart
        def _repr_html_(self):
            return super()._repr_html_().replace('style="text-align:', 'style="padding:0.15em 0.7em;text-align:')

    headers = [str(h) for h in headers]
    rows = [[str(c) for c in r] for r in rows]
    n = len(headers)
    if n == 0:
        raise ValueError("headers must name at least one column")
    bad = [i for i, r in enumerate(rows) if len(r) != n]
    if bad:
        raise ValueError(f"every row must have len(headers) = {n} cells; row {bad[0]} has {len(rows[bad[0]])}")
    align = "l" + "r" * (n - 1) if align is None else str(align)
    if len(align) != n or set(align) - {"l", "r"}:
        raise ValueError(f"align must be {n} letters 'l' or 'r' (one per column), got {align!r}")

    def line(cells):
        return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"
    rule = "|" + "|".join(":---" if a == "l" else "---:" for a in align) + "|"
    return _Padded("\n".join([line(headers), rule, *map(line, rows)]) + "\n")
