"""Block diagrams of the book, drawn with matplotlib patches (no graphviz, no network).

:func:`dob_block_diagram` redraws the paper's Fig. 1 (lost with the figures of
the paper): the plant :math:`G_p`, the Q-filter :math:`Q`, the inverse nominal
model :math:`Q G_n^{-1}` and the three summing junctions of Eqs. (3)-(5),
:math:`v = u - \\hat d`, the plant input :math:`v + d` and
:math:`\\hat d = Q G_n^{-1} y - Q v`.
"""
from __future__ import annotations

from matplotlib.patches import Circle, FancyArrowPatch, FancyBboxPatch, Rectangle

__all__ = ["DOB_DIAGRAM_LABELS", "dob_block_diagram"]

#: Every text label of :func:`dob_block_diagram` (blocks and signals), for tests and alt text.
DOB_DIAGRAM_LABELS = (r"$G_p(s)$", r"$Q(s)$", r"$Q(s)G_n^{-1}(s)$", "$u$", "$v$", "$d$", "$y$", r"$\hat d$")


def dob_block_diagram(ax=None):
    """Draw the DOB loop of the paper's Fig. 1 (Eqs. (3)-(5)) on ``ax``.

    Parameters
    ----------
    ax : matplotlib.axes.Axes, optional
        Where to draw (default: a new 9 x 4.8 in figure).

    Returns
    -------
    matplotlib.axes.Axes
        ``ax``, with equal aspect and no axes frame.
    """
    if ax is None:
        from matplotlib.figure import Figure
        ax = Figure(figsize=(9, 4.8)).subplots()

    ax.set_xlim(-0.5, 10.5); ax.set_ylim(-1.3, 4.6); ax.set_aspect("equal"); ax.axis("off")
    def block(x, y, w, h, text, fc="#eef3fb"):
        ax.add_patch(FancyBboxPatch((x - w / 2, y - h / 2), w, h, boxstyle="round,pad=0.05", fc=fc, ec="k", lw=1.2))
        ax.text(x, y, text, ha="center", va="center", fontsize=13)
    def summer(x, y, r=0.22):
        ax.add_patch(Circle((x, y), r, fc="white", ec="k", lw=1.2))
    def arrow(pts, label=None, lpos=None, **kw):
        for (x0, y0), (x1, y1) in zip(pts[:-2], pts[1:-1]):
            ax.plot([x0, x1], [y0, y1], "k", lw=1.2)
        ax.add_patch(FancyArrowPatch(pts[-2], pts[-1], arrowstyle="-|>", mutation_scale=14, lw=1.2, color="k",
                                     shrinkA=0, shrinkB=0))
        if label:
            ax.text(*lpos, label, fontsize=13, ha="center", va="bottom")
    def sign(x, y, t):
        ax.text(x, y, t, fontsize=12, ha="center", va="center")
    r = 0.22
    yt, ym, yb = 3.0, 1.5, 0.0
    S1, S2, S3 = (1.3, yt), (4.0, yt), (4.6, yb)
    # DOB region
    ax.add_patch(Rectangle((2.05, -0.75), 7.25, 2.85, fill=False, ls="--", ec="0.45", lw=1))
    ax.text(2.2, -0.62, "disturbance observer", color="0.35", fontsize=10, ha="left", va="bottom")
    summer(*S1); summer(*S2); summer(*S3)
    block(6.0, yt, 1.3, 0.8, r"$G_p(s)$", fc="#fbeeee")
    block(4.6, ym, 1.0, 0.7, r"$Q(s)$")
    block(7.2, yb, 1.9, 0.8, r"$Q(s)G_n^{-1}(s)$")
    arrow([(-0.3, yt), (S1[0] - r, yt)], "$u$", (0.3, yt + 0.08))
    arrow([(S1[0] + r, yt), (S2[0] - r, yt)], "$v$", (2.9, yt + 0.08))
    arrow([(S2[0], 4.3), (S2[0], yt + r)], "$d$", (S2[0] + 0.25, 3.8))
    sign(S2[0] - 0.35, yt + 0.35, "+"); sign(S2[0] - 0.45, yt - 0.3, "+")
    arrow([(S2[0] + r, yt), (5.35, yt)])
    arrow([(6.65, yt), (10.3, yt)], "$y$", (9.9, yt + 0.08))
    # y tap down to Q Gn^-1
    ax.plot(8.7, yt, "ko", ms=4)
    arrow([(8.7, yt), (8.7, yb), (8.15, yb)])
    arrow([(6.25, yb), (S3[0] + r, yb)])
    sign(S3[0] + 0.4, yb + 0.3, "+")
    # v tap down to Q
    ax.plot(2.6, yt, "ko", ms=4)
    arrow([(2.6, yt), (2.6, ym), (4.1, ym)])
    arrow([(4.6, ym - 0.35), (S3[0], yb + r)])
    sign(S3[0] - 0.3, yb + 0.4, "−")
    # d_hat back to S1
    arrow([(S3[0] - r, yb), (S1[0], yb), (S1[0], yt - r)], r"$\hat d$", (2.9, yb + 0.08))
    sign(S1[0] - 0.3, yt - 0.4, "−"); sign(S1[0] - 0.4, yt + 0.3, "+")
    return ax
