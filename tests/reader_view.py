"""What a reader of the built book sees, measured in headless chromium.

Used by ``tests/test_reader_view.py`` (the book's chapters) and by its
self-tests (a tiny book built with the figure bug put back must fail).

What a chapter's notebook *draws* is counted independently of the page:

* from the notebook source: every figure is declared in its cell's metadata
  (``mystnb.figure.name`` and ``caption``, ``mystnb.image.alt``), one figure
  per cell;
* from the executed notebook (``_build/jupyter_execute``): every image output
  must sit in a cell that declares a figure, and every declared figure must
  have produced an image; every ``data-ehdob-frames`` HTML output is a
  kernel-free interactive figure.

The page must then show (rendered, ``naturalWidth > 0``, visible) an image for
each declared figure, inside a numbered ``<figure>`` with its caption, and one
working container per kernel-free figure.
"""
from __future__ import annotations

import json
import re
import time
from dataclasses import dataclass, field
from pathlib import Path

#: Longest visible (not collapsed) code cell a reader should face, lines.
MAX_VISIBLE_CODE_LINES = 15
#: Window widths a reader uses: a laptop and a phone.
WIDTHS = (1280, 400)

#: Text that must never reach a reader: build diagnostics and raw Python reprs.
TEXT_PROBLEMS = {
    "a progress bar": re.compile(r"\d+%\|[^\n]{0,80}\||\d+/\d+ \[\d\d:\d\d<|\bit/s\]"),
    "a traceback or error print": re.compile(r"\b(Traceback \(most recent call last\)|[A-Z][a-z]+Error: )"),
    "a raw numpy repr": re.compile(r"\barray\(\[|np\.float64\(|\[\s*-?\d\.\d+e[+-]\d\d[+-]\d\.(?:\d+)?j\b|\d\.\d{5,}e[+-]\d\d[+-]0\.j"),
    "a timing of the build machine": re.compile(
        r"\b(?:runs?|ran|took|executed|finished|done) in \d+(?:\.\d+)? ?(?:ms|s|seconds?)\b"
        r"|\bmedian of \d+ updates\b|\bwall[- ]clock\b|\belapsed\b", re.I),
    "a pointer at an unnumbered figure": re.compile(r"\b(?:the )?(?:plots?|figures?|graphs?|curves?) (?:below|above)\b", re.I),
}

#: An alt text that says nothing: empty, a file name, a generic word.
BAD_ALT = re.compile(r"^\s*$|\.(?:png|svg|jpe?g|gif)\s*$|^(?:image|figure|plot|frame|png|output|img)\s*\d*$", re.I)


# ----------------------------------------------------------------------------- the notebook side
@dataclass
class NotebookFigures:
    """What a chapter notebook declares and what its execution drew."""

    declared: list[str] = field(default_factory=list)          # figure names from cell metadata
    missing_caption: list[str] = field(default_factory=list)   # declared without caption / alt
    undeclared_images: list[int] = field(default_factory=list)  # executed cells with an image but no figure metadata
    not_drawn: list[str] = field(default_factory=list)          # declared figures whose cell drew no image
    frames: int = 0                                             # kernel-free interactive figures drawn
    frames_declared: int = 0                                    # figure cells that show a kernel-free slider


def _figure_meta(cell) -> dict:
    return (cell.get("metadata", {}).get("mystnb") or {})


def _has_image(cell) -> bool:
    return any(any(k.startswith("image/") for k in o.get("data", {})) for o in cell.get("outputs", []))


#: Code that displays a kernel-free slider (precomputed frames, ehdob_core.kernel_free).
FRAMES_CALL = re.compile(r"\bexplorers\.\w+\(|\bkernel_free\.|_slider\(|\.frames_html\(|FrameSet\b|\.html\(")

#: Code that draws a matplotlib figure (the cell must then declare it).
DRAWS = re.compile(r"plt\.show\(|plt\.subplots\(|plt\.figure\(|display\(\s*fig\w*|\.savefig\(|\bfigure\d\(")


def notebook_figures(source: Path, executed: Path | None) -> NotebookFigures:
    """Figures declared by the notebook ``source`` and drawn by its executed copy ``executed``.

    The count comes from the code (the figure metadata, and a check that no
    cell draws without declaring), independently of the page.  The executed
    copy is compared too when it carries outputs (MyST-NB writes a cached
    notebook without them).
    """
    src = json.loads(source.read_text(encoding="utf8"))
    out = NotebookFigures()
    ids = []
    for i, cell in enumerate(src["cells"]):
        if cell["cell_type"] != "code":
            continue
        meta = _figure_meta(cell)
        fig = meta.get("figure") or {}
        tags = set(cell.get("metadata", {}).get("tags", []))
        if fig:
            name = fig.get("name") or f"<unnamed figure in cell {cell.get('id')}>"
            out.declared.append(name)
            ids.append(cell.get("id"))
            body = "".join(cell["source"])
            kernel_free = bool(FRAMES_CALL.search(body))      # each precomputed frame has its own alt text
            if kernel_free:
                out.frames_declared += 1
            if not fig.get("caption") or not (kernel_free or (meta.get("image") or {}).get("alt")):
                out.missing_caption.append(name)
        elif DRAWS.search("".join(cell["source"])) and not tags & {"remove-output", "remove-cell"}:
            # a helper that only defines a plotting function draws nothing by itself
            body = "".join(cell["source"])
            if not re.fullmatch(r"(?s)\s*(?:(?:def|class|import|from)\b.*)", body) or "plt.show(" in body.split("\ndef ")[0]:
                out.undeclared_images.append(i)
    if executed is None or not executed.is_file():
        return out
    ex = json.loads(executed.read_text(encoding="utf8"))
    if not any(c.get("outputs") for c in ex["cells"] if c["cell_type"] == "code"):
        return out                        # a cached copy without outputs: nothing to compare
    by_id = {c.get("id"): c for c in ex["cells"]}
    for name, cid in zip(out.declared, ids):
        if cid not in by_id or not _has_image(by_id[cid]):
            out.not_drawn.append(name)
    for i, cell in enumerate(ex["cells"]):
        if cell["cell_type"] != "code":
            continue
        if _has_image(cell) and not (_figure_meta(cell).get("figure")) and i not in out.undeclared_images:
            out.undeclared_images.append(i)
        for o in cell.get("outputs", []):
            html = "".join(o.get("data", {}).get("text/html", ""))
            out.frames += len(re.findall(r"<[a-zA-Z][^>]*\sdata-ehdob-frames[\s=>]", html))
    return out


def visible_code_cells_too_long(source: Path, limit: int = MAX_VISIBLE_CODE_LINES) -> list[str]:
    """Code cells of the notebook a reader sees expanded that are longer than ``limit`` lines."""
    nb = json.loads(source.read_text(encoding="utf8"))
    hidden = {"hide-input", "remove-input", "remove-cell", "hide-cell"}
    long = []
    for i, cell in enumerate(nb["cells"]):
        if cell["cell_type"] != "code" or hidden & set(cell.get("metadata", {}).get("tags", [])):
            continue
        n = len("".join(cell["source"]).strip("\n").splitlines())
        if n > limit:
            long.append(f"cell {i} ({cell.get('id')}): {n} lines")
    return long


# ----------------------------------------------------------------------------- the page side
_PAGE_JS = r"""
const done = arguments[arguments.length - 1];
(async () => {
  const imgs = Array.from(document.images);
  imgs.forEach(im => { if (im.loading === 'lazy') im.loading = 'eager'; });
  await Promise.all(imgs.map(im => im.decode().catch(() => null)));
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) { try { await MathJax.startup.promise; } catch (e) {} }
  await new Promise(r => setTimeout(r, 300));
  const article = document.querySelector('article.bd-article') || document.querySelector('main') || document.body;
  const cs = getComputedStyle(article);
  const colLeft = article.getBoundingClientRect().left + parseFloat(cs.paddingLeft);
  const colWidth = article.clientWidth - parseFloat(cs.paddingLeft) - parseFloat(cs.paddingRight);
  const visible = el => { const r = el.getBoundingClientRect(); return r.width > 0 && r.height > 0 && getComputedStyle(el).visibility !== 'hidden'; };
  const images = Array.from(article.querySelectorAll('img')).map(im => ({
    src: (im.currentSrc || im.src).slice(0, 120), alt: im.getAttribute('alt'), natural: im.naturalWidth,
    visible: visible(im), inFigure: !!im.closest('figure'),
    figureId: im.closest('figure') ? im.closest('figure').id : null,
    caption: im.closest('figure') && im.closest('figure').querySelector('figcaption')
             ? im.closest('figure').querySelector('figcaption').innerText.trim().slice(0, 200) : null,
    frames: !!im.closest('[data-ehdob-frames]'),
    inWidget: !!im.closest('.widget-subarea, .jupyter-widgets'),
  }));
  // display equations: the math box against the column; a box may scroll, never clip
  const displays = Array.from(article.querySelectorAll('mjx-container[display="true"], mjx-container[jax][display]')).filter(visible);
  const wide = [];
  for (const m of displays) {
    const box = m.getBoundingClientRect();
    const inner = m.querySelector('mjx-math');
    const contentW = inner ? inner.getBoundingClientRect().width : m.scrollWidth;
    let scroller = null;
    for (let el = m; el && el !== article; el = el.parentElement) {
      const ov = getComputedStyle(el).overflowX;
      if ((ov === 'auto' || ov === 'scroll') && el.clientWidth < el.scrollWidth + 1) { scroller = el; break; }
    }
    const scrollerBox = scroller ? scroller.getBoundingClientRect() : box;
    const text = (m.querySelector('mjx-assistive-mml') || m).textContent.slice(0, 80);
    wide.push({text: text, content: contentW, box: box.width, right: Math.max(box.right, scrollerBox.right) - colLeft,
               scrolls: !!scroller && scroller.scrollWidth > scroller.clientWidth + 1});
  }
  // widget output areas
  const widgetAreas = Array.from(article.querySelectorAll('.widget-subarea, .jupyter-widgets-output-area, .widget-output'))
    .map(el => ({cls: el.className, h: el.getBoundingClientRect().height,
                 content: el.querySelectorAll('img, svg, canvas, .widget-html-content, pre, p, input').length}));
  // reader-visible text: outputs and prose, not the code a reader collapsed or the code inputs
  const clone = article.cloneNode(true);
  clone.querySelectorAll('.cell_input, script, style, mjx-container, .highlight, details:not([open]) > :not(summary)').forEach(n => n.remove());
  const text = clone.innerText || clone.textContent || '';
  // visible code inputs
  const codes = Array.from(article.querySelectorAll('.cell_input pre')).filter(visible)
    .map(p => ({lines: p.innerText.replace(/\n+$/, '').split('\n').length, head: p.innerText.slice(0, 60)}));
  done({colWidth, images, wide, widgetAreas, text, codes,
        frames: article.querySelectorAll('[data-ehdob-frames]').length,
        pageWidth: document.documentElement.scrollWidth, viewport: window.innerWidth});
})();
"""


@dataclass
class PageView:
    width: int
    col_width: float
    images: list
    displays: list
    widget_areas: list
    text: str
    codes: list
    frames: int
    page_width: int
    viewport: int


def view_page(driver, url: str | None, width: int, height: int = 1600) -> PageView:
    """Load ``url`` in a window ``width`` px wide and measure what a reader sees.

    ``url=None`` measures the page already loaded (after :func:`browser_support.load_page`).
    """
    from selenium.webdriver.support.ui import WebDriverWait

    driver.set_window_size(width, height)
    if url is not None:
        driver.get(url)
        WebDriverWait(driver, 30).until(lambda d: d.execute_script("return document.readyState") == "complete")
        # widgets render after `load`: give the embed manager a moment
        time.sleep(0.5)
    r = driver.execute_async_script(_PAGE_JS)
    return PageView(width, r["colWidth"], r["images"], r["wide"], r["widgetAreas"], r["text"], r["codes"],
                    r["frames"], r["pageWidth"], r["viewport"])


def page_problems(view: PageView, figures: NotebookFigures | None) -> list[str]:
    """Everything a reader would see wrong on one page at one width."""
    p = []
    w = view.width
    shown = [im for im in view.images if im["natural"] > 0 and im["visible"]]
    if figures is not None:
        fig_ids = {im["figureId"] for im in shown if im["inFigure"]}
        for name in figures.declared:
            if name not in fig_ids:
                p.append(f"[{w}px] figure {name!r} is declared by the notebook but not shown on the page")
        for im in shown:
            if im["inFigure"] and not re.match(r"^Fig(?:ure|\.)\s*\d+(\.\d+)*", im["caption"] or ""):
                p.append(f"[{w}px] figure {im['figureId']!r} has no numbered caption: {im['caption']!r}")
        for im in shown:
            if not (im["inFigure"] or im["frames"] or im.get("inWidget")):
                p.append(f"[{w}px] an image outside any numbered figure: {im['src'][:60]}")
        if view.frames < figures.frames:
            p.append(f"[{w}px] {figures.frames} kernel-free interactive figures drawn, {view.frames} on the page")
        n_need = len(figures.declared) + max(0, figures.frames - figures.frames_declared)
        if len(shown) < n_need:
            p.append(f"[{w}px] the page shows {len(shown)} rendered images, the notebook draws {n_need}")
    for im in view.images:
        if im["alt"] is None or BAD_ALT.search(im["alt"]):
            p.append(f"[{w}px] image without a meaningful alt text ({im['alt']!r}): {im['src'][:60]}")
    for d in view.displays:
        if d["right"] > view.col_width + 2:
            p.append(f"[{w}px] display equation sticks out of the column ({d['right']:.0f} > {view.col_width:.0f} px): "
                     f"{d['text']!r}")
        elif d["content"] > view.col_width + 2 and (w >= 1000 or not d["scrolls"]):
            how = "needs scrolling at desktop width" if w >= 1000 else "is clipped"
            p.append(f"[{w}px] display equation wider than the column ({d['content']:.0f} > {view.col_width:.0f} px), "
                     f"{how}: {d['text']!r}")
    for a in view.widget_areas:
        if a["h"] < 4 or a["content"] == 0:
            p.append(f"[{w}px] an empty output area under a widget ({a['cls']}, {a['h']:.0f} px high)")
    for what, rx in TEXT_PROBLEMS.items():
        for m in list(rx.finditer(view.text))[:3]:
            s = max(0, m.start() - 30)
            p.append(f"[{w}px] the page text contains {what}: …{view.text[s:m.end() + 30]!r}…")
    for c in view.codes:
        if c["lines"] > MAX_VISIBLE_CODE_LINES:
            p.append(f"[{w}px] a visible code cell of {c['lines']} lines (max {MAX_VISIBLE_CODE_LINES}): {c['head']!r}")
    if view.page_width > view.viewport + 2:
        p.append(f"[{w}px] the page scrolls sideways ({view.page_width} px wide in a {view.viewport} px window)")
    return p


def load_problems(rep) -> list[str]:
    """What :func:`browser_support.load_page` found wrong: network, console, MathJax, images, widgets."""
    p = []
    if rep.foreign_requests:
        p.append(f"requests leaving the local server (the book must work offline): {rep.foreign_requests}")
    if rep.failed_requests:
        p.append(f"failed requests: {rep.failed_requests}")
    if rep.console_errors:
        p.append(f"console errors: {rep.console_errors}")
    if rep.math_unrendered:
        p.append(f"{rep.math_unrendered} of {rep.math_elements} math elements not typeset by MathJax")
    if rep.math_elements and not rep.mjx_containers:
        p.append("page has math but no mjx-container: MathJax did not run")
    if rep.raw_tex:
        p.append(f"raw TeX left in the page text: {rep.raw_tex}")
    if rep.broken_images:
        p.append(f"images missing or empty: {rep.broken_images}")
    if rep.widgets_rendered != rep.widget_views:
        p.append(f"only {rep.widgets_rendered} of {rep.widget_views} ipywidgets rendered")
    return p


def figure_problems(figures: NotebookFigures) -> list[str]:
    """Problems visible from the notebook alone (no browser)."""
    p = [f"figure {n!r} has no caption or no alt text in its cell metadata" for n in figures.missing_caption]
    p += [f"cell {i} draws an image but declares no figure (mystnb.figure.name/caption)"
          for i in sorted(figures.undeclared_images)]
    p += [f"figure {n!r} is declared but its cell drew no image (a backend without inline figures?)"
          for n in figures.not_drawn]
    return p
