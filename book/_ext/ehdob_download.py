"""The book's code download: one zip with the chapter notebooks, an ``ehdob_core`` wheel and a recipe.

At the end of an HTML build this extension writes ``ehdob-book-code.zip`` at
the root of the HTML output.  It holds

* ``notebooks/``: every chapter notebook the book built (its ``.ipynb`` sources,
  committed without outputs);
* ``ehdob_core-<version>-py3-none-any.whl``: the package built from the same
  checkout (the sources are copied to a temporary folder first, so the build
  leaves nothing in the checkout); its extra ``[book]`` installs what the
  chapters need beyond the package (Jupyter, widgets, progress bars);
* ``README.md``: the three-line recipe, :data:`RECIPE`.

Every page gets a header button linking the zip (next to the theme's own
download menu), so the intro and every chapter link it.

The checkout is found from the installed package (``ehdob_core.__file__``;
``scripts/setup_env.sh`` installs it in editable mode), so a copy of the
book folder elsewhere (the build tests) still bundles this checkout's
package.
"""
from __future__ import annotations

import hashlib
import shutil
import subprocess
import sys
import tempfile
import zipfile
from pathlib import Path

from sphinx.application import Sphinx
from sphinx.errors import ExtensionError
from sphinx.util import logging

logger = logging.getLogger(__name__)

ZIP_NAME = "ehdob-book-code.zip"
TOP = "ehdob-book-code"

#: The recipe printed in the README of the zip (and tested by tests/test_download.py).
RECIPE = (
    "python3 -m venv .venv && . .venv/bin/activate",
    'pip install "./{wheel}[book]"',
    "jupyter lab notebooks/",
)

README = """\
# The code of the book "{title}"

This folder holds the book's chapter notebooks (`notebooks/`) and the Python
package they import, `ehdob_core` (the wheel `{wheel}`),
built from the same sources as the book you downloaded it from.

## Run it on your machine

You need Python 3.10 or newer. In this folder:

```bash
{recipe}
```

The first line creates and activates a virtual environment (on Windows:
`py -m venv .venv` and `.venv\\Scripts\\activate`), the second installs the
package with everything the chapters need (`[book]`: JupyterLab, Notebook 7,
jupyterlab-myst, ipywidgets), the third opens the chapters in JupyterLab
(`jupyter notebook notebooks/` opens Notebook 7 instead). Run a chapter from
the top ("Run All Cells"): its numbers and figures are computed as you go.
"""


def _checkout_root() -> Path:
    import ehdob_core

    root = Path(ehdob_core.__file__).resolve().parent.parent
    if not (root / "pyproject.toml").is_file():
        raise ExtensionError(f"ehdob_download: {root} has no pyproject.toml; install ehdob_core in editable "
                             "mode from the checkout (scripts/setup_env.sh does)")
    return root


def build_wheel(root: Path, dest: Path) -> Path:
    """Build the ``ehdob_core`` wheel of the checkout ``root`` into ``dest`` without touching ``root``."""
    with tempfile.TemporaryDirectory(prefix="ehdob-wheel-") as tmp:
        src = Path(tmp) / "src"
        src.mkdir()
        for name in ("pyproject.toml", "README.md", "LICENSE"):
            if (root / name).is_file():
                shutil.copy2(root / name, src / name)
        shutil.copytree(root / "ehdob_core", src / "ehdob_core",
                        ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        proc = subprocess.run(
            [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "--no-cache-dir",
             "--disable-pip-version-check", "-q", "-w", str(dest), str(src)],
            capture_output=True, text=True, timeout=300)
        if proc.returncode != 0:
            raise ExtensionError(f"ehdob_download: building the ehdob_core wheel failed:\n{proc.stdout}\n{proc.stderr}")
    wheels = sorted(dest.glob("ehdob_core-*.whl"))
    if len(wheels) != 1:
        raise ExtensionError(f"ehdob_download: expected one wheel in {dest}, found {wheels}")
    return wheels[0]


def chapter_notebooks(app: Sphinx) -> list[Path]:
    """The ``.ipynb`` source of every page the book built (sorted by name: NN-... is the reading order)."""
    env = app.env
    paths = []
    for docname in sorted(env.found_docs):
        path = Path(env.doc2path(docname))
        if path.suffix == ".ipynb" and path.is_file():
            paths.append(path)
    return paths


def write_bundle(app: Sphinx, out: Path) -> Path:
    root = _checkout_root()
    notebooks = chapter_notebooks(app)
    with tempfile.TemporaryDirectory(prefix="ehdob-bundle-") as tmp:
        wheel = build_wheel(root, Path(tmp))
        recipe = "\n".join(line.format(wheel=wheel.name) for line in RECIPE)
        readme = README.format(title=app.config.project, wheel=wheel.name, recipe=recipe)
        target = out / ZIP_NAME
        with zipfile.ZipFile(target, "w", compression=zipfile.ZIP_DEFLATED) as zf:
            # fixed timestamps: the same sources give the same zip
            def add(arcname: str, data: bytes):
                info = zipfile.ZipInfo(f"{TOP}/{arcname}", date_time=(2025, 1, 1, 0, 0, 0))
                info.compress_type = zipfile.ZIP_DEFLATED
                info.external_attr = 0o644 << 16
                zf.writestr(info, data)

            add("README.md", readme.encode("utf8"))
            add(wheel.name, wheel.read_bytes())
            for nb in notebooks:
                add(f"notebooks/{nb.name}", nb.read_bytes())
    logger.info(f"ehdob_download: {target.name} ({len(notebooks)} notebooks, {wheel.name}, "
                f"{target.stat().st_size / 1e3:.0f} kB, sha256 {hashlib.sha256(target.read_bytes()).hexdigest()[:12]})")
    return target


def _build_finished(app: Sphinx, exception) -> None:
    if exception is not None or app.builder.format != "html":
        return
    write_bundle(app, Path(app.outdir))


def _add_header_button(app: Sphinx, pagename, templatename, context, doctree) -> None:
    buttons = context.get("header_buttons")
    if buttons is None or "pathto" not in context:
        return
    buttons.insert(0, {
        "type": "link",
        "url": context["pathto"](ZIP_NAME, 1),
        "text": "",
        "tooltip": "Download the chapter notebooks and the ehdob_core package (zip, with a how-to-run README)",
        "icon": "fas fa-file-zipper",
        "label": "download-book-code-button",
        "classes": "pst-navbar-icon",
    })


def setup(app: Sphinx):
    app.connect("build-finished", _build_finished)
    # after sphinx-book-theme's add_header_buttons (priority 501) filled the list
    app.connect("html-page-context", _add_header_button, priority=502)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
