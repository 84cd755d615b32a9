"""The control schemes compared in the book: one registry, one entry per scheme.

A scheme is an outer controller (the PID of Sec. 4 or the GSMC of
Eqs. (9)-(10)) with or without the inner disturbance observer of
Eqs. (3)-(7) (v = u − d̂, Eq. (19)).  Every other module asks this registry
what a scheme is (:func:`get`); none inspects the scheme's name.  Adding a
scheme is one :class:`Scheme` entry in :data:`REGISTRY` plus, for a new outer
controller, its controller block.

Colours are the Okabe-Ito palette (distinguishable with the common forms of
colour blindness) and every scheme also has its own line style and marker, so
figures stay readable in grey scale and for colour-blind readers.

    >>> from ehdob_core import schemes
    >>> schemes.get("dob+gsmc").has_dob, schemes.get("dob+gsmc").outer
    (True, 'gsmc')
"""
from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Scheme", "REGISTRY", "SCHEMES", "PAPER_SCHEMES", "OUTER_CONTROLLERS", "get", "label", "style",
           "check_scheme"]

#: The outer controllers a scheme can use.
OUTER_CONTROLLERS = ("pid", "gsmc")


@dataclass(frozen=True)
class Scheme:
    """One control scheme.

    Attributes
    ----------
    name : str
        The key used everywhere (``simulate("dob+gsmc")``).
    label : str
        Name printed in figures and tables.
    outer : {"pid", "gsmc"}
        The outer controller.
    has_dob : bool
        Whether the inner disturbance observer is in the loop (Eq. (19)).
    color, linestyle, marker : str
        Matplotlib style of the scheme in every figure of the book.
    in_paper : bool
        Whether the paper's Sec. 4 compares it (Figs. 2-4).
    fields : tuple of str
        The :class:`~ehdob_core.params.PaperParams` fields its controller
        depends on (the actual plant, loads and scenario affect every scheme).
    """

    name: str
    label: str
    outer: str
    has_dob: bool
    color: str
    linestyle: str
    marker: str
    in_paper: bool
    fields: tuple

    @property
    def has_switching_function(self) -> bool:
        """True if the outer controller has the switching function s of Eq. (9)."""
        return self.outer == "gsmc"

    @property
    def style(self) -> dict:
        """Keyword arguments for :meth:`matplotlib.axes.Axes.plot` (colour, line style, label)."""
        return dict(color=self.color, linestyle=self.linestyle, label=self.label)


_NOMINAL = ("K_an", "omega_hn", "xi_hn")
_PID = ("k_p", "k_i", "k_d")
_GSMC = ("c", "k", "q")

#: Every scheme the package can simulate, in the book's order.
REGISTRY: dict[str, Scheme] = {s.name: s for s in (
    Scheme("pid", "PID", "pid", False, "#E69F00", "--", "s", True, _PID),
    Scheme("pid+dob", "PID+DOB", "pid", True, "#009E73", "-.", "^", True, _PID + _NOMINAL + ("tau",)),
    Scheme("gsmc", "GSMC", "gsmc", False, "#CC79A7", ":", "D", False, _GSMC + _NOMINAL),
    Scheme("dob+gsmc", "DOB+GSMC", "gsmc", True, "#0072B2", "-", "o", True, _GSMC + _NOMINAL + ("tau",)),
)}

#: Names of every scheme, in the book's order.
SCHEMES: tuple[str, ...] = tuple(REGISTRY)
#: The three schemes of the paper's Figs. 2-4.
PAPER_SCHEMES: tuple[str, ...] = tuple(n for n, s in REGISTRY.items() if s.in_paper)


def check_scheme(name) -> str:
    """Return ``name`` if it is a registered scheme, else raise ValueError listing the valid names."""
    if not isinstance(name, str) or name not in REGISTRY:
        raise ValueError(f"scheme must be one of {SCHEMES}, got {name!r}")
    return name


def get(name: str) -> Scheme:
    """The :class:`Scheme` registered as ``name`` (ValueError naming the valid schemes otherwise)."""
    return REGISTRY[check_scheme(name)]


def label(name: str) -> str:
    """The printed name of a scheme (``"dob+gsmc"`` → ``"DOB+GSMC"``)."""
    return get(name).label


def style(name: str, **overrides) -> dict:
    """Matplotlib plot keywords of a scheme, with ``overrides`` (``lw=1``, ``label=...``) applied."""
    return {**get(name).style, **overrides}
