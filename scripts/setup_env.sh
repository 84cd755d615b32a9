#!/usr/bin/env bash
# Create (or reuse) the project's virtual environment .venv from the project's
# files alone:
#   python3 -m venv .venv   (no system site-packages)
#   pip install -r requirements.txt
#   pip install -e .        (ehdob_core, editable)
#   pip check
#   git filter for *.ipynb (nbstripout; .gitattributes) and a warm numba cache
# The venv is (re)created from scratch whenever it is missing, is not a clean
# venv, or the hash of requirements.txt + pyproject.toml + the Python version
# differs from the stamp written after the last successful install, so nothing
# installed by hand can hide a missing requirement for long.
#
# Env: PYTHON (default python3), EHDOB_VENV (default <repo>/.venv).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
PYTHON="${PYTHON:-python3}"
VENV="${EHDOB_VENV:-$ROOT/.venv}"
STAMP="$VENV/.ehdob-requirements.sha256"

want="$(
  {
    cat "$ROOT/requirements.txt" "$ROOT/pyproject.toml"
    "$PYTHON" -c 'import sys; print(sys.version)'
  } | sha256sum | cut -d' ' -f1
)"

fresh=0
if [[ ! -x "$VENV/bin/python" ]]; then
  echo "setup_env: no virtualenv at $VENV"; fresh=1
elif ! grep -qx 'include-system-site-packages = false' "$VENV/pyvenv.cfg" 2>/dev/null; then
  echo "setup_env: $VENV uses system site-packages"; fresh=1
elif [[ ! -f "$STAMP" || "$(cat "$STAMP")" != "$want" ]]; then
  echo "setup_env: requirements.txt / pyproject.toml / Python changed since the last install"; fresh=1
fi

if (( fresh )); then
  echo "setup_env: creating a fresh virtualenv at $VENV ($("$PYTHON" --version))"
  t0=$SECONDS
  "$PYTHON" -m venv --clear "$VENV"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check -r "$ROOT/requirements.txt"
  "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check -e "$ROOT"
  echo "$want" >"$STAMP"
  echo "setup_env: installed in $((SECONDS - t0)) s"
else
  # cheap: keeps the editable install pointing at this checkout
  if ! "$VENV/bin/python" -c 'import ehdob_core, pathlib, sys; sys.exit(pathlib.Path(ehdob_core.__file__).resolve().parent.parent != pathlib.Path(sys.argv[1]).resolve())' "$ROOT" 2>/dev/null; then
    "$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps -e "$ROOT"
  fi
  echo "setup_env: virtualenv $VENV up to date"
fi

"$VENV/bin/python" -m pip check --disable-pip-version-check

# Committed notebooks stay output-free after a class: .gitattributes sends *.ipynb through
# scripts/nbstripout_filter (git runs it from the top of the working tree, so the relative
# path is right in every clone and worktree).
if git -C "$ROOT" rev-parse --is-inside-work-tree >/dev/null 2>&1; then
  filter="sh scripts/nbstripout_filter"
  [[ "$VENV" == "$ROOT/.venv" ]] || filter="EHDOB_VENV='$VENV' $filter"
  git -C "$ROOT" config filter.nbstripout.clean "$filter"
  git -C "$ROOT" config filter.nbstripout.smudge cat
  git -C "$ROOT" config filter.nbstripout.required true
  git -C "$ROOT" config diff.ipynb.textconv "$filter --textconv"
fi
# A Jupyter started from this venv saves the chapter notebooks without outputs, too (a
# pre-save hook, scripts/jupyter_server_config.py): the files stay as committed after a class.
mkdir -p "$VENV/etc/jupyter"
"$VENV/bin/python" - "$ROOT/scripts/jupyter_server_config.py" "$VENV/etc/jupyter/jupyter_server_config.py" <<'PY'
import pathlib, sys
src, dst = sys.argv[1], pathlib.Path(sys.argv[2])
dst.write_text("# written by scripts/setup_env.sh: the project's Jupyter settings\n"
               f"import runpy\nrunpy.run_path({src!r}, init_globals={{'c': c}})\n")
PY
# Compile every numba kernel the chapters use into numba's on-disk cache, so that the first
# slider move in class is as fast as the tenth (a few seconds when the cache is warm).
"$VENV/bin/python" "$ROOT/scripts/warm_numba.py" --quiet
