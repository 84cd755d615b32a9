"""Errors shared by the package: unknown keywords get a TypeError with a did-you-mean suggestion;
one check of a time window (t0, t1)."""
from __future__ import annotations

import difflib
import math
from typing import Iterable

__all__ = ["UnknownKeywordError", "check_keywords", "check_window"]


class UnknownKeywordError(TypeError, ValueError):
    """An unknown keyword argument (a ``TypeError``; also a ``ValueError`` for older callers).

    The message names the keyword, the function and the closest valid names.
    """


def check_keywords(where: str, given: Iterable[str], valid: Iterable[str], what: str = "keyword",
                   suggest: Iterable[str] | None = None) -> None:
    """Raise :class:`UnknownKeywordError` if a name in ``given`` is not in ``valid``.

    The message suggests the closest names of ``suggest`` (default ``valid``;
    :func:`difflib.get_close_matches`).
    """
    valid = list(valid)
    unknown = [n for n in given if n not in valid]
    if not unknown:
        return
    name = unknown[0]
    close = difflib.get_close_matches(name, valid if suggest is None else list(suggest), n=3, cutoff=0.6)
    hint = f"; did you mean {' or '.join(repr(c) for c in close)}?" if close else ""
    more = f" (and {', '.join(map(repr, unknown[1:]))})" if len(unknown) > 1 else ""
    raise UnknownKeywordError(f"{where} got an unknown {what} {name!r}{more}{hint} (valid: {', '.join(valid)})")


def check_window(window, name: str = "window", t_end: float | None = None) -> tuple[float, float]:
    """``window`` as a pair of floats ``(t0, t1)``, s; ``ValueError`` naming ``name`` unless 0 ≤ t0 < t1.

    With ``t_end`` (the end of a run, s) the window must also end by then.
    """
    try:
        t0, t1 = (float(x) for x in window)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a pair (t0, t1) in s, got {window!r}") from None
    if not (math.isfinite(t0) and math.isfinite(t1) and 0 <= t0 < t1):
        raise ValueError(f"{name} must satisfy 0 ≤ t0 < t1 (finite, s), got ({t0}, {t1})")
    if t_end is not None and t1 > t_end + 1e-9:
        raise ValueError(f"{name} ({t0:g}, {t1:g}) s ends after the simulated span (t_final = {t_end:g} s)")
    return t0, t1
