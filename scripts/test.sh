#!/usr/bin/env bash
# Set up and run every test:
#   1. scripts/build_book.sh  -> .venv + the built book (the browser tests read it);
#                                 it fails on any cell error or Sphinx warning
#   2. python -m pytest        -> unit tests (tests/), every notebook under nbval
#                                 (notebooks/), the book-build tests and the
#                                 headless-chromium tests of the built pages
# Extra arguments go to pytest, e.g. `bash scripts/test.sh -k browser -x`
# (EHDOB_TEST_WORKERS=0 for a serial run, e.g. with a debugger).
# Exits with pytest's status; "no tests collected" (pytest exit 5) is a failure.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${EHDOB_VENV:-$ROOT/.venv}"
cd "$ROOT"

bash "$ROOT/scripts/build_book.sh"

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
if (( status == 5 )); then
  echo "test.sh: pytest collected no tests: failing" >&2
  exit 1
fi
exit "$status"
