"""Accessibility of every page of the built book, light and dark theme (axe-core in headless chromium).

axe-core comes from the npm registry (pinned and integrity-checked by
scripts/fetch_assets.sh, in book/_vendor/axe/, never committed or published);
its source is injected into each page with ``execute_script`` and
``axe.run`` reports the violations.  Each page is loaded once: axe runs (all
rules) in the light theme, the page is switched to the dark theme the way the
theme's own button does (``data-theme`` / ``data-mode`` on <html>), and axe
runs again with the rules that depend on colours (:data:`DARK_RULES`).

Asserted:

* no violation of impact "serious" or "critical", except the rules in
  :data:`IGNORED` (each with the reason why the book cannot fix it);
* every <img> has a meaningful alt text (not empty, not a file name, not a
  generic word; the rule of tests/reader_view.py), page by page;
* every slider (``input[type=range]``, ``[role=slider]``) moves with the
  keyboard: Home, End and the arrow keys.

All violations (any impact) are written by rule, theme and page to
tests/artifacts/a11y-report.json.
"""
from __future__ import annotations

import json
import time
from collections import defaultdict

import pytest

import browser_support as bs
from reader_view import BAD_ALT

AXE = bs.ROOT / "book" / "_vendor" / "axe" / "axe.min.js"
PAGES = bs.toc_pages()
THEMES = ("light", "dark")
BLOCKING = ("serious", "critical")

#: axe rules the book cannot satisfy, with the reason (a rule listed here is still reported).
IGNORED: dict[str, str] = {}

#: What the theme changes: colours. The dark run checks only the colour rules (the DOM is the same).
DARK_RULES = ("color-contrast", "link-in-text-block")

_RUN_AXE = r"""
const done = arguments[arguments.length - 1];
const only = arguments[0];
const options = {resultTypes: ['violations']};
if (only) options.runOnly = {type: 'rule', values: only};
axe.run(document, options).then(r => done(r.violations.map(v => ({
  id: v.id, impact: v.impact, help: v.help, count: v.nodes.length,
  nodes: v.nodes.slice(0, 4).map(n => n.target.join(' ') + ' :: ' + (n.failureSummary || '').split('\n').slice(1, 2).join(''))
})))).catch(e => done({error: String(e)}));
"""

_SET_THEME = r"""
const mode = arguments[0];
document.documentElement.dataset.theme = mode;
document.documentElement.dataset.mode = mode;
"""

_IMAGES = r"""
return Array.from(document.images).filter(im => im.offsetParent !== null || im.closest('details'))
  .map(im => ({src: (im.currentSrc || im.src).slice(0, 80), alt: im.getAttribute('alt')}));
"""

_SLIDERS = r"""
return Array.from(document.querySelectorAll('input[type="range"], [role="slider"]'))
  .filter(el => el.offsetParent !== null);
"""


def _value(driver, el) -> float:
    return float(driver.execute_script(
        "const e = arguments[0]; return e.matches('input') ? e.value : e.getAttribute('aria-valuenow');", el))


def _slider_problems(driver) -> list[str]:
    """Home, End, ArrowLeft/ArrowRight move every visible slider."""
    from selenium.webdriver.common.keys import Keys

    problems = []
    for i, el in enumerate(driver.execute_script(_SLIDERS)):
        is_input = el.tag_name == "input"
        lo = float(el.get_attribute("min" if is_input else "aria-valuemin") or 0)
        hi = float(el.get_attribute("max" if is_input else "aria-valuemax") or 100)
        driver.execute_script("arguments[0].scrollIntoView({block: 'center'}); arguments[0].focus();", el)
        el.send_keys(Keys.END)
        at_end = _value(driver, el)
        el.send_keys(Keys.HOME)
        at_home = _value(driver, el)
        el.send_keys(Keys.ARROW_RIGHT)
        after_right = _value(driver, el)
        name = el.get_attribute("aria-label") or el.get_attribute("id") or f"slider {i}"
        if not (at_end == hi and at_home == lo and after_right > lo):
            problems.append(f"{name}: End -> {at_end} (max {hi}), Home -> {at_home} (min {lo}), "
                            f"ArrowRight -> {after_right}")
        el.send_keys(Keys.HOME)
    return problems


@pytest.fixture(scope="module")
def axe_source():
    if not AXE.is_file():
        pytest.fail(f"{AXE} is missing: run `bash scripts/fetch_assets.sh` (scripts/build_book.sh does)",
                    pytrace=False)
    return AXE.read_text(encoding="utf8")


@pytest.fixture(scope="module")
def scan(chromium, book_url, book_html_dir, axe_source, artifacts_dir):
    """Every page once: axe in both themes, images, sliders.  Returns the report (also saved)."""
    report = {"violations": defaultdict(lambda: defaultdict(dict)), "alt": {}, "sliders": {}, "seconds": {}}
    for doc in PAGES:
        t0 = time.monotonic()
        bs.load_page(chromium, f"{book_url}{doc}.html", book_url)
        chromium.execute_script(axe_source)
        for theme in THEMES:
            chromium.execute_script(_SET_THEME, theme)
            time.sleep(0.2)                                     # let the theme's CSS apply
            found = chromium.execute_async_script(_RUN_AXE, list(DARK_RULES) if theme == "dark" else None)
            assert not (isinstance(found, dict) and "error" in found), f"axe failed on {doc}: {found}"
            for v in found:
                report["violations"][v["id"]][theme][doc] = {k: v[k] for k in ("impact", "help", "count", "nodes")}
        chromium.execute_script(_SET_THEME, "light")
        bad_alt = [im for im in chromium.execute_script(_IMAGES) if im["alt"] is None or BAD_ALT.search(im["alt"])]
        if bad_alt:
            report["alt"][doc] = bad_alt
        sliders = _slider_problems(chromium)
        if sliders:
            report["sliders"][doc] = sliders
        report["seconds"][doc] = round(time.monotonic() - t0, 1)
    report = json.loads(json.dumps(report))
    report["summary"] = {
        rule: {theme: {"impact": next(iter(pages.values()))["impact"], "pages": len(pages),
                       "nodes": sum(p["count"] for p in pages.values())}
               for theme, pages in by_theme.items()}
        for rule, by_theme in sorted(report["violations"].items())
    }
    (artifacts_dir / "a11y-report.json").write_text(json.dumps(report, indent=1, ensure_ascii=False), encoding="utf8")
    return report


@pytest.mark.browser
def test_no_serious_or_critical_violations(scan):
    blocking = {
        f"{rule} [{theme}, {info['impact']}]: {info['pages']} pages, {info['nodes']} elements"
        for rule, by_theme in scan["summary"].items() for theme, info in by_theme.items()
        if info["impact"] in BLOCKING and rule not in IGNORED
    }
    examples = {
        rule: next(iter(next(iter(scan["violations"][rule].values())).items()))
        for rule in {b.split(" ")[0] for b in blocking}
    }
    assert not blocking, ("axe: serious/critical violations (tests/artifacts/a11y-report.json has all):\n  "
                          + "\n  ".join(sorted(blocking)) + "\nexamples: "
                          + json.dumps(examples, indent=1, ensure_ascii=False)[:3000])


@pytest.mark.browser
def test_every_image_has_a_meaningful_alt_text(scan):
    bad = {doc: [f"{im['src']} alt={im['alt']!r}" for im in ims[:3]] + ([f"... {len(ims)} in all"] if len(ims) > 3 else [])
           for doc, ims in scan["alt"].items()}
    assert not bad, "images without a meaningful alt text, by page:\n" + json.dumps(bad, indent=1, ensure_ascii=False)


@pytest.mark.browser
def test_sliders_work_with_the_keyboard(scan):
    assert not scan["sliders"], "sliders that Home/End/arrow keys do not move:\n" + json.dumps(scan["sliders"], indent=1)


def test_ignored_rules_say_why():
    for rule, reason in IGNORED.items():
        assert len(reason.split()) >= 8, f"{rule}: give the reason the book cannot fix it"
