"""Compile every numba kernel the chapters use into numba's on-disk cache.

Run by ``scripts/setup_env.sh`` after the install, so that the first slider
move in a fresh notebook (or the first change of a digital sample time) is as
fast as the tenth: ``ehdob_core.simulate``'s kernels are ``@numba.njit(cache=True)``,
and each is compiled the first time it runs with a new type signature unless a
cached compilation exists.  This runs every scheme, continuous and sampled,
with every switch realisation and measurement mode for a few steps; with a warm
cache it takes a few seconds (imports and cache loading).

Usage::

    .venv/bin/python scripts/warm_numba.py [--quiet]
"""
from __future__ import annotations

import itertools
import sys
import time
import warnings


def main(argv: list[str]) -> int:
    quiet = "--quiet" in argv
    t0 = time.perf_counter()
    import ehdob_core as eh
    try:
        from ehdob_core.measurement import MEASUREMENTS as measurements
    except ImportError:                           # pragma: no cover - older layouts
        measurements = ("exact",)
    from ehdob_core import SimulationDiverged

    runs = skipped = 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for scheme, Ts, switch, measurement in itertools.product(
                eh.SCHEMES, (None, 1e-4), ("sgn", "sat", "eq"), measurements):
            if Ts is not None and switch == "eq":     # ideal sliding is continuous-time only
                continue
            kw = dict(t_final=0.02, Ts=Ts, switch=switch, phi=1.0 if switch == "sat" else None,
                      measurement=measurement, check_stability=False, allow_divergence=True)
            if measurement != "exact":
                kw.update(noise_std=1e-3, quantization=1e-3)
            try:
                eh.simulate(scheme, **kw)             # stability is irrelevant here: only the compilation
            except (ValueError, SimulationDiverged) as ex:
                skipped += 1
                if not quiet:
                    print(f"warm_numba: skipped {scheme} {kw}: {ex}", file=sys.stderr)
                continue
            runs += 1
    if not quiet:
        print(f"warm_numba: {runs} runs ({skipped} refused), numba cache warm ({time.perf_counter() - t0:.1f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
