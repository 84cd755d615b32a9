"""One visit per page of the built book, shared by tests/test_offline.py and tests/test_a11y.py.

Every page of book/_toc.yml is opened once, as file:// (a reader who
downloaded the book), in the session's headless chromium with every network
request blocked (DevTools ``Network.setBlockedURLs`` on top of the host rules
of tests/browser_support.py).  On each page, in this order:

1. :func:`browser_support.load_page`: requests, console, MathJax, images, widgets;
2. axe-core (injected with ``execute_script``): all rules in the light theme,
   the colour rules in the dark theme (switched as the theme's button does);
   alt texts of the images; keyboard operation of the sliders;
3. every kernel-free interactive figure (``data-ehdob-frames``) is moved;
4. every self-check gets a wrong and a right answer (tests/test_selfcheck.py).

The result (a dict) is asserted by the two test files; the axe part is also
written to tests/artifacts/a11y-report.json.
"""
from __future__ import annotations

import json
import re
import time
from collections import defaultdict

import browser_support as bs
from reader_view import BAD_ALT, load_problems

AXE = bs.ROOT / "book" / "_vendor" / "axe" / "axe.min.js"
THEMES = ("light", "dark")
BLOCK_ALL = ["http://*", "https://*", "ws://*", "wss://*", "ftp://*"]
FRAMES_TAG = re.compile(r"<[a-zA-Z][^>]*\sdata-ehdob-frames(?:[\s=>/])")

#: What the theme changes: colours. The dark run checks only the colour rules (the DOM is the same).
DARK_RULES = ("color-contrast", "link-in-text-block")

_RUN_AXE = r"""
const done = arguments[arguments.length - 1];
const only = arguments[0];
const options = {resultTypes: ['violations']};
if (only) options.runOnly = {type: 'rule', values: only};
// MathJax's output (half of a chapter's DOM) is left out: it inherits the colours of the text
// around it, which axe checks, and reaches screen readers through MathJax's own assistive MathML
axe.run({include: [['html']], exclude: [['mjx-container']]}, options).then(r => done(r.violations.map(v => ({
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

# visible and enabled (a disabled control need not move: e.g. the boundary-layer width while
# the dashboard's switch is the relay)
_SLIDERS = r"""
return Array.from(document.querySelectorAll('input[type="range"], [role="slider"]'))
  .filter(el => el.offsetParent !== null && !el.disabled
          && !el.closest('[disabled], [aria-disabled="true"], .mod-disabled'));
"""


#: CSS transitions still running (not animations: a looping one would never end)
_RUNNING_ANIMATIONS = ("return document.getAnimations().filter(a => a instanceof CSSTransition "
                       "&& a.playState === 'running').length;")


def _settle_theme(driver, timeout: float = 5.0) -> None:
    """Let the theme's CSS apply: 0.2 s, then until no CSS transition runs (the theme's colours fade in;
    axe measuring a half-faded search button reported a contrast of 1.86 once, under load)."""
    time.sleep(0.2)
    end = time.monotonic() + timeout
    while driver.execute_script(_RUNNING_ANIMATIONS) and time.monotonic() < end:
        time.sleep(0.05)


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


def offline_problems(rep: bs.PageReport) -> list[str]:
    """What a page opened offline did wrong: the reader view's load checks (requests, console, MathJax, images, widgets)."""
    return load_problems(rep)


def visit_book(driver, html_dir, artifacts_dir, pages=None) -> dict:
    """Visit every page once (see the module docstring); returns the findings."""
    from test_selfcheck import pages_with_selfchecks, type_wrong_and_right

    if not AXE.is_file():
        raise FileNotFoundError(f"{AXE} is missing: run `bash scripts/fetch_assets.sh` (scripts/build_book.sh does)")
    axe_source = AXE.read_text(encoding="utf8")
    pages = bs.toc_pages() if pages is None else pages
    root = html_dir.resolve().as_uri() + "/"
    selfchecks = pages_with_selfchecks(html_dir)
    out = {"offline": {}, "frames": 0, "selfchecks": 0, "selfchecks_expected": sum(map(len, selfchecks.values())),
           "violations": defaultdict(lambda: defaultdict(dict)), "alt": {}, "sliders": {}, "seconds": {}}
    driver.execute_cdp_cmd("Network.enable", {})
    driver.execute_cdp_cmd("Network.setBlockedURLs", {"urls": BLOCK_ALL})
    try:
        for doc in pages:
            t0 = time.monotonic()
            rep = bs.load_page(driver, f"{root}{doc}.html", root)
            problems = offline_problems(rep)
            # --- accessibility, on the page as loaded
            driver.execute_script(axe_source)
            for theme in THEMES:
                driver.execute_script(_SET_THEME, theme)
                _settle_theme(driver)
                found = driver.execute_async_script(_RUN_AXE, list(DARK_RULES) if theme == "dark" else None)
                if isinstance(found, dict) and "error" in found:
                    raise RuntimeError(f"axe failed on {doc}: {found}")
                for v in found:
                    out["violations"][v["id"]][theme][doc] = {k: v[k] for k in ("impact", "help", "count", "nodes")}
            driver.execute_script(_SET_THEME, "light")
            bad_alt = [im for im in driver.execute_script(_IMAGES) if im["alt"] is None or BAD_ALT.search(im["alt"])]
            if bad_alt:
                out["alt"][doc] = bad_alt
            sliders = _slider_problems(driver)
            if sliders:
                out["sliders"][doc] = sliders
            # --- what a reader does without a kernel
            if FRAMES_TAG.search((html_dir / f"{doc}.html").read_text(encoding="utf8")):
                for container in bs.find_frame_sliders(driver):
                    try:
                        bs.assert_slider_changes_frame(driver, container)
                        out["frames"] += 1
                    except AssertionError as exc:
                        problems.append(f"interactive figure: {exc}")
            for qid in selfchecks.get(doc, []):
                bad = type_wrong_and_right(driver, qid)
                out["selfchecks"] += 1
                if bad:
                    problems.append(f"self-check {bad}")
            if problems:
                out["offline"][doc] = problems
            out["seconds"][doc] = round(time.monotonic() - t0, 1)
    finally:
        driver.execute_cdp_cmd("Network.setBlockedURLs", {"urls": []})
    out = json.loads(json.dumps(out))
    out["summary"] = {
        rule: {theme: {"impact": next(iter(pp.values()))["impact"], "pages": len(pp),
                       "nodes": sum(p["count"] for p in pp.values())}
               for theme, pp in by_theme.items()}
        for rule, by_theme in sorted(out["violations"].items())
    }
    report = {k: out[k] for k in ("summary", "violations", "alt", "sliders", "seconds")}
    (artifacts_dir / "a11y-report.json").write_text(json.dumps(report, indent=1, ensure_ascii=False), encoding="utf8")
    return out
