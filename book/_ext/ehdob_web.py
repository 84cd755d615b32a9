"""Local Sphinx extension: publishing and accessibility of the ehdob book.

* **Version** -- Sphinx's ``version``/``release`` and the footer line of every
  page, "ehdob <version> · the whole book as one PDF", come from
  :data:`ehdob_core.__version__` (the one source of the version;
  ``pyproject.toml`` reads it too).
* **Accessibility** -- fixes for what the axe-core test (``tests/test_a11y.py``)
  finds in HTML the book does not write itself:

  - MyST-NB's collapsed-cell ``<summary>``: its aria-label ("Toggle hidden
    content") hid the visible text ("Show code cell source") from screen
    readers (axe ``label-content-name-mismatch``): written without it;
  - docutils' bibliography: entries with the deprecated role
    ``doc-biblioentry`` inside ``role="list"`` (axe ``aria-required-children``,
    ``aria-deprecated-role``): written as ``role="listitem"``;
  - ``static/ehdob-a11y.css`` (contrast) and ``static/ehdob-a11y.js`` (the
    theme's search and colour-mode buttons, sliders of embedded ipywidgets:
    accessible names that contain their visible text) on every page.
* **The PDF** -- ``scripts/build_pdf.sh`` builds the book once more with the
  ``singlehtml`` builder (reusing the HTML build's environment: nothing is
  re-read or re-executed) and prints it with headless Chromium
  (``scripts/print_pdf.py``).  For that builder this extension

  - gives the ``singlehtml`` translator the node visitors registered for
    ``html`` only (Sphinx looks visitors up by builder *name* first, and
    sphinx-exercise registers a ``singlehtml`` set, which hides every
    ``html``-only visitor, e.g. MyST-NB's hidden-cell node);
  - adds ``static/ehdob-print.css`` (page layout of the printed book).

* **file://** -- ``static/ehdob-offline.js``: from the disk, Sphinx's search
  lists its results without the summaries it would fetch() (browsers refuse
  fetch() of file:// URLs).
* ``{ehdob-pdf}`text``` -- a link to the PDF (``_downloads/ehdob-book.pdf`` of
  the HTML output, where ``scripts/build_pdf.sh`` puts it).
"""
from __future__ import annotations

import posixpath
from pathlib import Path

from docutils import nodes
from sphinx.application import Sphinx

OWN_STATIC = Path(__file__).resolve().parent / "static"
PDF_NAME = "ehdob-book.pdf"
PDF_PATH = f"_downloads/{PDF_NAME}"      # relative to the HTML output's root


def book_version() -> str:
    import ehdob_core

    return ehdob_core.__version__


def _config_inited(app: Sphinx, config) -> None:
    config.version = config.release = book_version()


def _footer(app: Sphinx, pagename, templatename, context, doctree) -> None:
    """Footer of every page: the version and a link to the PDF (relative to this page)."""
    version = book_version()
    line = f'<span class="ehdob-version">ehdob {version}</span>'
    if app.builder.name == "html":
        href = context["pathto"](PDF_PATH, 1)
        line += (f' · <a class="ehdob-pdf-link reference download" href="{href}" download>'
                 f"the whole book as one PDF</a>")
    extra = str(context.get("theme_extra_footer") or "")
    context["theme_extra_footer"] = f'{extra}<p class="ehdob-footer">{line}</p>'


def _builder_inited(app: Sphinx) -> None:
    if app.builder.format != "html":
        return
    if str(OWN_STATIC) not in map(str, app.config.html_static_path):   # ehdob_book may have added it
        app.config.html_static_path = [*app.config.html_static_path, str(OWN_STATIC)]
    app.add_css_file("ehdob-a11y.css")
    app.add_js_file("ehdob-a11y.js", loading_method="defer")
    app.add_js_file("ehdob-offline.js", loading_method="defer")
    if app.builder.name == "singlehtml":
        handlers = app.registry.translation_handlers
        single = handlers.setdefault("singlehtml", {})
        for node_name, visitors in handlers.get("html", {}).items():
            single.setdefault(node_name, visitors)
        app.add_css_file("ehdob-print.css")


def _visit_hidden_cell(self, node) -> None:
    """MyST-NB's ``HideCodeCellNode`` as MyST-NB writes it, minus the summary's aria-label."""
    from html import escape

    classes = " ".join(node["classes"])
    self.body.append(f'<details class="admonition hide {classes}">\n<summary>\n')
    self.body.append(f'<p class="collapsed admonition-title">{escape(node["prompt_show"])}</p>\n')
    self.body.append(f'<p class="expanded admonition-title">{escape(node["prompt_hide"])}</p>\n')
    self.body.append("</summary>\n")


def _depart_hidden_cell(self, node) -> None:
    self.body.append("</details>\n")


def _visit_citation(self, node) -> None:
    type(self).visit_citation(self, node)           # docutils' own markup ...
    self.body[-1] = self.body[-1].replace('role="doc-biblioentry"', 'role="listitem"')   # ... a valid list item


def _depart_citation(self, node) -> None:
    type(self).depart_citation(self, node)


def pdf_role(name, rawtext, text, lineno, inliner, options=None, content=None):
    """``{ehdob-pdf}`Download the book as a PDF``: a link to the PDF from any page."""
    env = inliner.document.settings.env
    depth = env.docname.count("/")
    uri = posixpath.join(*([".."] * depth), PDF_PATH) if depth else PDF_PATH
    ref = nodes.reference(rawtext, text or PDF_NAME, refuri=uri, classes=["ehdob-pdf-link"])
    return [ref], []


def setup(app: Sphinx):
    app.connect("config-inited", _config_inited)
    app.connect("builder-inited", _builder_inited)
    app.connect("html-page-context", _footer)
    app.add_role("ehdob-pdf", pdf_role)
    from myst_nb.sphinx_ import HideCodeCellNode

    for builder in ("html", "singlehtml"):
        app.add_node(HideCodeCellNode, override=True, **{builder: (_visit_hidden_cell, _depart_hidden_cell)})
        app.add_node(nodes.citation, override=True, **{builder: (_visit_citation, _depart_citation)})
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
