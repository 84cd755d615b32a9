"""The chapters import and narrate (issue #15): figures are drawn by ehdob_core.figures, numerics live in the package.

Read from the committed notebooks (``notebooks/*.ipynb``):

* no code cell draws: no ``plt.subplots`` / ``plt.figure`` and no plotting or
  axis-styling calls on axes (``ax.plot(...)``, ``ax[0].set_ylabel(...)``):
  every figure of the book is a function of :mod:`ehdob_core.figures` (or of
  the explorers, frames and dashboard modules), tested in ``tests/test_figures_*``;
* a chapter defines a function only where it teaches or formats text, each
  named below with its reason; a new ``def`` or ``lambda`` in a chapter fails
  here until it is moved into the package (with a test) or listed with its reason;
* the figure checker finds a drawing call and a new function (so the tests can fail).
"""
from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
CHAPTERS = sorted((ROOT / "notebooks").glob("*.ipynb"))

#: Functions a chapter may define, with the reason it is not in the package.
TAUGHT_OR_TEXT = {
    ("01-plant-and-loads", "J_ratio_at"): "the text's inversion of the ω_h shift (one line of algebra the reader follows)",
    ("02-disturbance-observer", "ms"): "formats seconds as ms for the text",
    ("02b-sliding-mode-primer", "d_sin"): "the disturbance the primer teaches with (its definition is the lesson)",
    ("02b-sliding-mode-primer", "d_big"): "the disturbance larger than the gain, defined where the lesson shows it",
    ("03-global-sliding-mode", "fmt_k"): "formats a gain vector for the printed comparison",
    ("06-going-digital", "loop_by_hand"): "the sampled loop re-derived from its blocks, asserted equal to the package",
    ("06-going-digital", "holds"): "the exercise's yes/no question, one call of digital.diverges",
}

DRAWING = re.compile(r"plt\.(subplots|figure|subplot)\(|\bax\w*(\[[^\]]*\])*\.(plot|semilogx|semilogy|loglog|step|"
                     r"scatter|fill_between|bar|hist|axhline|axvline|text|legend|grid|set_\w+)\(")
DEFINES = re.compile(r"^\s*def (\w+)\s*\(|^\s*(\w+)\s*=\s*lambda\b", re.M)


def _code_cells(path: Path) -> list[str]:
    nb = json.loads(path.read_text(encoding="utf-8"))
    return ["".join(c["source"]) for c in nb["cells"] if c["cell_type"] == "code"]


def drawing_calls(sources) -> list[str]:
    return [m.group(0) for src in sources for m in DRAWING.finditer(src)]


def defined_functions(sources) -> list[str]:
    return [m.group(1) or m.group(2) for src in sources for m in DEFINES.finditer(src)]


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_no_chapter_draws_a_figure_itself(path):
    calls = drawing_calls(_code_cells(path))
    assert not calls, f"{path.stem} draws in its cells ({calls[:5]}): move it into ehdob_core.figures"


@pytest.mark.parametrize("path", CHAPTERS, ids=lambda p: p.stem)
def test_a_chapter_defines_only_what_it_teaches(path):
    extra = [f for f in defined_functions(_code_cells(path)) if (path.stem, f) not in TAUGHT_OR_TEXT]
    assert not extra, (f"{path.stem} defines {extra}: move the numerics into ehdob_core (with a test), or list "
                       "the function in TAUGHT_OR_TEXT with the reason it belongs to the chapter")


def test_every_listed_function_still_exists():
    found = {(p.stem, f) for p in CHAPTERS for f in defined_functions(_code_cells(p))}
    assert set(TAUGHT_OR_TEXT) <= found, set(TAUGHT_OR_TEXT) - found


def test_the_checkers_find_drawing_and_definitions():
    cells = ["fig, ax = plt.subplots(1, 2)\nax[0].semilogx(w, m)\nax[1].set_ylabel('x')",
             "def noise_gain(A):\n    return 1\nf = lambda x: x"]
    assert len(drawing_calls(cells)) == 3
    assert defined_functions(cells) == ["noise_gain", "f"]
    assert not drawing_calls(["figs.spectral_radius_vs_Ts(Ts, rho, Tc)\nplt.show()", "r.rms(1, 2)"])


def _book_chapters() -> list[str]:
    """Notebook names of the numbered chapters, in the book's order (book/_toc.yml)."""
    toc = (ROOT / "book" / "_toc.yml").read_text(encoding="utf-8")
    numbered = toc[toc.index("numbered: true"):]
    return re.findall(r"file: notebooks/([\w-]+)", numbered)


def _figure_cells(stem: str) -> int:
    nb = json.loads((ROOT / "notebooks" / f"{stem}.ipynb").read_text(encoding="utf-8"))
    return sum(1 for c in nb["cells"] if c["cell_type"] == "code" and "figure" in c["metadata"].get("mystnb", {}))


@pytest.mark.parametrize("module", sorted(p.stem for p in (ROOT / "ehdob_core" / "figures").glob("[a-z]*.py")))
def test_figure_docstrings_use_the_books_numbers(module):
    # "Fig. 7.3" in ehdob_core.figures.<module> is the book's number: chapter of the module's notebook
    # (the primer is chapter 3, so notebook 06 is chapter 7), figure within the chapter's declared figures
    src = (ROOT / "ehdob_core" / "figures" / f"{module}.py").read_text(encoding="utf-8")
    stem = re.search(r"notebooks/([\w-]+)", src).group(1)
    chapter = _book_chapters().index(stem) + 1
    phrases = re.findall(r"\bFigs?\. ((?:\d+\.\d+(?:, | and |-|–)?)+)", src)     # "Fig. 7.3", "Figs. 5.1, 5.2"
    cited = [(int(a), int(b)) for ph in phrases for a, b in re.findall(r"(\d+)\.(\d+)", ph)]
    assert cited, f"{module} names no book figure"
    wrong = [f"{a}.{b}" for a, b in cited if a != chapter or not 1 <= b <= _figure_cells(stem)]
    assert not wrong, f"{module} ({stem}, chapter {chapter}, {_figure_cells(stem)} figures) cites Fig. {wrong}"
