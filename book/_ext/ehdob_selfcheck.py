"""Local Sphinx extension: self-check exercises that work without a kernel.

In a chapter (a Markdown cell of its own)::

    ```{selfcheck} ch02-q-bandwidth
    ```

looks the question up in :mod:`ehdob_core.selfcheck` and writes, at build
time, its prompt, an input box with a label and a "Check" button (Enter works
too), the stated tolerance, a live result line (``role="status"``,
``aria-live="polite"``), the hint and, if the registry has one, the worked
answer.  The expected value and the absolute tolerance are computed by
``ehdob_core`` during the build and stored in the page as ``data-`` attributes;
``static/ehdob-selfcheck.js`` (no network, works from ``file://``) judges the
typed answer with the same rule as :func:`ehdob_core.selfcheck.judge`.
"""
from __future__ import annotations

import html
from pathlib import Path

from docutils import nodes
from sphinx.application import Sphinx
from sphinx.util.docutils import SphinxDirective


def _raw(text: str) -> nodes.raw:
    return nodes.raw("", text, format="html")


class SelfCheck(SphinxDirective):
    """``{selfcheck} <question id>``: one self-check question from the registry."""

    required_arguments = 1
    optional_arguments = 0
    has_content = False

    def run(self):
        from ehdob_core import selfcheck

        qid = self.arguments[0].strip()
        try:
            q = selfcheck.get(qid)
        except KeyError as exc:
            raise self.error(str(exc.args[0])) from None
        self.env.note_dependency(selfcheck.__file__)
        self.env.note_dependency(str(Path(selfcheck.__file__).with_name(selfcheck.QUESTIONS_FILE)))
        expected, tolerance = q.expected, q.tolerance
        used = self.env.temp_data.setdefault("ehdob_selfchecks", set())   # temp_data: this document only
        if qid in used:
            raise self.error(f"self-check {qid!r} is used twice on this page (its HTML ids would clash)")
        used.add(qid)

        base = f"selfcheck-{qid}"
        unit = "" if q.unit in ("", "1") else q.unit
        unit_label = f" ({html.escape(unit)})" if unit else " (a pure number)"
        out: list[nodes.Node] = [_raw(
            f'<div class="admonition ehdob-selfcheck" id="{base}" data-selfcheck="{html.escape(qid)}" '
            f'data-expected="{expected!r}" data-tolerance="{tolerance!r}">\n'
            f'<p class="admonition-title">Self-check</p>\n'
            f'<div class="ehdob-selfcheck-prompt" id="{base}-prompt">'
        )]
        out += self.parse_text_to_nodes(q.prompt)
        out.append(_raw(
            "</div>\n"
            f'<form class="ehdob-selfcheck-form" novalidate>'
            f'<label for="{base}-input">Your answer{unit_label}</label> '
            f'<input id="{base}-input" class="ehdob-selfcheck-input" type="text" inputmode="decimal" '
            f'autocomplete="off" spellcheck="false" aria-describedby="{base}-prompt {base}-tolerance"> '
            + (f'<span class="ehdob-selfcheck-unit" aria-hidden="true">{html.escape(unit)}</span> ' if unit else "")
            + '<button type="submit" class="ehdob-selfcheck-button">Check</button>'
            "</form>\n"
            f'<p class="ehdob-selfcheck-tolerance" id="{base}-tolerance">Accepted: within '
            f"{html.escape(q.tolerance_text())} of the value computed by <code>ehdob_core</code>.</p>\n"
            f'<p class="ehdob-selfcheck-result" id="{base}-result" role="status" aria-live="polite"></p>\n'
            f'<details class="ehdob-selfcheck-hint"><summary>Hint</summary>\n'
        ))
        out += self.parse_text_to_nodes(q.hint)
        out.append(_raw("</details>\n"))
        if q.answer:
            out.append(_raw('<details class="ehdob-selfcheck-answer"><summary>Worked answer</summary>\n'))
            out += self.parse_text_to_nodes(q.answer_text())
            out.append(_raw("</details>\n"))
        out.append(_raw("</div>\n"))
        return out


def setup(app: Sphinx):
    app.add_directive("selfcheck", SelfCheck)
    app.add_js_file("ehdob-selfcheck.js", loading_method="defer")
    app.add_css_file("ehdob-selfcheck.css")
    return {"version": "1.0", "parallel_read_safe": True, "parallel_write_safe": True}
