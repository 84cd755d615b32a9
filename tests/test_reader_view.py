"""The reader's view of the built book: every figure shown, nothing a reader should not see.

For every page of book/_toc.yml, served on 127.0.0.1 to headless chromium
(every other host unresolvable) at 1280 px and 400 px (a laptop and a phone),
the page fails when

* a request fails or leaves the local server, the console reports an error,
  MathJax leaves maths untypeset or raw TeX, an image does not load or an
  ipywidget does not render;
* it shows fewer rendered images than its notebook draws (counted from the
  notebook's figure metadata and its executed copy, independently of the
  page), or a figure without a numbered caption;
* an image has no alt text, or the alt text is a file name;
* an output area under a widget is empty;
* a display equation is wider than the content column (at 1280 px it must
  fit; at 400 px it may scroll inside its own box, never clip);
* the text contains a progress bar, an error print, a raw numpy repr, a
  timing of the build machine or "the plot below";
* a visible (not collapsed) code cell is longer than 15 lines.

A full-page screenshot of every page at both widths goes to
tests/artifacts/reader/.  The self-test builds a one-chapter copy of the book
with the figure bug put back (``MPLBACKEND=Agg`` in the build environment and
no ``chapter.setup()``) and requires the checks to fail on it, and the same
copy with ``chapter.setup()`` to pass them.
"""
from __future__ import annotations

from pathlib import Path

import pytest

import browser_support as bs
import reader_view as rv

ROOT = Path(__file__).resolve().parent.parent
BOOK = ROOT / "book"
PAGES = bs.toc_pages()
CHAPTERS = [p for p in PAGES if p.startswith("notebooks/")]


def _sources(docname: str, book: Path = BOOK) -> tuple[Path, Path]:
    """(notebook source, executed copy) of a chapter."""
    name = docname.split("/", 1)[1]
    return (ROOT / "notebooks" / f"{name}.ipynb",
            book / "_build" / "jupyter_execute" / "notebooks" / f"{name}.ipynb")


# ----------------------------------------------------------------------------- no browser needed
@pytest.mark.parametrize("docname", CHAPTERS)
def test_notebook_declares_and_draws_every_figure(docname, book_html_dir):
    """Each image a chapter draws is a declared, captioned figure, and each declared figure was drawn."""
    src, executed = _sources(docname)
    assert executed.is_file(), f"{executed} missing: build the book (scripts/build_book.sh)"
    problems = rv.figure_problems(rv.notebook_figures(src, executed))
    problems += [f"visible code cell too long: {c}" for c in rv.visible_code_cells_too_long(src)]
    assert not problems, f"{docname}:\n  " + "\n  ".join(problems)


# ----------------------------------------------------------------------------- in chromium
@pytest.mark.browser
@pytest.mark.parametrize("docname", PAGES)
def test_reader_view(docname, chromium, book_url, book_html_dir, artifacts_dir):
    figures = None
    if docname in CHAPTERS:
        figures = rv.notebook_figures(*_sources(docname))
    problems = []
    shots = []
    try:
        for width in rv.WIDTHS:
            url = f"{book_url}{docname}.html"
            if width == rv.WIDTHS[0]:
                # the first visit also checks what the served page loads (requests, console, MathJax, images)
                chromium.set_window_size(width, 1600)
                problems += rv.load_problems(bs.load_page(chromium, url, book_url))
                view = rv.view_page(chromium, None, width)
            else:
                view = rv.view_page(chromium, url, width)
            shots.append(bs.save_full_screenshot(
                chromium, artifacts_dir / "reader" / f"{docname.replace('/', '__')}-{width}.png"))
            problems += rv.page_problems(view, figures)
    finally:
        chromium.set_window_size(1280, 1600)
    assert not problems, f"{docname} (screenshots {[str(s) for s in shots]}):\n  " + "\n  ".join(problems)


# ----------------------------------------------------------------------------- the checks can fail
@pytest.mark.browser
@pytest.mark.parametrize("case", ["bug-put-back-fails", "chapter-setup-passes"])
def test_reader_checks_catch_missing_figures(case, request, chromium):
    """The figure bug put back (no chapter.setup(), MPLBACKEND=Agg) fails the checks; chapter.setup() passes them."""
    book, proc = request.getfixturevalue("faulty_tiny_book" if case.startswith("bug") else "clean_tiny_book")
    page = book / "_build" / "html" / "notebooks" / "tiny.html"
    assert page.is_file(), proc.stdout[-3000:] + proc.stderr[-3000:]
    figures = rv.notebook_figures(book / "notebooks" / "tiny.ipynb",
                                  book / "_build" / "jupyter_execute" / "notebooks" / "tiny.ipynb")
    with bs.serve_directory(book / "_build" / "html") as url:
        view = rv.view_page(chromium, url + "notebooks/tiny.html", 1280)
    problems = rv.figure_problems(figures) + rv.page_problems(view, figures)
    chromium.set_window_size(1280, 1600)
    if case.startswith("chapter"):
        assert not problems, problems
    else:
        assert any("drew no image" in p for p in problems), problems
        assert any("not shown on the page" in p for p in problems), problems
        assert any("rendered images, the notebook draws 1" in p for p in problems), problems


def test_text_checks_catch_diagnostics():
    """The text patterns catch what the issue found in the book (and not ordinary prose)."""
    bad = ["100%|██████████| 800/800 [00:03<00:00, 227.10it/s]", "800 runs in 3.7 s",
           "median of 6 updates: 32 ms", "ValueError: tau must be > 0",
           "poles [-1.799954e+04+0.j -1.381e+00+1.12e+00j]", "as the plots below show"]
    good = ["the critical sample time is 3.108 ms", "a 0.1 ms integration step", "Figure 2.3 shows the error",
            "RMS error 0.652 deg over 0-2 s"]
    hit = lambda s: [w for w, rx in rv.TEXT_PROBLEMS.items() if rx.search(s)]
    assert all(hit(s) for s in bad), {s: hit(s) for s in bad}
    assert not any(hit(s) for s in good), {s: hit(s) for s in good}
    assert rv.BAD_ALT.search("fig_01.png") and rv.BAD_ALT.search("") and rv.BAD_ALT.search("image")
    assert not rv.BAD_ALT.search("Tracking error of PID, PID+DOB and DOB+GSMC over 0-2 s")
