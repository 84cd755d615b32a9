"""The API reference lists every public module of ehdob_core exactly once, in the book's order."""
from __future__ import annotations

import sys
import warnings
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "book" / "_ext"))
import ehdob_book  # noqa: E402


def test_every_public_module_appears_exactly_once():
    order = ehdob_book.api_module_order("ehdob_core")
    listed = [m for _, mods in order for m in mods]
    assert sorted(listed) == ehdob_book.public_modules("ehdob_core")
    assert len(listed) == len(set(listed))
    assert "__main__" not in listed and not any(m.startswith("_") for m in listed)


def test_groups_follow_the_book_and_unplaced_modules_are_named():
    order = ehdob_book.api_module_order("ehdob_core")
    titles = [t for t, _ in order]
    assert titles[0] == "Parameters and conventions" and order[0][1][0] == "params"
    if ehdob_book.API_OTHER in titles:
        assert titles[-1] == ehdob_book.API_OTHER      # the "other" group is always last
        unplaced = order[-1][1]
        warnings.warn(f"ehdob_core modules not placed in book/_ext/ehdob_book.py API_GROUPS "
                      f"(shown under {ehdob_book.API_OTHER!r}): {unplaced}", stacklevel=1)
    # the configured order is respected: the reading order of models before the simulator
    flat = [m for _, mods in order for m in mods]
    for a, b in [("params", "plant"), ("plant", "dob"), ("dob", "gsmc"), ("gsmc", "pid"), ("pid", "simulate"),
                 ("simulate", "frames"), ("frames", "widgets")]:
        assert flat.index(a) < flat.index(b), (a, b)


def test_unknown_module_goes_to_other(monkeypatch):
    real = ehdob_book.public_modules
    monkeypatch.setattr(ehdob_book, "public_modules", lambda pkg="ehdob_core": real(pkg) + ["zz_new"])
    order = ehdob_book.api_module_order()
    assert order[-1] == (ehdob_book.API_OTHER, ["zz_new"])


def test_dollar_math_in_docstrings():
    lines = ["bound $|s| \\le \\varphi D/q$ and ``$x$`` literal, price $5 and $6", "none"]
    ehdob_book._dollar_math(None, None, None, None, None, lines)
    assert lines[0].startswith("bound :math:`|s| \\le \\varphi D/q`") and "``$x$``" in lines[0]
    assert lines[0].endswith("price $5 and $6") and lines[1] == "none"
