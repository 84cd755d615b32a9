#!/usr/bin/env bash
# Set up and run every test:
#   1. scripts/setup_env.sh    -> .venv (and the vendored assets, scripts/fetch_assets.sh)
#   2. scripts/build_book.sh   -> the built book (the browser tests read it); it fails on
#                                 any cell error or Sphinx warning.  It runs in the
#                                 background, its log in book/_build/build.log, printed
#                                 when it ends; its exit status fails this script too
#   3. python -m pytest        -> unit tests (tests/), every notebook under nbval
#                                 (notebooks/), the book-build tests and the
#                                 headless-chromium tests of the built pages.  It starts
#                                 at once: the tests that read the built book are
#                                 collected last and wait for its HTML pages (then the
#                                 PDF's tests for the PDF: tests/browser_support.py
#                                 wait_for_book_build); the others use the core the
#                                 build leaves idle while a kernel executes a chapter
# Extra arguments go to pytest, e.g. `bash scripts/test.sh -k browser -x`
# (EHDOB_TEST_WORKERS=0 for a serial run, e.g. with a debugger).
# Exits with pytest's status; "no tests collected" (pytest exit 5) is a failure.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${EHDOB_VENV:-$ROOT/.venv}"
cd "$ROOT"

if [[ "${EHDOB_SKIP_SETUP:-0}" != 1 ]]; then
  bash "$ROOT/scripts/setup_env.sh"
fi
# the assets before the tests start (a few tests use the vendored files without the book)
VIRTUAL_ENV="$VENV" PATH="$VENV/bin:$PATH" bash "$ROOT/scripts/fetch_assets.sh"

mkdir -p "$ROOT/book/_build"
BUILD_LOG="$ROOT/book/_build/build.log"
export EHDOB_BOOK_BUILD_STATUS="$ROOT/book/_build/.build-status"        # the whole build's exit status
export EHDOB_HTML_DONE_FILE="$ROOT/book/_build/.build-html-done"        # written when the HTML is built
rm -f "$EHDOB_BOOK_BUILD_STATUS" "$EHDOB_HTML_DONE_FILE"
echo "test.sh: building the book in the background (log: ${BUILD_LOG#$ROOT/})"
# its own process group (setsid), so that an interrupted run stops the whole build with it
setsid bash -c 'rc=0; EHDOB_SKIP_SETUP=1 bash "$1/scripts/build_book.sh" >"$2" 2>&1 || rc=$?
                echo "$rc" >"$3.tmp" && mv "$3.tmp" "$3"' _ "$ROOT" "$BUILD_LOG" "$EHDOB_BOOK_BUILD_STATUS" &
build_pid=$!
trap 'kill -- "-$build_pid" 2>/dev/null || true' EXIT

export VIRTUAL_ENV="$VENV"
export PATH="$VENV/bin:$PATH"
export PYTHONHASHSEED=0
# guard: the tests must run inside the project's own environment
"$VENV/bin/python" - "$VENV" <<'PY'
import pathlib, sys
venv = pathlib.Path(sys.argv[1]).resolve()
if pathlib.Path(sys.prefix).resolve() != venv or sys.prefix == sys.base_prefix:
    sys.exit(f"test.sh: python runs in {sys.prefix}, not in the project's venv {venv}")
PY

# two workers (pytest-xdist): the browser, build and notebook tests wait on other processes much of
# the time; tests/conftest.py keeps a notebook's cells and each shared session fixture on one worker.
# EHDOB_TEST_WORKERS=0 runs everything in this process.
workers="${EHDOB_TEST_WORKERS:-2}"
xdist=()
if [[ "$workers" != 0 ]]; then xdist=(-n "$workers" --dist loadgroup); fi
echo "test.sh: python -m pytest ${xdist[*]} $*"
status=0
"$VENV/bin/python" -m pytest "${xdist[@]}" "$@" || status=$?

wait "$build_pid" || true
trap - EXIT
build_status="$(cat "$EHDOB_BOOK_BUILD_STATUS" 2>/dev/null || echo 1)"
echo "=============================== the book build (${BUILD_LOG#$ROOT/}) ==============================="
if [[ "$build_status" == 0 ]]; then
  grep -E '^(build_book|build_pdf|print_pdf):' "$BUILD_LOG" || true
else
  cat "$BUILD_LOG"
  echo "test.sh: the book build FAILED (exit $build_status): its log is above" >&2
fi
if (( status == 5 )); then
  echo "test.sh: pytest collected no tests: failing" >&2
  exit 1
fi
if [[ "$build_status" != 0 ]]; then exit "$build_status"; fi
exit "$status"
