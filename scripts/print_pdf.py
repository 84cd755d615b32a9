"""Print the single-page HTML book to one PDF with headless Debian Chromium.

Usage: python scripts/print_pdf.py SINGLEHTML_INDEX OUT_PDF

No TeX, no network, no downloaded browser: selenium drives /usr/bin/chromium
through /usr/bin/chromedriver (every host but 127.0.0.1 unresolvable, the page
is opened as file://) and calls the DevTools command ``Page.printToPDF``.

Before printing it waits until every image is decoded and MathJax has
typeset the whole page, then finishes the theme's print-only table of
contents (``#jb-print-toc``): chapter numbers and titles, and page numbers.
The page numbers need two passes: the first print tells, through the PDF's
named destinations (``pdfinfo -dests``), on which page every chapter starts;
they are written into the table of contents and the page is printed again
(the table keeps its length, so the pages do not move).  The header carries
the title and version, the footer "page / pages".
"""
from __future__ import annotations

import argparse
import base64
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from urllib.parse import unquote

CHROMIUM = os.environ.get("EHDOB_CHROMIUM", "/usr/bin/chromium")
CHROMEDRIVER = os.environ.get("EHDOB_CHROMEDRIVER", "/usr/bin/chromedriver")
FLAGS = (
    "--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--disable-extensions", "--window-size=1100,1400",
    "--host-resolver-rules=MAP * ~NOTFOUND, EXCLUDE 127.0.0.1",
    "--allow-file-access-from-files",   # the widget manager and MathJax load their parts relative to the page
)

SETTLE_JS = r"""
const done = arguments[arguments.length - 1];
(async () => {
  const imgs = Array.from(document.images);
  imgs.forEach(im => { im.loading = 'eager'; });
  await Promise.all(imgs.map(im => im.decode().catch(() => null)));
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) {
    try { await MathJax.startup.promise; } catch (e) {}
    if (MathJax.typesetPromise) { try { await MathJax.typesetPromise(); } catch (e) {} }
  }
  await document.fonts.ready;
  const maths = Array.from(document.querySelectorAll('.math'));
  const left = maths.filter(m => m.querySelector('mjx-container') === null && !m.closest('mjx-container')).length;
  const broken = imgs.filter(im => !im.complete || im.naturalWidth === 0).map(im => im.src);
  done({maths: maths.length, unrendered: left, images: imgs.length, broken: broken});
})();
"""

# The printed table of contents: every included document (anchor span#document-NAME, as
# the singlehtml builder writes it) with its number and title, and the numbered sections of
# the numbered chapters.  Each entry links to a plain-id anchor, which Chromium keeps as a
# named destination of the PDF (read back by pdfinfo -dests for the page numbers).
TOC_JS = r"""
const article = document.querySelector('article.bd-article') || document.querySelector('main') || document.body;
const docs = Array.from(document.querySelectorAll('span[id^="document-"]'));
const nav = document.createElement('nav');
nav.id = 'ehdob-print-toc';
nav.setAttribute('aria-label', 'Table of contents');
const h = document.createElement('h2');
h.textContent = 'Contents';
nav.append(h);
const list = document.createElement('ol');
nav.append(list);
const out = [];
function entry(parent, heading, level, doc) {
  const i = out.length;
  const dest = 'ehdob-dest-' + i;
  const li = document.createElement('li');
  li.className = 'ehdob-toc-l' + level;
  const a = document.createElement('a');
  a.href = '#' + dest;
  const num = heading.querySelector('.section-number');
  const ts = document.createElement('span');
  ts.className = 'ehdob-toc-title';
  // the heading's own nodes (typeset maths included), without its number and permalink
  Array.from(heading.childNodes)
      .filter(n => !(n.classList && (n.classList.contains('headerlink') || n.classList.contains('section-number'))))
      .forEach(n => ts.append(n.cloneNode(true)));
  ts.querySelectorAll('[id]').forEach(n => n.removeAttribute('id'));
  heading.id = dest;            // the heading itself is the destination (its section keeps its own id)
  const title = ts.textContent.trim();
  const ns = document.createElement('span');
  ns.className = 'ehdob-toc-number';
  ns.textContent = num ? num.textContent.trim().replace(/\.$/, '') : '';
  const leader = document.createElement('span');
  leader.className = 'ehdob-toc-leader';
  const ps = document.createElement('span');
  ps.className = 'ehdob-toc-page';
  a.append(ns, ts, leader, ps);
  li.append(a);
  parent.append(li);
  out.push({dest: dest, number: ns.textContent, title: title, level: level, doc: doc});
  return li;
}
for (const span of docs) {
  const section = span.nextElementSibling;
  const heading = section && section.querySelector('h1, h2');
  if (!heading) continue;
  const doc = span.id.replace(/^document-/, '');
  const li = entry(list, heading, 1, doc);
  if (!heading.querySelector('.section-number')) continue;     // front and back matter: title only
  const subs = Array.from(section.querySelectorAll(':scope > section > h3'))
      .filter(h3 => h3.querySelector('.section-number'));
  if (subs.length) {
    const sub = document.createElement('ol');
    li.append(sub);
    subs.forEach(h3 => entry(sub, h3, 2, doc));
  }
}
const title = document.querySelector('#jb-print-docs-body');
(title || article.firstChild).after(nav);
return out;
"""

# Print-only changes of the page (after typesetting):
# * MathJax's hidden assistive MathML (a copy of every formula for screen readers
#   on the web page) is a third of the DOM and makes Chromium's print layout
#   three times slower; nothing of it is visible on paper.
# * a version line under the title of the title page.
PREPARE_JS = r"""
document.querySelectorAll('mjx-assistive-mml').forEach(m => m.remove());
const title = document.querySelector('#jb-print-docs-body h1');
if (title && arguments[0] && !document.querySelector('.ehdob-print-version')) {
  const p = document.createElement('p');
  p.className = 'ehdob-print-version';
  p.textContent = arguments[0];
  title.after(p);
}
"""

SET_PAGES_JS = r"""
const pages = arguments[0];
document.querySelectorAll('#ehdob-print-toc .ehdob-toc-page').forEach((el, i) => {
  el.textContent = pages[i] ? String(pages[i]) : '';
});
"""

HEADER = ('<div style="font-size:7pt;width:100%;margin:0 12mm;color:#555;display:flex;justify-content:space-between;">'
          '<span>{title}</span><span>version {version}</span></div>')
FOOTER = ('<div style="font-size:8pt;width:100%;text-align:center;color:#333;">'
          '<span class="pageNumber"></span> / <span class="totalPages"></span></div>')


def make_driver():
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    opts = webdriver.ChromeOptions()
    opts.binary_location = CHROMIUM
    for flag in FLAGS:
        opts.add_argument(flag)
    profile = tempfile.mkdtemp(prefix="ehdob-pdf-profile-")
    opts.add_argument(f"--user-data-dir={profile}")
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(executable_path=CHROMEDRIVER), options=opts)
    driver.set_page_load_timeout(120)
    driver.set_script_timeout(180)
    return driver


def print_once(driver, title: str, version: str, tagged: bool = True) -> bytes:
    params = {
        "printBackground": True,
        "displayHeaderFooter": True,
        "headerTemplate": HEADER.format(title=_html_escape(title), version=_html_escape(version)),
        "footerTemplate": FOOTER,
        "paperWidth": 8.27, "paperHeight": 11.69,           # A4, inches
        "marginTop": 0.6, "marginBottom": 0.6, "marginLeft": 0.55, "marginRight": 0.55,
        # a tagged PDF (structure for screen readers) with bookmarks from the headings (Chromium
        # builds the outline from the tags); twice the size and slower, so the page-finding
        # pass is printed without
        "generateTaggedPDF": tagged,
        "generateDocumentOutline": tagged,
    }
    result = driver.execute_cdp_cmd("Page.printToPDF", params)
    return base64.b64decode(result["data"])


def _html_escape(text: str) -> str:
    return text.replace("&", "&amp;").replace("<", "&lt;").replace(">", "&gt;")


def named_destinations(pdf: Path) -> dict[str, int]:
    """``{name: page}`` from ``pdfinfo -dests`` (poppler-utils)."""
    out = subprocess.run(["pdfinfo", "-dests", str(pdf)], capture_output=True, text=True, check=True).stdout
    dests = {}
    for line in out.splitlines():
        m = re.match(r"\s*(\d+)\s+\[.*?\]\s+\"(.*)\"\s*$", line)
        if m:
            dests[unquote(m.group(2))] = int(m.group(1))
    return dests


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("html", type=Path, help="the singlehtml builder's page (book/_build/singlehtml/intro.html)")
    ap.add_argument("pdf", type=Path, help="the PDF to write")
    ap.add_argument("--title", default="")
    ap.add_argument("--version", default="")
    ap.add_argument("--toc-json", type=Path, default=None,
                    help="also write the table of contents (doc, number, title, level, page) as JSON")
    a = ap.parse_args(argv)

    t0 = time.monotonic()
    driver = make_driver()
    try:
        driver.get(a.html.resolve().as_uri())
        for _ in range(600):
            if driver.execute_script("return document.readyState") == "complete":
                break
            time.sleep(0.1)
        state = driver.execute_async_script(SETTLE_JS)
        t_loaded = time.monotonic()
        if state["unrendered"] or state["broken"]:
            print(f"print_pdf: {state['unrendered']} of {state['maths']} math elements not typeset, "
                  f"broken images {state['broken'][:5]}", file=sys.stderr)
            return 1
        # the singlehtml builder writes no search index, but the theme's search script asks for one
        severe = [e["message"] for e in driver.get_log("browser")
                  if e.get("level") == "SEVERE" and "searchindex.js" not in e["message"]]
        if severe:
            print(f"print_pdf: console errors on the page: {severe[:5]}", file=sys.stderr)
            return 1
        driver.execute_script(PREPARE_JS, f"Version {a.version}" if a.version else "")
        entries = driver.execute_script(TOC_JS)
        if not entries:
            print("print_pdf: no document anchors (span#document-*) in the page: not a singlehtml build?",
                  file=sys.stderr)
            return 1
        title = a.title or driver.title
        # lay the page out once as printed, so that every font the printed layout needs
        # (and only it) is loaded before the first print; otherwise the first pass may
        # use fallback metrics and paginate differently from the second
        driver.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": "print"})
        driver.execute_async_script("const done = arguments[0]; document.body.offsetHeight; "
                                    "document.fonts.ready.then(() => done(true));")
        driver.execute_cdp_cmd("Emulation.setEmulatedMedia", {"media": ""})
        # pass 1 (untagged) finds the pages; each further pass (tagged) prints them into the TOC
        # and checks that they did not move (at most three passes)
        pages, pdf, passes = None, None, 0
        with tempfile.TemporaryDirectory() as tmp:
            while passes < 3:
                pdf = print_once(driver, title, a.version, tagged=pages is not None)
                passes += 1
                (Path(tmp) / "pass.pdf").write_bytes(pdf)
                dests = named_destinations(Path(tmp) / "pass.pdf")
                found = [dests.get(e["dest"]) for e in entries]
                missing = [e["title"] for e, p in zip(entries, found) if p is None]
                if missing:
                    print(f"print_pdf: no page found for {missing}", file=sys.stderr)
                    return 1
                if found == pages:
                    break
                pages = found
                driver.execute_script(SET_PAGES_JS, pages)
            else:
                print("print_pdf: the page numbers of the table of contents did not settle in 3 passes",
                      file=sys.stderr)
                return 1
        t_first = time.monotonic()
    finally:
        driver.quit()
    a.pdf.parent.mkdir(parents=True, exist_ok=True)
    a.pdf.write_bytes(pdf)
    if a.toc_json:
        a.toc_json.parent.mkdir(parents=True, exist_ok=True)
        a.toc_json.write_text(json.dumps([{**e, "page": p} for e, p in zip(entries, pages)], indent=1,
                                         ensure_ascii=False), encoding="utf8")
    t_end = time.monotonic()
    print(f"print_pdf: {a.pdf} ({len(pdf) / 1e6:.1f} MB, {state['images']} images, {state['maths']} math elements) "
          f"in {t_end - t0:.0f} s (load + MathJax {t_loaded - t0:.0f} s, {passes} print passes "
          f"{t_first - t_loaded:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
