#!/usr/bin/env bash
# The whole book as one PDF, without TeX and without network (called by
# scripts/build_book.sh after the HTML build; can be re-run on its own):
#   1. jupyter-book build --builder singlehtml: the book as one HTML page. It
#      reuses the HTML build's Sphinx environment and execution cache, so
#      nothing is re-read or re-executed when the HTML build just ran.
#   2. scripts/print_pdf.py: Debian's headless chromium prints that page
#      (MathJax typeset, images decoded; a table of contents with chapter,
#      section and page numbers; page numbers and the version in the margins).
# Writes <book>/_build/html/_downloads/ehdob-book.pdf (linked from the book by
# the footer of every page and by the {ehdob-pdf} role, book/_ext/ehdob_web.py)
# and <book>/_build/pdf/toc.json (its table of contents with page numbers, read
# by tests/test_pdf.py), and prints the PDF's path.
#
# Without chromium + chromedriver it skips with a message, except in CI (fails).
# Env: EHDOB_BOOK_DIR, EHDOB_VENV (as build_book.sh), EHDOB_CHROMIUM, EHDOB_CHROMEDRIVER.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BOOK="$(cd "${EHDOB_BOOK_DIR:-$ROOT/book}" && pwd)"
VENV="${EHDOB_VENV:-$ROOT/.venv}"
export VIRTUAL_ENV="$VENV"
export PATH="$VENV/bin:$PATH"
CHROMIUM="${EHDOB_CHROMIUM:-/usr/bin/chromium}"
CHROMEDRIVER="${EHDOB_CHROMEDRIVER:-/usr/bin/chromedriver}"
OUT="$BOOK/_build/html/_downloads/ehdob-book.pdf"
t0=$SECONDS

if [[ ! -x "$CHROMIUM" || ! -x "$CHROMEDRIVER" ]] || ! command -v pdfinfo >/dev/null; then
  msg="build_pdf: needs $CHROMIUM, $CHROMEDRIVER and pdfinfo (apt-get install chromium chromium-driver poppler-utils)"
  if [[ -n "${CI:-}" ]]; then echo "$msg" >&2; exit 1; fi
  echo "$msg: no PDF built" >&2
  exit 0
fi

echo "build_pdf: jupyter-book build ${BOOK#$ROOT/} --builder singlehtml -W --keep-going"
status=0
jupyter-book build "$BOOK" --builder singlehtml -W --keep-going --quiet || status=$?
if (( status != 0 )); then
  echo "build_pdf: FAILED: the singlehtml build (exit $status); see the log above" >&2
  exit "$status"
fi
root_doc="$(python - "$BOOK/_toc.yml" <<'PY'
import sys, yaml
print(yaml.safe_load(open(sys.argv[1], encoding="utf8"))["root"].removesuffix(".md").removesuffix(".ipynb"))
PY
)"
version="$(python -c 'import ehdob_core; print(ehdob_core.__version__)')"
t_print=$SECONDS
python "$ROOT/scripts/print_pdf.py" "$BOOK/_build/singlehtml/$root_doc.html" "$OUT" --version "$version" \
  --toc-json "$BOOK/_build/pdf/toc.json"
echo "build_pdf: singlehtml $((t_print - t0)) s, print $((SECONDS - t_print)) s"
echo "$OUT"
