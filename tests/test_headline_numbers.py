"""The headline numbers of Sec. 4 are pinned (issue 14, section 5).

``tests/data/headline_numbers.json`` holds the RMS and max tracking error per
scheme and window and the digital critical sample times, written by
``scripts/pin_headline_numbers.py`` from :func:`ehdob_core.reproduce.headline_numbers`.
A modelling change that moves any of them fails here; changing them is then a
visible decision: re-run the script and commit the diff of the JSON file with
the reason.

Tolerance: relative 1e-6.  The simulator is deterministic (fixed step, exact
matrix exponentials, no random draws in the paper scenario), so the same
machine reproduces these numbers bit for bit; across BLAS builds and CPUs the
matrix exponentials differ by ~1e-15 relative, which the stable 1e5-step
recursion carries to ~1e-12, and a relay decision flipped by rounding moves an
RMS error by far less than 1e-7 relative (a single step of q·sgn(s) shifts y
by O(c·b_n·q·h³) ≈ 1e-9 deg).  Any modelling change worth the name (the step
h, a load convention, a gain, a discretisation) moves them by 1e-4 or more.
The critical sample times are refined to 1e-10 relative before they are stored.
The digital runs (sampled relay, held switch decisions) are as deterministic.
"""
import json
import pathlib

import pytest

import ehdob_core as eh
from ehdob_core import reproduce as rp

DATA = pathlib.Path(__file__).resolve().parent / "data" / "headline_numbers.json"
RTOL = 1e-6


@pytest.fixture(scope="module")
def pinned():
    return json.loads(DATA.read_text(encoding="utf-8"))


@pytest.fixture(scope="module")
def computed():
    return rp.headline_numbers()


def test_the_pinned_file_covers_every_scheme_and_window(pinned):
    assert pinned["t_final"] == rp.HEADLINE_T_FINAL
    assert [tuple(w) for w in pinned["windows"]] == list(rp.PAPER_WINDOWS)
    labels = {f"{a:g}-{b:g}" for a, b in rp.PAPER_WINDOWS}
    assert set(pinned["tracking_error_deg"]) == set(eh.SCHEMES) == set(pinned["critical_sample_time_s"])
    for sc, by_window in pinned["tracking_error_deg"].items():
        assert set(by_window) == labels, sc
        for w, m in by_window.items():
            assert 0 < m["rms"] <= m["max"], (sc, w)        # an RMS never exceeds the maximum


@pytest.mark.parametrize("scheme", eh.SCHEMES)
def test_tracking_errors_are_the_pinned_ones(pinned, computed, scheme):
    for w, m in pinned["tracking_error_deg"][scheme].items():
        got = computed["tracking_error_deg"][scheme][w]
        for name in ("rms", "max"):
            assert got[name] == pytest.approx(m[name], rel=RTOL), (
                f"{scheme} {w} s {name} e: {got[name]!r} deg, pinned {m[name]!r}; if the change is intended, "
                f"re-run scripts/pin_headline_numbers.py and commit the diff with the reason")


def test_digital_tracking_errors_are_the_pinned_ones(pinned, computed):
    runs = pinned["digital_tracking_error_deg"]
    assert set(runs) == {f"{sc} Ts={Ts:g}" for Ts, schemes in rp.HEADLINE_DIGITAL for sc in schemes}
    for run, by_window in runs.items():
        for w, m in by_window.items():
            got = computed["digital_tracking_error_deg"][run][w]
            for name in ("rms", "max"):
                assert got[name] == pytest.approx(m[name], rel=RTOL), (
                    f"{run} {w} s {name} e: {got[name]!r} deg, pinned {m[name]!r}; if intended, re-pin")


@pytest.mark.parametrize("scheme", eh.SCHEMES)
def test_critical_sample_times_are_the_pinned_ones(pinned, computed, scheme):
    got, want = computed["critical_sample_time_s"][scheme], pinned["critical_sample_time_s"][scheme]
    assert got == pytest.approx(want, rel=RTOL), (
        f"{scheme}: critical sample time {got!r} s, pinned {want!r} s; if intended, re-pin "
        f"(scripts/pin_headline_numbers.py) and say why in the commit")
    # and the pinned value is a stability boundary of the sampled loop
    assert eh.sampled_spectral_radius(scheme, want * (1 - 1e-6)) < 1 <= eh.sampled_spectral_radius(scheme, want * (1 + 1e-6))
