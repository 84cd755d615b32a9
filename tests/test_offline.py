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
page that asks a CDN.  The pages are visited once for this file and
tests/test_a11y.py together (tests/page_visit.py, fixture ``book_visit``).
"""
from __future__ import annotations

import pytest

import browser_support as bs
from page_visit import BLOCK_ALL, offline_problems


@pytest.mark.browser
def test_every_page_works_from_file_without_network(book_visit):
    failures = book_visit["offline"]
    assert not failures, "pages that need the network or fail from file://:\n" + "\n".join(
        f"{doc}:\n  " + "\n  ".join(p) for doc, p in failures.items())
    assert book_visit["frames"] >= 1, "no kernel-free interactive figure was exercised"
    assert book_visit["selfchecks_expected"] >= 10
    assert book_visit["selfchecks"] == book_visit["selfchecks_expected"]


@pytest.fixture
def offline(chromium):
    chromium.execute_cdp_cmd("Network.enable", {})
    chromium.execute_cdp_cmd("Network.setBlockedURLs", {"urls": BLOCK_ALL})
    try:
        yield chromium
    finally:
        chromium.execute_cdp_cmd("Network.setBlockedURLs", {"urls": []})


@pytest.mark.browser
def test_search_works_from_file(offline, book_html_dir):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import WebDriverWait

    root = book_html_dir.resolve().as_uri() + "/"
    rep = bs.load_page(offline, f"{root}search.html?q=disturbance+observer", root)
    assert not offline_problems(rep), offline_problems(rep)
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
    problems = offline_problems(bs.load_page(offline, root + "cdn.html", root))
    assert any("cdn.jsdelivr.net" in p for p in problems), problems
    assert any("missing-figure.png" in p for p in problems), problems
