#!/usr/bin/env bash
# Set up a fresh machine and build the book:
#   1. scripts/setup_env.sh    -> .venv (requirements.txt + ehdob_core, pip check)
#   2. scripts/fetch_assets.sh -> book/_vendor (MathJax, RequireJS, widget manager; npm registry)
#   3. jupyter-book build book --all -W --keep-going, executing every notebook
#      (book/_config.yml: raise_on_error, per-cell timeout)
#   4. scripts/build_pdf.sh -> book/_build/html/_downloads/ehdob-book.pdf (the whole book)
# Prints the absolute path of book/_build/html/index.html.
# Exits non-zero on any cell error, execution timeout or Sphinx warning.
#
# Execution cache: notebooks are executed through jupyter-cache
# (book/_build/.jupyter_cache), which re-runs a notebook only when its code
# changes. The cache is wiped -- so every notebook is executed from scratch --
# when CI is set, when EHDOB_FRESH=1, and whenever ehdob_core/, requirements.txt,
# pyproject.toml or book/_config.yml changed since the cache was filled (the
# cache alone would not notice a change of the package the notebooks import).
#
# Env: EHDOB_BOOK_DIR (default <repo>/book; the build test points it at a copy),
#      EHDOB_SKIP_SETUP=1 (skip step 1, use the existing .venv),
#      EHDOB_FRESH=1 (execute everything from scratch).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BOOK="$(cd "${EHDOB_BOOK_DIR:-$ROOT/book}" && pwd)"
VENV="${EHDOB_VENV:-$ROOT/.venv}"
t_start=$SECONDS

if [[ "${EHDOB_SKIP_SETUP:-0}" != 1 ]]; then
  bash "$ROOT/scripts/setup_env.sh"
fi
export VIRTUAL_ENV="$VENV"
export PATH="$VENV/bin:$PATH"
# No MPLBACKEND here: the kernels inherit this environment, and MPLBACKEND=Agg
# makes plt.show() draw nothing (every figure vanished from the book). The
# chapters call ehdob_core.chapter.setup(), which draws inline regardless.
export PYTHONHASHSEED=0

bash "$ROOT/scripts/fetch_assets.sh"

# --- execution cache invalidation (see header)
CACHE="$BOOK/_build/.jupyter_cache"
KEY_FILE="$BOOK/_build/.ehdob-cache-key"
key="$(
  cd "$ROOT"
  { find ehdob_core -name '*.py' -print0 | sort -z | xargs -0 sha256sum
    sha256sum requirements.txt pyproject.toml "$BOOK/_config.yml"; } | sha256sum | cut -d' ' -f1
)"
if [[ -n "${CI:-}" || "${EHDOB_FRESH:-0}" == 1 || ! -f "$KEY_FILE" || "$(cat "$KEY_FILE")" != "$key" ]]; then
  if [[ -d "$CACHE" ]]; then echo "build_book: wiping the execution cache (fresh execution of every notebook)"; fi
  rm -rf "$CACHE"
fi
mkdir -p "$BOOK/_build"
echo "$key" >"$KEY_FILE"

echo "build_book: jupyter-book build ${BOOK#$ROOT/} --all -W --keep-going"
t_build=$SECONDS
status=0
jupyter-book build "$BOOK" --all -W --keep-going || status=$?
if (( status != 0 )); then
  echo "build_book: FAILED (exit $status) after $((SECONDS - t_build)) s: a cell error, a timeout or a Sphinx warning; see the log above" >&2
  exit "$status"
fi
INDEX="$BOOK/_build/html/index.html"
if [[ ! -f "$INDEX" ]]; then
  echo "build_book: FAILED: $INDEX was not written" >&2
  exit 1
fi
t_pdf=$SECONDS
bash "$ROOT/scripts/build_pdf.sh"   # the whole book as one PDF: singlehtml + headless chromium
echo "build_book: built in $((t_pdf - t_build)) s, PDF in $((SECONDS - t_pdf)) s (total $((SECONDS - t_start)) s)"
echo "$INDEX"
