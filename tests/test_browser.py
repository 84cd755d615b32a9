"""The built book's HTML, and self-tests of the browser checks.

The static checks here read the built HTML (no remote asset, every TOC page
built).  The page checks themselves run where each page is visited anyway:
tests/test_reader_view.py (served on 127.0.0.1: requests, console, MathJax,
images, widgets, and what a reader sees at two widths) and
tests/test_offline.py / tests/test_a11y.py (opened as file:// with the
network blocked: the same, plus axe, sliders and self-checks), so each page is
loaded as few times as possible.  The self-tests below prove that the load
checks (tests/browser_support.py) and the slider check can fail.
"""
from __future__ import annotations

import re

import pytest

import browser_support as bs

PAGES = bs.toc_pages()


def _artifact_name(docname: str) -> str:
    return docname.replace("/", "__") + ".png"


# ----------------------------------------------------------------------------- static (no browser)
FRAMES_TAG = re.compile(r"<[a-zA-Z][^>]*\sdata-ehdob-frames(?:[\s=>/])")  # an element, not prose about it
REMOTE_ASSET = re.compile(r"<(?:script|link|img|iframe)\b[^>]*\b(?:src|href)=[\"'](?:https?:)?//", re.I)


def test_no_remote_scripts_styles_or_images(book_html_dir):
    """No <script>, <link>, <img> or <iframe> of the built HTML points off the machine."""
    offenders = {}
    for html in sorted(book_html_dir.rglob("*.html")):
        hits = [m.group(0) for m in REMOTE_ASSET.finditer(html.read_text(encoding="utf8", errors="replace"))]
        if hits:
            offenders[str(html.relative_to(book_html_dir))] = hits[:5]
    assert not offenders, f"remote assets in the built HTML: {offenders}"


def test_every_toc_page_was_built(book_html_dir):
    missing = [d for d in PAGES if not (book_html_dir / f"{d}.html").is_file()]
    assert not missing, f"pages in book/_toc.yml without HTML (rebuild with scripts/build_book.sh): {missing}"


# ----------------------------------------------------------------------------- per page, in chromium
# ----------------------------------------------------------------------------- self-tests of the checks
SELFTEST_BAD_PAGE = r"""<!doctype html><html><head><meta charset="utf-8">
<link rel="icon" href="data:,">
<script src="https://cdn.jsdelivr.net/npm/nothing@1/nothing.js"></script>
</head><body>
<p>raw math left: \frac{a}{b}</p>
<img src="missing.png" alt="missing">
<script>console.error("injected console error");</script>
</body></html>
"""

_SVG = ("data:image/svg+xml;utf8,<svg xmlns='http://www.w3.org/2000/svg' width='120' height='60'>"
        "<rect width='120' height='60' fill='{}'/></svg>")
SELFTEST_FRAMES_PAGE = """<!doctype html><html><head><meta charset="utf-8"><link rel="icon" href="data:,"></head><body>
<div id="good" data-ehdob-frames="3" style="width:200px;padding:8px">
  <input type="range" min="0" max="2" step="1" value="0">
  <img src="{f0}" width="120" height="60" alt="frame">
</div>
<div id="stuck" data-ehdob-frames="3" style="width:200px;padding:8px">
  <input type="range" min="0" max="2" step="1" value="0" style="display:none">
  <img src="{f0}" width="120" height="60" alt="frame">
</div>
<script>
const frames = [{frames}];
const good = document.querySelector('#good');
good.querySelector('input').addEventListener('input', e => {{ good.querySelector('img').src = frames[+e.target.value]; }});
</script></body></html>
"""


@pytest.mark.browser
def test_selftest_page_checks_catch_breakage(chromium, tmp_path):
    (tmp_path / "bad.html").write_text(SELFTEST_BAD_PAGE, encoding="utf8")
    with bs.serve_directory(tmp_path) as url:
        rep = bs.load_page(chromium, url + "bad.html", url)
    assert any("cdn.jsdelivr.net" in r for r in rep.foreign_requests), rep
    assert any("missing.png" in r for r in rep.failed_requests), rep
    assert any("injected console error" in e for e in rep.console_errors), rep
    assert rep.raw_tex, rep
    assert rep.broken_images, rep


@pytest.mark.browser
def test_selftest_slider_check(chromium, tmp_path):
    colours = ["red", "green", "blue"]
    frames = [_SVG.format(c) for c in colours]
    page = SELFTEST_FRAMES_PAGE.format(f0=frames[0], frames=",".join(f'"{f}"' for f in frames))
    (tmp_path / "frames.html").write_text(page, encoding="utf8")
    with bs.serve_directory(tmp_path) as url:
        bs.load_page(chromium, url + "frames.html", url)
        good, stuck = bs.find_frame_sliders(chromium)
        result = bs.assert_slider_changes_frame(chromium, good)
        assert result["value_after"] != result["value_before"]
        with pytest.raises(Exception):   # hidden slider that drives nothing: must not pass
            bs.assert_slider_changes_frame(chromium, stuck, timeout=1.0)
