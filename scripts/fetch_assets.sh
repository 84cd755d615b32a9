#!/usr/bin/env bash
# Fetch the JavaScript the built book needs to render with no network:
#   * MathJax 3          (npm package `mathjax`)            -> math
#   * RequireJS          (npm package `requirejs`)          -> AMD loader the widget manager needs
#   * the ipywidgets HTML embed manager (`@jupyter-widgets/html-manager`,
#     its dist/embed-amd.js plus the font files it loads)   -> kernel-free widgets
#   * axe-core          (npm package `axe-core`, axe.min.js) -> the accessibility test
#     (tests/test_a11y.py injects it into every page; book/_config.yml's
#     exclude_patterns keep it out of the published _static/)
#
# They come from the npm registry only (`npm pack`, exact versions, sha512
# integrity checked against the pins below) and land in book/_vendor/, which is
# git-ignored and never committed.  A local Sphinx extension
# (book/_ext/ehdob_book.py) copies book/_vendor/ into the HTML output's
# _static/ folder; _config.yml points MathJax and MyST-NB's nb_ipywidgets_js at
# those copies.
#
# Idempotent: does nothing when book/_vendor/.stamp already records these pins.
# Usage: bash scripts/fetch_assets.sh [--force]
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
DEST="$ROOT/book/_vendor"

# name version sha512-integrity (as the registry reports it; `npm view NAME@VER dist.integrity`)
PINS=(
  "mathjax 3.2.2 sha512-Bt+SSVU8eBG27zChVewOicYs7Xsdt40qm4+UpHyX7k0/O9NliPc+x77k1/FEsPsjKPZGJvtRZM1vO+geW0OhGw=="
  "requirejs 2.3.7 sha512-DouTG8T1WanGok6Qjg2SXuCMzszOo0eHeH9hDZ5Y4x8Je+9JB38HdTLT4/VA8OaUhBa0JPVHJ0pyBkM1z+pDsw=="
  "@jupyter-widgets/html-manager 1.0.15 sha512-5thBIV6ymNgmPVOHvzx+gGy8ZSKmSazhtGw4/c4xJDVzRhG9PTeQsRjF3FUTopvFi//SABeNz1yp47bCrJ3CQA=="
  "axe-core 4.14.1 sha512-FHfa+lmNjQZfJz1q8wKqIDwC6DExcHt/pkjNQb09a3NPjCKg2rhu5qb2S4r76ASyFNNtuFooJpZe37OgudVGtQ=="
)
STAMP_CONTENT="$(printf '%s\n' "${PINS[@]}")"

if [[ "${1:-}" != "--force" && -f "$DEST/.stamp" ]] && [[ "$(cat "$DEST/.stamp")" == "$STAMP_CONTENT" ]] \
   && [[ -f "$DEST/mathjax/tex-mml-chtml.js" && -f "$DEST/require.js" && -f "$DEST/html-manager/embed-amd.js" \
         && -f "$DEST/axe/axe.min.js" ]]; then
  echo "fetch_assets: vendor assets up to date in ${DEST#$ROOT/}"
  exit 0
fi

command -v npm >/dev/null || { echo "fetch_assets: npm not found (apt-get install npm)" >&2; exit 1; }

TMP="$(mktemp -d)"
trap 'rm -rf "$TMP"' EXIT

specs=()
for pin in "${PINS[@]}"; do read -r name ver _ <<<"$pin"; specs+=("$name@$ver"); done
echo "fetch_assets: npm pack ${specs[*]}"
(cd "$TMP" && npm pack --silent --json "${specs[@]}" >pack.json)

# integrity check against the pins (npm already checks the registry's own hash)
python3 - "$TMP/pack.json" "${PINS[@]}" <<'PY'
import json, sys
packed = {d["name"]: d for d in json.load(open(sys.argv[1]))}
for pin in sys.argv[2:]:
    name, ver, integ = pin.split()
    d = packed.get(name)
    if d is None or d["version"] != ver or d["integrity"] != integ:
        sys.exit(f"fetch_assets: integrity/version mismatch for {name}@{ver}: got {d and (d['version'], d['integrity'])}")
PY

unpack() {  # tarball-glob subdir
  local dir="$TMP/x_$2"; mkdir -p "$dir"
  tar -xzf "$(ls "$TMP"/$1)" -C "$dir"
  echo "$dir/package"
}

NEW="$TMP/vendor"
mkdir -p "$NEW/html-manager"
mj="$(unpack 'mathjax-*.tgz' mathjax)"
cp -r "$mj/es5" "$NEW/mathjax"
cp "$mj/LICENSE" "$NEW/mathjax/LICENSE"

rq="$(unpack 'requirejs-*.tgz' requirejs)"
cp "$rq/require.js" "$NEW/require.js"

hm="$(unpack 'jupyter-widgets-html-manager-*.tgz' hm)"
cp "$hm/dist/embed-amd.js" "$NEW/html-manager/"
# the fonts (font-awesome) that embed-amd.js's CSS loads relative to itself
find "$hm/dist" -maxdepth 1 -type f \( -name '*.woff' -o -name '*.woff2' -o -name '*.ttf' -o -name '*.eot' -o -name '*.svg' \) \
  -exec cp {} "$NEW/html-manager/" \;
cp "$hm/LICENSE" "$NEW/html-manager/LICENSE" 2>/dev/null || true

axe="$(unpack 'axe-core-*.tgz' axe)"
mkdir -p "$NEW/axe"
cp "$axe/axe.min.js" "$NEW/axe/"
cp "$axe/LICENSE" "$NEW/axe/LICENSE" 2>/dev/null || true

printf '%s\n' "$STAMP_CONTENT" >"$NEW/.stamp"
rm -rf "$DEST"
mkdir -p "$(dirname "$DEST")"
mv "$NEW" "$DEST"
echo "fetch_assets: vendor assets in ${DEST#$ROOT/} ($(du -sh "$DEST" | cut -f1))"
