"""The package's one cache policy.

Only model assembly (controller blocks, closed loops) and matrix
exponentials (discretised loops, sampled controllers) are cached, each by
:func:`cached` (an :func:`functools.lru_cache` keyed by hashable arguments:
the scheme, a :class:`~ehdob_core.params.PaperParams`, option objects); what
they return holds read-only arrays (:func:`read_only`), so a cached model
cannot be changed by a caller.  :func:`clear_caches` empties every cache the
package keeps (also the memo of :mod:`ehdob_core.reproduce`, registered with
:func:`register`).
"""
from __future__ import annotations

import functools

import numpy as np

__all__ = ["cached", "register", "clear_caches", "read_only", "read_only_ss"]

_CLEARERS: list = []


def register(clear) -> None:
    """Add a function that empties a cache to what :func:`clear_caches` calls."""
    _CLEARERS.append(clear)


def cached(maxsize: int = 256):
    """Decorator: an LRU cache of at most ``maxsize`` entries, emptied by :func:`clear_caches`."""
    def deco(fn):
        wrapped = functools.lru_cache(maxsize=maxsize)(fn)
        register(wrapped.cache_clear)
        return wrapped
    return deco


def clear_caches() -> None:
    """Forget every cached model, discretisation and memoised run of the package."""
    for clear in _CLEARERS:
        clear()


def read_only(*arrays):
    """The arrays, made read-only in place (returned as a tuple, or the array for one argument)."""
    for a in arrays:
        if isinstance(a, np.ndarray):
            a.flags.writeable = False
    return arrays[0] if len(arrays) == 1 else arrays


def read_only_ss(sys):
    """A :class:`control.StateSpace` with read-only A, B, C, D (returned)."""
    read_only(sys.A, sys.B, sys.C, sys.D)
    return sys
