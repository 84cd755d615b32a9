"""The reader's view of the built book: every figure shown, nothing a reader should not see.

For every page of book/_toc.yml, in headless chromium at 1280 px and 400 px
(a laptop and a phone), the page fails when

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

import json
import os
import shutil
import subprocess
import sys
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
            view = rv.view_page(chromium, f"{book_url}{docname}.html", width)
            shots.append(bs.save_full_screenshot(
                chromium, artifacts_dir / "reader" / f"{docname.replace('/', '__')}-{width}.png"))
            problems += rv.page_problems(view, figures)
    finally:
        chromium.set_window_size(1280, 1600)
    assert not problems, f"{docname} (screenshots {[str(s) for s in shots]}):\n  " + "\n  ".join(problems)


# ----------------------------------------------------------------------------- the checks can fail
FIGURE_CELL = {
    "cell_type": "code", "execution_count": None, "outputs": [], "id": "fig-cell",
    "metadata": {"mystnb": {"figure": {"caption": "A sine wave.", "name": "fig-tiny-sine"},
                            "image": {"alt": "One period of a sine wave."}}},
    "source": "import numpy as np\nimport matplotlib.pyplot as plt\nt = np.linspace(0, 1, 50)\n"
              "fig, ax = plt.subplots(figsize=(4, 2))\nax.plot(t, np.sin(2 * np.pi * t))\nplt.show()",
}


def _tiny_book(dest: Path, with_setup: bool) -> Path:
    book = dest / "book"
    book.mkdir()
    for name in ("_config.yml", "references.bib"):
        shutil.copy2(BOOK / name, book / name)
    shutil.copytree(BOOK / "_ext", book / "_ext", ignore=shutil.ignore_patterns("__pycache__"))
    if (BOOK / "_static").is_dir():
        shutil.copytree(BOOK / "_static", book / "_static")
    (book / "_vendor").symlink_to(BOOK / "_vendor", target_is_directory=True)
    (book / "_toc.yml").write_text("format: jb-book\nroot: intro\nparts:\n  - caption: Chapters\n    numbered: true\n"
                                   "    chapters:\n      - file: notebooks/tiny\n", encoding="utf8")
    (book / "intro.md").write_text("# Tiny book\n\nOne chapter.\n", encoding="utf8")
    (book / "notebooks").mkdir()
    setup = "from ehdob_core import chapter\nchapter.setup()" if with_setup else "print('no chapter.setup()')"
    nb = {"cells": [{"cell_type": "markdown", "id": "t", "metadata": {}, "source": "# Tiny\n\nA sine wave (a reference to it would fail the build when it is missing)."},
                    {"cell_type": "code", "execution_count": None, "outputs": [], "id": "s", "metadata": {},
                     "source": setup},
                    FIGURE_CELL],
          "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"},
                       "language_info": {"name": "python"}},
          "nbformat": 4, "nbformat_minor": 5}
    (book / "notebooks" / "tiny.ipynb").write_text(json.dumps(nb, indent=1), encoding="utf8")
    env = dict(os.environ, EHDOB_BOOK_DIR=str(book), EHDOB_SKIP_SETUP="1", EHDOB_VENV=sys.prefix,
               MPLBACKEND="Agg")    # the environment of the old build script: the bug
    proc = subprocess.run(["bash", str(ROOT / "scripts" / "build_book.sh")], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return book


@pytest.mark.browser
@pytest.mark.parametrize("with_setup", [False, True], ids=["bug-put-back-fails", "chapter-setup-passes"])
def test_reader_checks_catch_missing_figures(with_setup, tmp_path, chromium):
    book = _tiny_book(tmp_path, with_setup)
    src = book / "notebooks" / "tiny.ipynb"
    figures = rv.notebook_figures(src, book / "_build" / "jupyter_execute" / "notebooks" / "tiny.ipynb")
    with bs.serve_directory(book / "_build" / "html") as url:
        view = rv.view_page(chromium, url + "notebooks/tiny.html", 1280)
    problems = rv.figure_problems(figures) + rv.page_problems(view, figures)
    chromium.set_window_size(1280, 1600)
    if with_setup:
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
