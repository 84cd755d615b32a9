"""One BLAS thread for the simulator's small matrices."""
from __future__ import annotations

import functools

import numpy  # noqa: F401  (numpy's and scipy's BLAS must be loaded before the controller looks for them:
import scipy.linalg  # noqa: F401  wheels bundle one OpenBLAS each, and a library loaded later is not limited)
from threadpoolctl import ThreadpoolController

__all__ = ["single_blas_thread", "single_threaded"]

_BLAS = ThreadpoolController()


def single_blas_thread():
    """Context manager: run with one BLAS thread.

    The simulator's matrices are 3-12 states: a multi-threaded BLAS only adds
    synchronisation (measured here: a 18×18 ``expm`` takes 0.07 ms on one
    thread and ~9 ms with two threads on a busy 2-core machine).
    """
    return _BLAS.limit(limits=1, user_api="blas")


def single_threaded(fn):
    """Decorator form of :func:`single_blas_thread`."""
    @functools.wraps(fn)
    def wrapper(*args, **kwargs):
        with single_blas_thread():
            return fn(*args, **kwargs)
    return wrapper
