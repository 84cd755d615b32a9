"""Errors shared by the package: unknown keywords get a TypeError with a did-you-mean suggestion."""
from __future__ import annotations

import difflib
from typing import Iterable

__all__ = ["UnknownKeywordError", "check_keywords"]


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
