"""Committed notebooks are output-free, and the git filter keeps them so after a class.

* Every notebook in ``git ls-files`` is read as committed (``git show HEAD:<path>``,
  not the working copy): no outputs, no execution counts, no widget state, and
  already in the form the git filter writes (else it shows up as modified).
* The checker itself finds each of those (so the first test can fail).
* ``scripts/nbstripout_filter`` (the git clean filter of ``.gitattributes``)
  turns a notebook as a class leaves it — outputs, counts, widget state, the
  kernel's ``language_info`` — back into the committed bytes.
* git applies that filter to the notebooks (``scripts/setup_env.sh`` registers it).
* A Jupyter started from the venv saves the chapters as git stores them (the
  pre-save hook of ``scripts/jupyter_server_config.py``), and only the chapters.
"""
from __future__ import annotations

import copy
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
FILTER = ROOT / "scripts" / "nbstripout_filter"


def _git(*args: str) -> str:
    return subprocess.run(["git", "-C", str(ROOT), *args], check=True, capture_output=True, text=True).stdout


def _in_git() -> bool:
    if shutil.which("git") is None:
        return False
    try:
        return _git("rev-parse", "--is-inside-work-tree").strip() == "true"
    except subprocess.CalledProcessError:
        return False


def _require_git():
    if not _in_git():
        if os.environ.get("CI"):
            pytest.fail("CI is set but the project is not a git work tree: the committed notebooks cannot "
                        "be checked", pytrace=False)
        pytest.skip("not a git work tree (a downloaded copy): nothing committed to check")


def notebook_problems(nb: dict) -> list[str]:
    """What a committed notebook must not carry: outputs, execution counts, widget state."""
    out = []
    if "widgets" in nb.get("metadata", {}):
        out.append("notebook metadata holds widget state (metadata.widgets)")
    for i, cell in enumerate(nb.get("cells", [])):
        if cell.get("cell_type") != "code":
            continue
        if cell.get("outputs"):
            kinds = sorted({o.get("output_type", "?") for o in cell["outputs"]})
            out.append(f"cell {i} ({cell.get('id', 'no id')}) has {len(cell['outputs'])} output(s): {', '.join(kinds)}")
        if cell.get("execution_count") is not None:
            out.append(f"cell {i} ({cell.get('id', 'no id')}) has execution_count {cell['execution_count']}")
    return out


def _committed() -> dict[str, str]:
    paths = [p for p in _git("ls-files", "-z", "--", "*.ipynb").split("\0") if p]
    return {p: _git("show", f"HEAD:{p}") for p in paths if _committed_exists(p)}


def _committed_exists(path: str) -> bool:
    try:
        _git("cat-file", "-e", f"HEAD:{path}")
        return True
    except subprocess.CalledProcessError:          # added to the index, not committed yet
        return False


def test_committed_notebooks_have_no_outputs():
    _require_git()
    committed = _committed()
    assert any(p.startswith("notebooks/") for p in committed), "git lists no chapter notebook"
    bad = {p: notebook_problems(json.loads(text)) for p, text in committed.items()}
    bad = {p: v for p, v in bad.items() if v}
    assert not bad, ("committed notebooks with outputs (run `bash scripts/setup_env.sh` so git strips them, "
                     "then `git add --renormalize .`): "
                     + "; ".join(f"{p}: {', '.join(v[:3])}" for p, v in bad.items()))


def test_committed_notebooks_are_what_the_filter_writes():
    """Otherwise every clone shows a notebook "modified" as soon as git looks at it again."""
    _require_git()
    import io

    import nbformat

    hook_globals = __import__("runpy").run_path(str(ROOT / "scripts" / "jupyter_server_config.py"))
    from nbstripout import strip_output

    off = []
    for path, text in _committed().items():
        nb = strip_output(nbformat.reads(text, as_version=nbformat.NO_CONVERT), keep_output=False,
                          keep_count=False, keep_id=True, extra_keys=hook_globals["EXTRA_KEYS"])
        buf = io.StringIO()
        nbformat.write(nb, buf)
        if buf.getvalue() != text:
            off.append(path)
    assert not off, ("committed notebooks not in the git filter's form (source as one string, unsorted keys, "
                     "metadata): after `bash scripts/setup_env.sh`, run `git add --renormalize "
                     + " ".join(off) + "` and commit: " + ", ".join(off))


def _as_after_a_class(nb: dict) -> dict:
    """The notebook as Jupyter saves it after Run All and some slider moves."""
    nb = copy.deepcopy(nb)
    nb["metadata"]["widgets"] = {"application/vnd.jupyter.widget-state+json": {"state": {}, "version_major": 2,
                                                                                "version_minor": 0}}
    nb["metadata"].setdefault("language_info", {}).update(
        codemirror_mode={"name": "ipython", "version": 3}, file_extension=".py", mimetype="text/x-python",
        nbconvert_exporter="python", pygments_lexer="ipython3", version="3.11.7")
    n = 0
    for cell in nb["cells"]:
        if cell["cell_type"] == "markdown" and "{eval}" in "".join(cell["source"]):
            # what jupyterlab-myst stores for the {eval} roles of a rendered markdown cell
            cell["metadata"]["user_expressions"] = [{"expression": "x", "result": {
                "data": {"text/plain": "'42'"}, "metadata": {}, "status": "ok"}}]
        if cell["cell_type"] == "code":
            n += 1
            cell["execution_count"] = n
            cell["outputs"] = [{"output_type": "stream", "name": "stdout", "text": ["hello\n"]},
                               {"output_type": "display_data", "metadata": {},
                                "data": {"text/html": ['<div data-ehdob-frames="75">…</div>'],
                                         "text/plain": ["<HTML>"]}}]
            cell["metadata"]["execution"] = {"iopub.status.busy": "2026-01-01T00:00:00.000Z"}
    return nb


def test_checker_finds_outputs_counts_and_widget_state():
    nb = json.loads((ROOT / "notebooks" / "02-disturbance-observer.ipynb").read_text(encoding="utf8"))
    assert notebook_problems(nb) == []
    dirty = _as_after_a_class(nb)
    problems = notebook_problems(dirty)
    assert any("widget state" in p for p in problems)
    assert any("output(s)" in p for p in problems) and any("execution_count" in p for p in problems)


def test_filter_restores_the_committed_bytes(tmp_path):
    path = ROOT / "notebooks" / "05-interactive-tuning.ipynb"
    original = path.read_bytes()
    dirty = json.dumps(_as_after_a_class(json.loads(original)), indent=1, ensure_ascii=False) + "\n"
    env = dict(os.environ)
    env.setdefault("EHDOB_VENV", sys.prefix)
    res = subprocess.run(["sh", str(FILTER)], input=dirty.encode("utf8"), capture_output=True, cwd=ROOT,
                         env=env, check=True)
    assert b"NOT stripped" not in res.stderr, res.stderr.decode()
    assert res.stdout == original
    # the diff view (textconv) shows the same
    f = tmp_path / "x.ipynb"
    f.write_text(dirty, encoding="utf8")
    res = subprocess.run(["sh", str(FILTER), "--textconv", str(f)], capture_output=True, cwd=ROOT, env=env,
                         check=True)
    assert res.stdout == original


def test_git_sends_notebooks_through_the_filter():
    _require_git()
    attr = _git("check-attr", "filter", "diff", "--", "notebooks/02-disturbance-observer.ipynb")
    assert "filter: nbstripout" in attr and "diff: ipynb" in attr, attr
    try:
        clean = _git("config", "--get", "filter.nbstripout.clean").strip()
    except subprocess.CalledProcessError:
        clean = ""
    assert clean.endswith("sh scripts/nbstripout_filter"), (
        "git has no nbstripout filter registered for this clone: run `bash scripts/setup_env.sh`")


# ----------------------------------------------------------------------------- the Jupyter pre-save hook
def _hook():
    import runpy

    return runpy.run_path(str(ROOT / "scripts" / "jupyter_server_config.py"))["strip_chapter_outputs"]


class _Contents:
    root_dir = str(ROOT)


def _saved_bytes(model) -> bytes:
    """What Jupyter's FileContentsManager writes for a notebook model."""
    import io

    import nbformat

    buf = io.StringIO()
    nbformat.write(nbformat.from_dict(model["content"]), buf, version=nbformat.NO_CONVERT)
    return buf.getvalue().encode("utf8")


def test_jupyter_saves_chapters_as_git_stores_them(monkeypatch):
    monkeypatch.delenv("EHDOB_KEEP_OUTPUTS", raising=False)
    monkeypatch.delenv("EHDOB_CHAPTERS_DIR", raising=False)
    path = ROOT / "notebooks" / "05-interactive-tuning.ipynb"
    original = path.read_bytes()
    hook = _hook()
    model = {"type": "notebook", "content": _as_after_a_class(json.loads(original))}
    hook(model=model, path="notebooks/05-interactive-tuning.ipynb", contents_manager=_Contents())
    assert _saved_bytes(model) == original                       # the same bytes as the git filter gives
    # elsewhere (Save As outside notebooks/), or with EHDOB_KEEP_OUTPUTS, outputs are kept
    for rel, env in (("scratch/05-interactive-tuning.ipynb", {}), ("notebooks/05-interactive-tuning.ipynb",
                                                                    {"EHDOB_KEEP_OUTPUTS": "1"})):
        for k, v in env.items():
            monkeypatch.setenv(k, v)
        model = {"type": "notebook", "content": _as_after_a_class(json.loads(original))}
        hook(model=model, path=rel, contents_manager=_Contents())
        assert notebook_problems(model["content"]), rel


def test_the_venv_jupyter_loads_the_hook():
    cfg = Path(sys.prefix) / "etc" / "jupyter" / "jupyter_server_config.py"
    assert cfg.is_file() and "scripts/jupyter_server_config.py" in cfg.read_text(), (
        f"{cfg} does not load scripts/jupyter_server_config.py: run `bash scripts/setup_env.sh`")
