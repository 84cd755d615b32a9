"""Accessibility of every page of the built book, light and dark theme (axe-core in headless chromium).

axe-core comes from the npm registry (pinned and integrity-checked by
scripts/fetch_assets.sh, in book/_vendor/axe/, never committed or published);
its source is injected into each page with ``execute_script`` and
``axe.run`` reports the violations.  Each page is loaded once (the shared
visit of tests/page_visit.py, file:// with the network blocked, which
tests/test_offline.py asserts on too): axe runs (all rules) in the light
theme, the page is switched to the dark theme the way the theme's own button
does (``data-theme`` / ``data-mode`` on <html>), and axe runs again with the
rules that depend on colours (``page_visit.DARK_RULES``).  MathJax's output is
left out (it inherits the colours of the text around it, which is checked).

Asserted:

* no violation of impact "serious" or "critical", except the rules in
  :data:`IGNORED` (each with the reason why the book cannot fix it);
* every <img> has a meaningful alt text (not empty, not a file name, not a
  generic word; the rule of tests/reader_view.py), page by page;
* every visible, enabled slider (``input[type=range]``, ``[role=slider]``)
  moves with the keyboard: Home, End and the arrow keys.

All violations (any impact) are written by rule, theme and page to
tests/artifacts/a11y-report.json.
"""
from __future__ import annotations

import json

import pytest

BLOCKING = ("serious", "critical")

#: axe rules the book cannot satisfy, with the reason (a rule listed here is still reported).
IGNORED: dict[str, str] = {}


@pytest.mark.browser
def test_no_serious_or_critical_violations(book_visit):
    summary, violations = book_visit["summary"], book_visit["violations"]
    blocking = {
        f"{rule} [{theme}, {info['impact']}]: {info['pages']} pages, {info['nodes']} elements"
        for rule, by_theme in summary.items() for theme, info in by_theme.items()
        if info["impact"] in BLOCKING and rule not in IGNORED
    }
    examples = {rule: {theme: dict(list(pages.items())[:2]) for theme, pages in violations[rule].items()}
                for rule in {b.split(" ")[0] for b in blocking}}
    assert not blocking, ("axe: serious/critical violations (tests/artifacts/a11y-report.json has all):\n  "
                          + "\n  ".join(sorted(blocking)) + "\nexamples: "
                          + json.dumps(examples, indent=1, ensure_ascii=False)[:3000])


@pytest.mark.browser
def test_every_image_has_a_meaningful_alt_text(book_visit):
    bad = {doc: [f"{im['src']} alt={im['alt']!r}" for im in ims[:3]] + ([f"... {len(ims)} in all"] if len(ims) > 3 else [])
           for doc, ims in book_visit["alt"].items()}
    assert not bad, "images without a meaningful alt text, by page:\n" + json.dumps(bad, indent=1, ensure_ascii=False)


@pytest.mark.browser
def test_sliders_work_with_the_keyboard(book_visit):
    assert not book_visit["sliders"], ("sliders that Home/End/arrow keys do not move:\n"
                                       + json.dumps(book_visit["sliders"], indent=1, ensure_ascii=False))


def test_ignored_rules_say_why():
    for rule, reason in IGNORED.items():
        assert len(reason.split()) >= 8, f"{rule}: give the reason the book cannot fix it"
