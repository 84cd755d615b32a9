"""Local Sphinx extension of the ehdob book.

* Serves the offline JavaScript (MathJax 3, RequireJS, the ipywidgets HTML
  embed manager) from ``book/_vendor/`` -- fetched from the npm registry by
  ``scripts/fetch_assets.sh`` -- by adding that folder to ``html_static_path``
  *after* Jupyter Book has assembled its configuration.  (Jupyter Book would
  otherwise inject every ``.js``/``.css`` file of a static folder into every
  page, i.e. hundreds of MathJax components.)
* ``{ehdob-parameter-table}``: the notation page's parameter table, generated
  from :func:`ehdob_core.params.parameter_table` at build time.
* ``{ehdob-conventions}``: the modelling conventions, from
  :data:`ehdob_core.params.CONVENTIONS`.
* ``{ehdob-api}``: an ``automodule`` (plus an ``autosummary`` overview) for every
  public module of ``ehdob_core``, discovered with :mod:`pkgutil` and shown in
  the book's order (:data:`API_GROUPS`); a module not yet placed there appears
  under "Other modules", so a new module is never missing from the reference.
  ``$...$`` in docstrings is rendered as math.
"""
from __future__ import annotations

import importlib
import inspect
import pkgutil
import re
from pathlib import Path

from docutils import nodes
from docutils.parsers.rst import directives
from docutils.statemachine import StringList
from sphinx.application import Sphinx
from sphinx.errors import ConfigError
from sphinx.util.docutils import SphinxDirective
from sphinx.util.nodes import nested_parse_with_titles

VENDOR = Path(__file__).resolve().parent.parent / "_vendor"
OWN_STATIC = Path(__file__).resolve().parent / "static"   # ehdob-widgets-setup.js
REQUIRED_VENDOR_FILES = ("mathjax/tex-mml-chtml.js", "require.js", "html-manager/embed-amd.js")

GREEK = {
    "alpha", "beta", "gamma", "delta", "epsilon", "zeta", "eta", "theta", "iota", "kappa",
    "lambda", "mu", "nu", "xi", "pi", "rho", "sigma", "tau", "upsilon", "phi", "chi", "psi", "omega",
}
BOLD = {"c", "k", "x0", "f"}  # vectors in the paper's notation
GROUP_TITLES = {  # presentation only: the groups themselves come from ehdob_core.params
    "plant": "Actual plant, Eq. (1)",
    "nominal": "Nominal model, Eq. (6)",
    "load": "Load torques, Eq. (2)",
    "dob": "Disturbance observer, Eq. (7)",
    "pid": "PID controller",
    "gsmc": "Global sliding mode controller, Eqs. (9)-(10)",
    "scenario": "Simulation scenario, Sec. 4",
}


#: Fields whose name is a word, and the symbol the chapters write for them (y_d = A sin(2 pi f t)).
WORD_SYMBOLS = {"amplitude": "A", "frequency": "f"}


def symbol_latex(name: str) -> str:
    """LaTeX of a parameter's field name, derived (not typed): ``omega_hn`` -> ``\\omega_{hn}``."""
    if name in WORD_SYMBOLS:
        return WORD_SYMBOLS[name]
    m = re.fullmatch(r"([A-Za-z]+?)(\d*)(?:_(\w+))?", name)
    if not m:
        return r"\mathtt{" + name.replace("_", r"\_") + "}"
    base, digits, sub = m.groups()
    if base in GREEK:
        head = "\\" + base
    elif len(base) == 1:
        head = base
    else:
        return r"\mathrm{" + name.replace("_", r"\_") + "}"
    if name in BOLD:
        head = r"\mathbf{" + head + "}"
    sub = (digits or "") + (sub or "")
    return head + ("_{" + sub + "}" if sub else "")


def _format_value(value) -> str:
    if isinstance(value, tuple):
        return "[" + ", ".join(_format_value(v) for v in value) + "]"
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def _table(headers: list[str], rows: list[list[nodes.Node]], widths: list[int], classes=()) -> nodes.table:
    table = nodes.table(classes=["ehdob-table", *classes])
    tgroup = nodes.tgroup(cols=len(headers))
    table += tgroup
    for w in widths:
        tgroup += nodes.colspec(colwidth=w)
    thead = nodes.thead()
    tgroup += thead
    hrow = nodes.row()
    for h in headers:
        hrow += nodes.entry("", nodes.paragraph(text=h))
    thead += hrow
    tbody = nodes.tbody()
    tgroup += tbody
    for cells in rows:
        row = nodes.row()
        for cell in cells:
            entry = nodes.entry()
            entry += cell if isinstance(cell, nodes.Element) and not isinstance(cell, nodes.Inline) else nodes.paragraph("", "", cell)
            row += entry
        tbody += row
    return table


class ParameterTable(SphinxDirective):
    """Render ``ehdob_core.params.parameter_table()`` as a table.

    Options: ``:groups: plant nominal ...`` restricts (and orders) the groups;
    ``:caption:`` sets a table title.
    """

    has_content = False
    option_spec = {"groups": directives.unchanged, "caption": directives.unchanged, "name": directives.unchanged}

    def run(self):
        from ehdob_core import params as P

        self.env.note_dependency(P.__file__)
        rows = P.parameter_table(P.PAPER)
        groups = self.options.get("groups")
        if groups:
            wanted = groups.split()
            known = {r["group"] for r in rows}
            unknown = [g for g in wanted if g not in known]
            if unknown:
                raise self.error(f"unknown parameter group(s) {unknown}; known: {sorted(known)}")
            rows = sorted((r for r in rows if r["group"] in wanted), key=lambda r: wanted.index(r["group"]))
        out = []
        groups_in_order = list(dict.fromkeys(r["group"] for r in rows))
        for group in groups_in_order:
            body = []
            for r in (r for r in rows if r["group"] == group):
                sym = nodes.paragraph()
                sym += nodes.math(text=symbol_latex(r["symbol"]))
                sym += nodes.Text(" ")
                sym += nodes.literal(text=r["symbol"])
                body.append([
                    sym,
                    nodes.Text(_format_value(r["value"])),
                    nodes.Text(r["unit"]),
                    nodes.Text(r["meaning"]),
                    nodes.Text(r["source"]),
                ])
            table = _table(["Symbol (code name)", "Value", "Unit", "Meaning", "Source"], body, [16, 12, 14, 40, 18])
            caption = GROUP_TITLES.get(group, group)
            if "caption" in self.options:
                caption = f"{self.options['caption']}: {caption}"
            table.insert(0, nodes.title(text=caption))
            table["ids"].append(f"parameters-{group}")
            out.append(table)
        if out:
            self.add_name(out[0])
        return out


class Conventions(SphinxDirective):
    """Render ``ehdob_core.params.CONVENTIONS`` (choice -> book default) as a table."""

    has_content = False

    def run(self):
        from ehdob_core import params as P

        self.env.note_dependency(P.__file__)
        body = [[nodes.Text(k), nodes.Text(v)] for k, v in P.CONVENTIONS.items()]
        return [_table(["Question the paper leaves open", "The book's default"], body, [35, 65])]


#: The API reference in the book's reading order: parameters -> models and
#: controllers -> simulator -> figures and dashboards -> teaching helpers.
#: A public module of ``ehdob_core`` not listed here goes to the group
#: :data:`API_OTHER` (placed last, modules sorted by name), and
#: ``tests/test_api_order.py`` names it so it can be placed.
API_GROUPS: tuple[tuple[str, tuple[str, ...]], ...] = (
    ("Parameters and conventions", ("params", "schemes", "options")),
    ("Plant, disturbance observer and controllers", ("plant", "dob", "gsmc", "pid", "reference", "measurement",
                                                     "symbolic")),
    ("Simulator", ("simulate", "engines", "results", "checks", "errors", "model", "discretise", "sampled",
                   "kernels", "cache", "blas", "digital", "analysis", "montecarlo", "reproduce")),
    ("Figures, sliders and dashboards", ("plotting", "diagrams", "frames", "kernel_free", "sliders", "explorers", "tuning",
                                         "widgets")),
    ("Teaching helpers", ("chapter", "primer", "selfcheck")),
    ("The book's figures, one module per chapter", ("figures", "figures.*")),
)
API_OTHER = "Other modules"


def public_modules(pkg_name: str = "ehdob_core") -> list[str]:
    """Short names of the public modules of a package and of its subpackages (``figures.digital``).

    Found with ``pkgutil``; ``_private`` modules and ``__main__`` are excluded.
    """
    pkg = importlib.import_module(pkg_name)
    names = [m.name for m in pkgutil.walk_packages(pkg.__path__, onerror=lambda name: None)]
    return sorted(n for n in names if not any(part.startswith("_") for part in n.split(".")))


def api_module_order(pkg_name: str = "ehdob_core") -> list[tuple[str, list[str]]]:
    """``[(group title, [module short names])]`` in the book's order; every public module exactly once.

    Listed modules that do not exist (yet) are skipped; existing modules not
    listed go to :data:`API_OTHER`, last.
    """
    present = public_modules(pkg_name)
    order, placed = [], set()
    for title, names in API_GROUPS:
        # "figures.*": every module of the subpackage, in alphabetical order
        mods = [m for n in names for m in ([p for p in present if p.startswith(n[:-1])] if n.endswith(".*")
                                          else [n] if n in present else []) if m not in placed]
        placed.update(mods)
        if mods:
            order.append((title, mods))
    rest = [n for n in present if n not in placed]
    if rest:
        order.append((API_OTHER, rest))
    return order


class ApiReference(SphinxDirective):
    """``automodule`` + ``autosummary`` for every public module of a package, in :data:`API_GROUPS` order."""

    optional_arguments = 1
    has_content = False

    def run(self):
        pkg_name = self.arguments[0] if self.arguments else "ehdob_core"
        lines = [f".. automodule:: {pkg_name}", "   :no-members:", ""]
        groups = api_module_order(pkg_name)
        # an overview: one line per group with its modules
        lines += ["**Contents.**", ""]
        for title, mods in groups:
            refs = ", ".join(f":mod:`~{pkg_name}.{m}`" for m in mods)
            lines += [f"* {title}: {refs}"]
        lines += [""]
        for title, mods in groups:
            lines += [title, "=" * len(title), ""]
            for short in mods:
                mod_name = f"{pkg_name}.{short}"
                mod = importlib.import_module(mod_name)
                self.env.note_dependency(mod.__file__)
                heading = f"``{mod_name}``"
                lines += [heading, "-" * len(heading), ""]
                public = [n for n in getattr(mod, "__all__", []) if not n.startswith("_")]
                # summary table: the module's own classes and functions (data objects such as
                # dicts would be summarised by their type's docstring)
                own = [n for n in public
                       if (inspect.isclass(getattr(mod, n, None)) or inspect.isfunction(getattr(mod, n, None)))
                       and getattr(getattr(mod, n), "__module__", None) == mod_name]
                lines += [f".. currentmodule:: {mod_name}", ""]
                if own:
                    lines += [".. autosummary::", "   :nosignatures:", ""]
                    lines += [f"   {n}" for n in own]
                    lines += [""]
                if not public:       # no __all__: the whole module, as autodoc sees it
                    lines += [f".. automodule:: {mod_name}", "   :members:", "   :show-inheritance:", ""]
                    continue
                # the module's docstring stays visible; its members fold into one dropdown, so the
                # page is a readable overview (a link into the dropdown opens it)
                lines += [f".. automodule:: {mod_name}", "   :no-members:", ""]
                # as automodule :members: does: data only with a `#:` doc comment (else autodoc
                # would show the docstring of the value's type)
                from sphinx.pycode import ModuleAnalyzer
                attr_docs = {name for (ns, name), doc in ModuleAnalyzer.for_module(mod_name).find_attr_docs().items()
                             if ns == "" and any(line.strip() for line in doc)}
                members = [n for n in public
                           if inspect.isclass(getattr(mod, n, None)) or inspect.isroutine(getattr(mod, n, None))
                           or n in attr_docs]
                lines += [".. dropdown:: " + f"Every member of ``{short}`` ({len(members)})",
                          "   :class-container: ehdob-api-members", ""]
                for n in members:
                    obj = getattr(mod, n, None)
                    kind = ("autoclass" if inspect.isclass(obj) else "autofunction" if inspect.isroutine(obj)
                            else "autodata")
                    lines += [f"   .. {kind}:: {n}"]
                    if kind == "autoclass":
                        lines += ["      :members:", "      :show-inheritance:"]
                    lines += [""]
        container = nodes.container(classes=["ehdob-api"])
        content = StringList(lines, source=f"<ehdob-api {pkg_name}>")
        nested_parse_with_titles(self.state, content, container)
        return container.children


_DOLLAR = re.compile(r"(?<![\\$])\$(?!\s)([^$\n]+?)(?<!\s)\$(?!\$)")


def _dollar_math(app, what, name, obj, options, lines: list[str]) -> None:
    """``$x^2$`` in a docstring becomes ``:math:`x^2``` (MathJax renders it); backticked text is kept."""
    for i, line in enumerate(lines):
        if "$" not in line:
            continue
        parts = _CODE.split(line)
        for j in range(0, len(parts), 2):   # even indices: outside backticks
            parts[j] = _DOLLAR.sub(lambda m: ":math:`" + m.group(1).replace("`", "") + "`", parts[j])
        lines[i] = "".join(parts)


_CODE = re.compile(r"(`+[^`]*`+)")                     # ``literal``, :math:`...`, `ref`
_BARS = re.compile(r"(?<![\\|])\|(?=\S)([^|\n]*?\S)\|")  # |x| (not already escaped)


def _escape_abs_bars(app, what, name, obj, options, lines: list[str]) -> None:
    """Read ``|x|`` in docstrings as absolute value, not an rST substitution.

    The package's docstrings are plain text written by numerics people; they use
    ``|d̃|`` and ``max |e|`` freely and never define rST substitutions, which
    would make every such bar pair an "Undefined substitution" error under
    ``-W``.  Bars inside backticks (literals, roles) and table lines are kept.
    """
    for i, line in enumerate(lines):
        stripped = line.lstrip()
        if "|" not in line or stripped.startswith(("| ", "+-", "+=")) or stripped == "|":  # line blocks, grid tables
            continue
        parts = _CODE.split(line)
        for j in range(0, len(parts), 2):   # even indices: outside backticks
            parts[j] = _BARS.sub(lambda m: "\\|" + m.group(1) + "\\|", parts[j])
        lines[i] = "".join(parts)


def _add_vendor_static(app: Sphinx) -> None:
    if app.builder.format != "html":
        return
    missing = [f for f in REQUIRED_VENDOR_FILES if not (VENDOR / f).is_file()]
    if missing:
        raise ConfigError(
            f"offline JavaScript missing in {VENDOR} ({', '.join(missing)}): run `bash scripts/fetch_assets.sh` "
            "(or `bash scripts/build_book.sh`, which runs it)"
        )
    # read by the HTML builder only when it copies static files, so adding it now works
    app.config.html_static_path = [*app.config.html_static_path, str(VENDOR), str(OWN_STATIC)]


def _dedupe_scripts(app: Sphinx, pagename, templatename, context, doctree) -> None:
    """Drop repeated <script> entries of a page.

    Jupyter Book 1 + sphinx-thebe emit the inline ``const THEBE_JS_URL = ...``
    script twice per page, which the browser reports as "Identifier
    'THEBE_JS_URL' has already been declared" (a console error).
    """
    files = context.get("script_files")
    if not files:
        return
    seen, unique = set(), []
    for js in files:
        # inline scripts come as filename None (registered before the builder) or ""
        key = (str(getattr(js, "filename", js) or ""), tuple(sorted(getattr(js, "attributes", {}).items())))
        if key not in seen:
            seen.add(key)
            unique.append(js)
    if len(unique) != len(files):
        files[:] = unique   # in place: other handlers and the builder hold this same list


def setup(app: Sphinx):
    # early: a later html-page-context handler may return a template name, which stops the event
    app.connect("html-page-context", _dedupe_scripts, priority=1)
    app.connect("builder-inited", _add_vendor_static)
    app.connect("autodoc-process-docstring", _dollar_math, priority=400)   # before the bars are escaped
    app.connect("autodoc-process-docstring", _escape_abs_bars)
    app.add_directive("ehdob-parameter-table", ParameterTable)
    app.add_directive("ehdob-conventions", Conventions)
    app.add_directive("ehdob-api", ApiReference)
    app.add_css_file("ehdob-book.css")     # book/_ext/static (added to html_static_path above)
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
