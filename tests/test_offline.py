"""The book needs no network: every page opened as file://, with every network request blocked.

tests/test_browser.py already loads every page over http from 127.0.0.1 with
every other host unresolvable and fails on a foreign, a failed request or a
console error.  Here the same pages are opened straight from the disk, as a
reader who downloaded the book would, with DevTools' ``Network.setBlockedURLs``
blocking *every* http(s)/ws(s) request on top of the host rules: under file://
any such request is an attempt to reach another host.  On every page:

* no request leaves the disk, none fails (a missing file is a failed request),
  no console error;
* MathJax typeset every formula (no raw TeX left), every image loaded, every
  embedded widget rendered;
* every kernel-free interactive figure (``data-ehdob-frames``) changes its
  frame when its slider moves;
* every self-check judges a wrong and a right answer typed into it
  (tests/test_selfcheck.py, :func:`type_wrong_and_right`);

and Sphinx's search page finds a chapter from file:// (its index is loaded
with a script tag, searchindex.js).  A self-test proves the blocking catches a
page that asks a CDN.
"""
from __future__ import annotations

import re
import time

import pytest

import browser_support as bs
from test_selfcheck import pages_with_selfchecks, type_wrong_and_right

PAGES = bs.toc_pages()
BLOCK_ALL = ["http://*", "https://*", "ws://*", "wss://*", "ftp://*"]
FRAMES_TAG = re.compile(r"<[a-zA-Z][^>]*\sdata-ehdob-frames(?:[\s=>/])")


@pytest.fixture(scope="module")
def offline(chromium):
    """The session's chromium with every network request blocked (lifted afterwards)."""
    chromium.execute_cdp_cmd("Network.enable", {})
    chromium.execute_cdp_cmd("Network.setBlockedURLs", {"urls": BLOCK_ALL})
    try:
        yield chromium
    finally:
        chromium.execute_cdp_cmd("Network.setBlockedURLs", {"urls": []})


def _problems(rep: bs.PageReport) -> list[str]:
    out = []
    if rep.foreign_requests:
        out.append(f"network requests (blocked): {rep.foreign_requests}")
    if rep.failed_requests:
        out.append(f"failed requests: {rep.failed_requests}")
    if rep.console_errors:
        out.append(f"console errors: {rep.console_errors}")
    if rep.math_unrendered or (rep.math_elements and not rep.mjx_containers):
        out.append(f"{rep.math_unrendered} of {rep.math_elements} math elements not typeset")
    if rep.raw_tex:
        out.append(f"raw TeX: {rep.raw_tex}")
    if rep.broken_images:
        out.append(f"images missing or empty: {rep.broken_images}")
    if rep.widgets_rendered != rep.widget_views:
        out.append(f"only {rep.widgets_rendered} of {rep.widget_views} widgets rendered")
    return out


@pytest.mark.browser
def test_every_page_works_from_file_without_network(offline, book_html_dir):
    root = book_html_dir.resolve().as_uri() + "/"
    selfchecks = pages_with_selfchecks(book_html_dir)
    assert selfchecks, "no self-check on any page"
    failures, checked = {}, {"frames": 0, "selfchecks": 0}
    for doc in PAGES:
        rep = bs.load_page(offline, f"{root}{doc}.html", root)
        problems = _problems(rep)
        html = (book_html_dir / f"{doc}.html").read_text(encoding="utf8")
        if FRAMES_TAG.search(html):
            for container in bs.find_frame_sliders(offline):
                try:
                    bs.assert_slider_changes_frame(offline, container)
                    checked["frames"] += 1
                except AssertionError as exc:
                    problems.append(f"interactive figure: {exc}")
        for qid in selfchecks.get(doc, []):
            bad = type_wrong_and_right(offline, qid)
            checked["selfchecks"] += 1
            if bad:
                problems.append(f"self-check {bad}")
        if problems:
            failures[doc] = problems
    assert not failures, "pages that need the network or fail from file://:\n" + "\n".join(
        f"{doc}:\n  " + "\n  ".join(p) for doc, p in failures.items())
    assert checked["frames"] >= 1, "no kernel-free interactive figure was exercised"
    assert checked["selfchecks"] == sum(map(len, selfchecks.values()))


@pytest.mark.browser
def test_search_works_from_file(offline, book_html_dir):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    root = book_html_dir.resolve().as_uri() + "/"
    rep = bs.load_page(offline, f"{root}search.html?q=disturbance+observer", root)
    assert not _problems(rep), _problems(rep)
    WebDriverWait(offline, 30).until(
        lambda d: d.find_elements(By.CSS_SELECTOR, "#search-results li a")
        or "did not match" in (d.find_element(By.ID, "search-results").text or ""))
    links = [a.get_attribute("href") for a in offline.find_elements(By.CSS_SELECTOR, "#search-results li a")]
    assert any("02-disturbance-observer" in h for h in links), f"search found no chapter 2 page: {links[:10]}"
    assert all(h.startswith("file://") for h in links), links[:5]


SELFTEST_CDN_PAGE = """<!doctype html><html><head><meta charset="utf-8"><link rel="icon" href="data:,">
<script src="https://cdn.jsdelivr.net/npm/nothing@1/nothing.js"></script></head>
<body><p>offline?</p><img src="missing-figure.png" alt="a figure that is not there"></body></html>
"""


@pytest.mark.browser
def test_selftest_blocking_catches_a_cdn_request(offline, tmp_path):
    (tmp_path / "cdn.html").write_text(SELFTEST_CDN_PAGE, encoding="utf8")
    root = tmp_path.resolve().as_uri() + "/"
    rep = bs.load_page(offline, root + "cdn.html", root)
    problems = _problems(rep)
    assert any("cdn.jsdelivr.net" in p for p in problems), problems
    assert any("missing-figure.png" in p for p in problems), problems
