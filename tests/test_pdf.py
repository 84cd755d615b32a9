"""The PDF of the whole book (scripts/build_pdf.sh, run by scripts/build_book.sh).

Read with poppler-utils (pdftotext, pdfimages, pdfinfo), compared with the
built HTML pages -- never with numbers copied from a run:

* no raw TeX in the text outside code (MathJax typeset everything before printing);
* every chapter's pages hold at least as many images as its HTML page shows;
* the table of contents lists every document of the book with its chapter and
  section numbers as the HTML pages number them, and the page it gives is the
  page on which that heading is printed;
* page numbers and the version in the margins, a plausible page count;
* every HTML page links the PDF (footer), and the link resolves.
"""
from __future__ import annotations

import html
import json
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import pytest

import browser_support as bs

ROOT = bs.ROOT
PDF_REL = "_downloads/ehdob-book.pdf"
TOC_JSON = ROOT / "book" / "_build" / "pdf" / "toc.json"
SINGLEHTML = ROOT / "book" / "_build" / "singlehtml"

#: TeX that MathJax would have turned into maths: left as text, it means math was printed unrendered.
RAW_TEX = re.compile(r"\\frac|\\dfrac|\\\(|\\\)|\\\[|\\\]|\$\$|\\begin\{|\\left[(\[|.]|\\mathbf\{|\\operatorname")


def _run(*cmd: str) -> str:
    if shutil.which(cmd[0]) is None:
        pytest.fail(f"{cmd[0]} not found: apt-get install poppler-utils", pytrace=False)
    return subprocess.run(cmd, capture_output=True, text=True, check=True, timeout=120).stdout


@pytest.fixture(scope="module")
def pdf(book_html_dir) -> Path:
    path = book_html_dir / PDF_REL
    if not path.is_file():
        pytest.fail(f"{path} is missing: scripts/build_book.sh builds it (scripts/build_pdf.sh)", pytrace=False)
    return path


@pytest.fixture(scope="module")
def pages(pdf) -> list[str]:
    """Text of every page (pdftotext, reading order), index 0 = page 1."""
    text = _run("pdftotext", "-enc", "UTF-8", str(pdf), "-")
    out = text.split("\f")
    if out and not out[-1].strip():
        out.pop()
    return out


@pytest.fixture(scope="module")
def toc() -> list[dict]:
    if not TOC_JSON.is_file():
        pytest.fail(f"{TOC_JSON} is missing: scripts/build_pdf.sh writes it", pytrace=False)
    return json.loads(TOC_JSON.read_text(encoding="utf8"))


def _squash(text: str) -> str:
    return re.sub(r"\s+", "", text)


# ----------------------------------------------------------------------------- the HTML side
class _PageScan(HTMLParser):
    """What a built HTML page shows: its images (not inside a closed <details>), the text of
    its code (<pre>, <code>, API signatures), and its headings with a permalink (the article's
    own h1/h2, not the theme's print-only title)."""

    CODE_TAGS = {"pre", "code", "tt", "kbd", "samp"}

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.images = 0
        self._details = 0            # depth of closed <details>
        self._code: list[str] = []   # stack of open code-like tags
        self.code: list[str] = []
        self._heading = None         # [tag, text parts, has permalink]
        self.headings: list[tuple[str, str]] = []

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        classes = (a.get("class") or "").split()
        if tag == "details" and "open" not in a:
            self._details += 1
        elif tag == "img" and not self._details:
            self.images += 1
        if tag in self.CODE_TAGS or ("sig" in classes and tag == "dt"):
            self._code.append(tag)
        if tag in ("h1", "h2"):
            self._heading = [tag, [], False]
        elif tag == "a" and self._heading and "headerlink" in classes:
            self._heading[2] = True
            self._heading[1].append("\0")   # cut the permalink sign

    def handle_endtag(self, tag):
        if tag == "details" and self._details:
            self._details -= 1
        if self._code and self._code[-1] == tag:
            self._code.pop()
            self.code.append("\n")
        if tag in ("h1", "h2") and self._heading and self._heading[0] == tag:
            if self._heading[2]:
                text = "".join(self._heading[1]).split("\0")[0]
                self.headings.append((tag, " ".join(text.split())))
            self._heading = None

    def handle_data(self, data):
        if self._code:
            self.code.append(data)
        if self._heading:
            self._heading[1].append(data)


def _scan(path: Path) -> _PageScan:
    scan = _PageScan()
    scan.feed(path.read_text(encoding="utf8"))
    return scan


# ----------------------------------------------------------------------------- tests
def test_no_raw_tex_outside_code(pages):
    """MathJax rendered every formula: TeX markup appears only where the book shows code."""
    code = _squash("".join(_scan(SINGLEHTML / f"{bs.toc_pages()[0]}.html").code))
    hits = []
    for number, page in enumerate(pages, start=1):
        for line in page.splitlines():
            if RAW_TEX.search(line) and _squash(line) not in code:
                hits.append(f"page {number}: {line.strip()[:100]}")
    assert not hits, f"{len(hits)} lines of raw TeX in the PDF (not from code cells):\n" + "\n".join(hits[:15])


def test_every_figure_of_every_chapter_is_in_the_pdf(pdf, pages, toc, book_html_dir):
    """Per document: images on its PDF pages >= images its HTML page shows (0 would mean a figure bug)."""
    rows = _run("pdfimages", "-list", str(pdf)).splitlines()[2:]
    per_page: dict[int, int] = {}
    for row in rows:
        cols = row.split()
        if cols[2] == "image":            # not the soft masks (alpha channels) of those images
            per_page[int(cols[0])] = per_page.get(int(cols[0]), 0) + 1
    n_pages = len(pages)
    starts = [e for e in toc if e["level"] == 1]
    problems, shown_total = [], 0
    for i, entry in enumerate(starts):
        first = entry["page"]
        last = starts[i + 1]["page"] - 1 if i + 1 < len(starts) else n_pages
        in_pdf = sum(per_page.get(p, 0) for p in range(first, last + 1))
        shown = _scan(book_html_dir / f"{entry['doc']}.html").images
        shown_total += shown
        if in_pdf < shown:
            problems.append(f"{entry['doc']}: {shown} images on the HTML page, {in_pdf} on PDF pages {first}-{last}")
    assert shown_total > 0, "no HTML page shows an image: the figure bug (MPLBACKEND) is back, nothing to compare"
    assert not problems, "figures missing from the PDF:\n  " + "\n  ".join(problems)


def test_toc_lists_every_document_with_html_numbering(toc, pages, pdf, book_html_dir):
    """The printed TOC: every document of book/_toc.yml, numbered as the HTML pages number it,
    with the page on which its title is printed."""
    docs = bs.toc_pages()[1:]                          # the root page is the PDF's first document
    assert [e["doc"] for e in toc if e["level"] == 1] == docs, "the PDF's TOC and book/_toc.yml disagree"
    last_toc_page = min(e["page"] for e in toc) - 1
    toc_lines = _run("pdftotext", "-layout", "-enc", "UTF-8", "-f", "1", "-l", str(last_toc_page),
                     str(pdf), "-").splitlines()
    assert any(line.strip() == "Contents" for line in toc_lines)
    problems = []
    for doc in docs:
        scan = _scan(book_html_dir / f"{doc}.html")
        title = next(t for tag, t in scan.headings if tag == "h1")          # "2. The disturbance observer"
        m = re.match(r"(\d+)\.\s+(.*)", title)
        number, text = (m.group(1), m.group(2)) if m else ("", title)
        entry = next(e for e in toc if e["doc"] == doc and e["level"] == 1)
        if entry["number"] != number:
            problems.append(f"{doc}: number {entry['number']!r} in the PDF, {number!r} in the HTML")
        # the TOC line "2    The disturbance observer ........ 24" (a long title may wrap once)
        words = text.split()[:3]
        head = re.compile(r"^\s*" + (re.escape(number) + r"\s+" if number else "") + r"\s+".join(map(re.escape, words)))
        at = [i for i, line in enumerate(toc_lines) if head.match(line)]
        if not at:
            problems.append(f"{doc}: {title!r} not in the printed table of contents")
        elif not any(re.search(rf"\s{entry['page']}\s*$", line) for line in toc_lines[at[0]:at[0] + 2]):
            problems.append(f"{doc}: the TOC line of {title!r} does not end in page {entry['page']}")
        if _squash(text)[:30] not in _squash(pages[entry["page"] - 1]):
            problems.append(f"{doc}: the TOC says page {entry['page']}, but {text!r} is not printed there")
    numbered = [e["number"] for e in toc if e["level"] == 1 and e["number"]]
    assert numbered == [str(i) for i in range(1, len(numbered) + 1)] and len(numbered) >= 10, numbered
    assert not problems, "\n".join(problems)


def _words(text: str) -> list[str]:
    """The words of a title (maths, typeset as glyphs pdftotext spells differently, left out)."""
    return re.findall(r"[A-Za-z]{3,}", text)


def test_section_page_numbers_point_at_their_headings(toc, pages):
    problems = []
    sections = [e for e in toc if e["level"] == 2]
    for e in sections:
        page = _squash(pages[e["page"] - 1])
        missing = [w for w in _words(e["title"]) if w not in page]
        if missing or e["number"].rstrip(".") not in page:
            problems.append(f"{e['number']} {e['title']!r}: not on page {e['page']} (missing {missing})")
    assert len(sections) >= 30, f"only {len(sections)} numbered sections in the PDF's TOC"
    assert not problems, "\n".join(problems[:20])


def test_page_numbers_version_and_page_count(pdf, pages):
    import ehdob_core

    info = _run("pdfinfo", str(pdf))
    n = int(re.search(r"^Pages:\s+(\d+)", info, re.M).group(1))
    assert n == len(pages)
    footers = sum(1 for i, p in enumerate(pages, start=1) if re.search(rf"(^|\n)\s*{i} / {n}\s*($|\n)", p))
    assert footers == n, f"'page / pages' footer on {footers} of {n} pages"
    version = ehdob_core.__version__
    assert f"Version {version}" in pages[0], "the title page states the version"
    assert sum(f"version {version}" in p for p in pages) == n, "the header of every page states the version"
    # plausible: an A4 page at this type size holds at most ~5000 characters; a page with
    # under 200 characters and no figure means a broken layout (blank pages)
    chars = sum(len(_squash(p)) for p in pages)
    assert chars / 5000 <= n <= chars / 200 + 40, f"{n} pages for {chars} characters of text"


def test_every_page_links_the_pdf(book_html_dir, pdf):
    missing, broken = [], []
    for doc in bs.toc_pages():
        page = book_html_dir / f"{doc}.html"
        hrefs = re.findall(r'<a class="ehdob-pdf-link[^"]*" href="([^"]+)"', page.read_text(encoding="utf8"))
        if not hrefs:
            missing.append(doc)
        for href in hrefs:
            if (page.parent / html.unescape(href)).resolve() != pdf.resolve():
                broken.append(f"{doc}: {href}")
    assert not missing and not broken, f"pages without the PDF link: {missing}; links elsewhere: {broken}"
