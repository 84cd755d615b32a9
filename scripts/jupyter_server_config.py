"""Jupyter server settings of this project (loaded by a Jupyter started from the project's venv).

``scripts/setup_env.sh`` writes ``<venv>/etc/jupyter/jupyter_server_config.py``,
which runs this file with the server's config object ``c``.

What it does: a **pre-save hook** that writes the chapter notebooks
(``notebooks/*.ipynb`` of this checkout) without outputs, execution counts or
widget state — exactly as git stores them (the same stripping as the git
filter ``scripts/nbstripout_filter``).  So after a class (Notebook 7 autosaves
every two minutes) the chapters on disk are unchanged, ``git status`` stays
clean and no megabytes of figures and precomputed frames end up in the files.
The open notebook keeps its outputs in the browser; a notebook saved anywhere
else (File → Save As… outside ``notebooks/``) keeps its outputs.

Environment: ``EHDOB_KEEP_OUTPUTS=1`` disables the hook; ``EHDOB_CHAPTERS_DIR``
names another folder of chapter notebooks (the live browser test uses it).
"""
import os
from pathlib import Path

#: The keys the nbstripout command line strips by default, and what a kernel adds to the
#: notebook's language_info (the --extra-keys of scripts/nbstripout_filter); the test
#: tests/test_notebooks_clean.py checks that this hook and the git filter agree byte for byte.
EXTRA_KEYS = [
    "metadata.signature", "metadata.widgets", "cell.metadata.collapsed", "cell.metadata.ExecuteTime",
    "cell.metadata.execution", "cell.metadata.heading_collapsed", "cell.metadata.hidden",
    "cell.metadata.scrolled",
    "metadata.language_info.codemirror_mode", "metadata.language_info.file_extension",
    "metadata.language_info.mimetype", "metadata.language_info.nbconvert_exporter",
    "metadata.language_info.pygments_lexer", "metadata.language_info.version",
    "cell.metadata.user_expressions",          # results of MyST {eval} roles stored by jupyterlab-myst
]
CHAPTERS = Path(__file__).resolve().parent.parent / "notebooks"


def strip_chapter_outputs(model, path, contents_manager, **kwargs):
    """Jupyter pre-save hook: a chapter notebook is saved as git stores it (no outputs)."""
    if model.get("type") != "notebook" or os.environ.get("EHDOB_KEEP_OUTPUTS"):
        return
    chapters = Path(os.environ.get("EHDOB_CHAPTERS_DIR", CHAPTERS)).resolve()
    full = (Path(contents_manager.root_dir) / path).resolve()
    if full.parent != chapters:
        return
    import nbformat
    from nbstripout import strip_output

    nb = nbformat.from_dict(model["content"])
    model["content"] = strip_output(nb, keep_output=False, keep_count=False, keep_id=True,
                                    extra_keys=EXTRA_KEYS)


if "c" in globals():                  # run as a Jupyter config file
    c.ContentsManager.pre_save_hook = strip_chapter_outputs  # noqa: F821
