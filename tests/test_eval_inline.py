"""Chapters executed inline (for MyST-NB's {eval} role) keep the build's strictness.

A chapter that uses ``{eval}`` sets ``"mystnb": {"execution_mode": "inline"}``
in its notebook metadata; MyST-NB then executes it while parsing, without
jupyter-cache.  This checks that such a chapter still fails the ``-W`` build
on a cell error (book/_config.yml's raise_on_error and timeout reach the
inline client), and that the built book shows the evaluated numbers.
"""
from __future__ import annotations

import json
import re

from test_book_build import _build, _log, _make_book, _notebook


def test_failing_cell_in_an_inline_notebook_fails_the_build(tmp_path):
    book = _make_book(tmp_path)
    nb = _notebook("x_txt = f'{6 * 7:d}'", "raise RuntimeError('injected inline failure')")
    nb["metadata"]["mystnb"] = {"execution_mode": "inline"}
    nb["cells"].append({"cell_type": "markdown", "id": "md-eval", "metadata": {}, "source": "x is {eval}`x_txt`."})
    (book / "notebooks" / "tiny.ipynb").write_text(json.dumps(nb, indent=1), encoding="utf8")
    proc = _build(book)
    log = _log(proc)
    assert proc.returncode != 0, f"a cell error in an inline notebook must fail the build:\n{log[-4000:]}"
    assert "injected inline failure" in log, f"failed, but not because of the injected cell:\n{log[-4000:]}"


def test_built_primer_shows_evaluated_numbers(book_html_dir):
    page = (book_html_dir / "notebooks" / "02b-sliding-mode-primer.html").read_text(encoding="utf8")
    prose = re.sub(r"(?s)<div class=\"cell_input.*?</div>\s*</div>", "", page)   # without the code cells
    prose = re.sub(r"<[^>]+>", "", prose)
    assert "{eval}" not in prose
    m = re.search(r"arrives after (\d+\.\d\d) s \(exactly the bound, (\d+\.\d\d) s\)", prose)
    assert m and m.group(1) == m.group(2), "the primer's reaching-time numbers are not in the built page"
