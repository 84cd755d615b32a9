"""The book build fails on a cell error or a Sphinx warning -- and only then.

Each case builds a tiny copy of the book in tmp_path with the real
book/_config.yml, the real local extension (book/_ext) and the real build
script (scripts/build_book.sh, with EHDOB_SKIP_SETUP=1 so it uses this
environment), so what is tested is exactly what the README's build command
runs.  The passing case proves the failing ones fail for the injected reason,
not because the copy is broken.
"""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
BOOK = ROOT / "book"


def _notebook(*sources: str) -> dict:
    return {
        "cells": [{"cell_type": "markdown", "id": "title", "metadata": {},
                   "source": "# Tiny chapter\n\nSome math: $\\frac{a}{b}$."}]
        + [{"cell_type": "code", "id": f"code-{i}", "execution_count": None, "metadata": {}, "outputs": [],
            "source": src} for i, src in enumerate(sources)],
        "metadata": {"kernelspec": {"name": "python3", "display_name": "Python 3", "language": "python"},
                     "language_info": {"name": "python"}},
        "nbformat": 4,
        "nbformat_minor": 5,
    }


GOOD_CELL = "x = 6 * 7\nassert x == 42\nprint('the answer is', x)"
FAILING_CELL = "raise RuntimeError('injected failure for the build test')"
SETUP_CELL = "from ehdob_core import chapter\nchapter.setup()"
#: A declared figure (tests/reader_view.py counts it from this metadata).
FIGURE_CELL = {
    "cell_type": "code", "execution_count": None, "outputs": [], "id": "fig-cell",
    "metadata": {"mystnb": {"figure": {"caption": "A sine wave.", "name": "fig-tiny-sine"},
                            "image": {"alt": "One period of a sine wave."}}},
    "source": "import numpy as np\nimport matplotlib.pyplot as plt\nt = np.linspace(0, 1, 50)\n"
              "fig, ax = plt.subplots(figsize=(4, 2))\nax.plot(t, np.sin(2 * np.pi * t))\nplt.show()",
}


def _make_book(dest: Path, *, cells=(GOOD_CELL,), figure: bool = False, sphinx_warning: bool = False) -> Path:
    """A copy of the book's configuration (real _config.yml, _ext, bibliography) with one chapter."""
    book = dest / "book"
    book.mkdir()
    shutil.copy2(BOOK / "_config.yml", book / "_config.yml")
    shutil.copy2(BOOK / "references.bib", book / "references.bib")
    shutil.copytree(BOOK / "_ext", book / "_ext", ignore=shutil.ignore_patterns("__pycache__"))
    if (BOOK / "_static").is_dir():
        shutil.copytree(BOOK / "_static", book / "_static")
    vendor = BOOK / "_vendor"
    if not (vendor / ".stamp").is_file():
        pytest.fail("book/_vendor is missing: run `bash scripts/fetch_assets.sh` (scripts/build_book.sh does it)",
                    pytrace=False)
    (book / "_vendor").symlink_to(vendor, target_is_directory=True)
    (book / "_toc.yml").write_text("format: jb-book\nroot: intro\nparts:\n  - caption: Chapters\n    numbered: true\n"
                                   "    chapters:\n      - file: notebooks/tiny\n", encoding="utf8")
    intro = "# Tiny book\n\nA copy of the book's configuration with one chapter.\n"
    if sphinx_warning:
        intro += "\nSee {ref}`a-label-that-does-not-exist`.\n"
    (book / "intro.md").write_text(intro, encoding="utf8")
    (book / "notebooks").mkdir()
    nb = _notebook(*cells)
    if figure:
        nb["cells"].append(FIGURE_CELL)
    (book / "notebooks" / "tiny.ipynb").write_text(json.dumps(nb, indent=1), encoding="utf8")
    return book


def _build(book: Path, **env_extra) -> subprocess.CompletedProcess:
    env = dict(os.environ)
    env.update(EHDOB_BOOK_DIR=str(book), EHDOB_SKIP_SETUP="1", EHDOB_VENV=sys.prefix, **env_extra)
    return subprocess.run(
        ["bash", str(ROOT / "scripts" / "build_book.sh")],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=600, check=False,
    )


def _log(proc: subprocess.CompletedProcess) -> str:
    return (proc.stdout or "") + "\n" + (proc.stderr or "")


def test_clean_copy_builds(clean_tiny_book):
    book, proc = clean_tiny_book
    assert proc.returncode == 0, f"the clean copy must build:\n{_log(proc)[-4000:]}"
    index = book / "_build" / "html" / "index.html"
    assert index.is_file()
    assert proc.stdout.strip().splitlines()[-1] == str(index), "build_book.sh must print index.html's absolute path last"
    page = (book / "_build" / "html" / "notebooks" / "tiny.html").read_text(encoding="utf8")
    assert "the answer is 42" in page, "the notebook was not executed during the build"


def test_failing_cell_fails_the_build(tmp_path):
    book = _make_book(tmp_path, cells=(GOOD_CELL, FAILING_CELL))
    proc = _build(book)
    log = _log(proc)
    assert proc.returncode != 0, f"a cell error must fail the build:\n{log[-4000:]}"
    assert "injected failure for the build test" in log, f"failed, but not because of the injected cell:\n{log[-4000:]}"


def test_sphinx_warning_fails_the_build(faulty_tiny_book):
    _, proc = faulty_tiny_book
    log = _log(proc)
    assert proc.returncode != 0, f"a Sphinx warning must fail the build (-W):\n{log[-4000:]}"
    assert "a-label-that-does-not-exist" in log, f"failed, but not because of the injected warning:\n{log[-4000:]}"


# ----------------------------------------------------------------------------- the notebook tests too
def _nbval(nb_path: Path) -> subprocess.CompletedProcess:
    """Run the project's pytest configuration (nbval flags from pyproject.toml) on one notebook."""
    return subprocess.run(
        [sys.executable, "-m", "pytest", "-c", str(ROOT / "pyproject.toml"), "--rootdir", str(ROOT),
         "-p", "no:cacheprovider", "-q", str(nb_path)],
        cwd=ROOT, capture_output=True, text=True, timeout=600, check=False,
    )


@pytest.mark.parametrize("failing", [False, True], ids=["clean-notebook-passes", "failing-cell-fails"])
def test_nbval_catches_a_failing_cell(tmp_path, failing):
    nb = tmp_path / "copy.ipynb"
    cells = [GOOD_CELL] + ([FAILING_CELL] if failing else [])
    nb.write_text(json.dumps(_notebook(*cells), indent=1), encoding="utf8")
    proc = _nbval(nb)
    log = _log(proc)
    if failing:
        assert proc.returncode == 1, f"nbval must fail on the injected cell:\n{log[-3000:]}"
        assert "injected failure for the build test" in log, log[-3000:]
    else:
        assert proc.returncode == 0, f"the clean notebook must pass nbval:\n{log[-3000:]}"
        assert "1 passed" in log, log[-3000:]   # nbval: one test per code cell
