#!/usr/bin/env python3
"""Convert a chapter notebook from ``{glue:text}`` numbers to MyST ``{eval}`` numbers.

Why: ``{glue:text}`key:.2f``` renders only in the built book; in JupyterLab or
Notebook 7 (with jupyterlab-myst) the reader sees the raw markup.  MyST-NB's
``{eval}`` role renders in both, but it takes a plain variable name
(``^[a-zA-Z_][a-zA-Z0-9_]*$``), so every number is formatted into a string
variable first.

What it does, for one notebook (in place; keeps cell ids, tags and metadata):

* every statement ``glue("key", EXPR, display=False)`` in a code cell whose
  key a markdown cell shows with ``{glue:text}`key[:spec]``` (or ``{glue}`` /
  ``{glue:}``) becomes ``key_txt = f"{EXPR:spec}"`` (``f"{EXPR}"`` without a
  spec), at the same place and indentation;
* every such role in the markdown becomes ``{eval}`key_txt```;
* ``from myst_nb import glue`` is dropped when no ``glue(`` call is left;
* the notebook metadata gets ``"mystnb": {"execution_mode": "inline"}``
  (MyST-NB evaluates ``{eval}`` only in inline mode; the other chapters keep
  the cached execution).

Refuses (exit 1, nothing written) when a key is shown with two different
format specs, or a glued key is shown in markdown but never glued by a
top-level ``glue(...)`` statement.  ``{glue:figure}`` and ``{glue:md}`` are
left alone and reported.

Usage: ``python scripts/glue_to_eval.py notebooks/05-interactive-tuning.ipynb``
"""
from __future__ import annotations

import ast
import json
import re
import sys
from pathlib import Path

ROLE = re.compile(r"\{glue(?::text|:)?\}`([a-zA-Z_][a-zA-Z0-9_]*)(?::([^`]*))?`")
OTHER = re.compile(r"\{glue:(figure|md|math)\}")


def _src(cell) -> str:
    s = cell["source"]
    return "".join(s) if isinstance(s, list) else s


def _set_src(cell, text: str) -> None:
    """Store the source in the cell's own form (nbformat allows a list of lines or one string)."""
    cell["source"] = text.splitlines(keepends=True) if isinstance(cell["source"], list) else text


def convert(path: Path) -> list[str]:
    nb = json.loads(path.read_text(encoding="utf8"))
    notes: list[str] = []
    specs: dict[str, str | None] = {}
    for cell in nb["cells"]:
        if cell["cell_type"] != "markdown":
            continue
        text = _src(cell)
        for m in ROLE.finditer(text):
            key, spec = m.group(1), m.group(2)
            if key in specs and specs[key] != spec:
                raise SystemExit(f"{path}: {key!r} is shown with two formats {specs[key]!r} and {spec!r}")
            specs[key] = spec
        for m in OTHER.finditer(text):
            notes.append(f"left alone: {{glue:{m.group(1)}}} in cell {cell.get('id')}")
    converted: set[str] = set()
    for cell in nb["cells"]:
        if cell["cell_type"] != "code":
            continue
        text = _src(cell)
        try:
            tree = ast.parse(text)
        except SyntaxError:          # cell magics etc.
            continue
        lines = text.split("\n")
        edits = []
        for node in ast.walk(tree):
            if not (isinstance(node, ast.Expr) and isinstance(node.value, ast.Call)):
                continue
            call = node.value
            if not (isinstance(call.func, ast.Name) and call.func.id == "glue") or len(call.args) < 2:
                continue
            if not (isinstance(call.args[0], ast.Constant) and call.args[0].value in specs):
                continue
            key = call.args[0].value
            expr = ast.get_source_segment(text, call.args[1])
            spec = specs[key]
            indent = lines[node.lineno - 1][: len(lines[node.lineno - 1]) - len(lines[node.lineno - 1].lstrip())]
            fstring = f'f"{{{expr}:{spec}}}"' if spec else f'f"{{{expr}}}"'
            if '"' in expr:
                fstring = "f'" + fstring[2:-1] + "'"
                if "'" in expr:
                    fstring = f"format({expr}, {spec!r})" if spec else f"str({expr})"
            edits.append((node.lineno, node.end_lineno, f"{indent}{key}_txt = {fstring}"))
            converted.add(key)
        for start, end, new in sorted(edits, reverse=True):
            lines[start - 1:end] = [new]
        new_text = "\n".join(lines)
        if "glue(" not in new_text:
            new_text = re.sub(r"^from myst_nb import glue\n", "", new_text, flags=re.M)
        _set_src(cell, new_text)
    missing = sorted(set(specs) - converted)
    if missing:
        raise SystemExit(f"{path}: shown in markdown but not glued by a plain glue(...) statement: {missing}")
    for cell in nb["cells"]:
        if cell["cell_type"] == "markdown":
            _set_src(cell, ROLE.sub(lambda m: f"{{eval}}`{m.group(1)}_txt`", _src(cell)))
    nb.setdefault("metadata", {}).setdefault("mystnb", {})["execution_mode"] = "inline"
    path.write_text(json.dumps(nb, indent=1, ensure_ascii=False) + "\n", encoding="utf8")
    notes.append(f"converted {len(converted)} numbers: {', '.join(sorted(converted))}")
    return notes


if __name__ == "__main__":
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    for arg in sys.argv[1:]:
        for note in convert(Path(arg)):
            print(f"{arg}: {note}")
