#!/usr/bin/env bash
# The figures of docs/view.md: runs the Table II scenario (12 s at 500 Hz), prints the size of its
# view.html and of the parts inside it, and takes docs/img/view.png and view_table3.png with
# headless Chromium.
# Usage: bash scripts/view-figures.sh   (HITASK=path/to/hitask to use another build)
set -euo pipefail
cd "$(dirname "$0")/.."
hitask=${HITASK:-}
if [[ -z "${hitask}" ]]; then
  bash scripts/install-deps.sh
  cmake --preset release >/dev/null
  cmake --build --preset release -j "$(nproc)" --target hitask
  hitask=build/release/apps/hitask
fi
out=out/table2_point_to_point
"${hitask}" run scenarios/table2_point_to_point.yaml --out "${out}" >/dev/null 2>&1
page="$(pwd)/${out}/view.html"
python3 - "${page}" <<'PY'
import re, sys
page = open(sys.argv[1], encoding="utf-8").read()
data = re.search(r'id="hitask-data">(.*?)</script>', page, re.S).group(1)
three = re.search(r"<script>\s*(\(function\(global,factory\).*?)</script>", page, re.S).group(1)
print("view.html: %d bytes; data %d, three.js %d, the rest (OrbitControls, view.js, view.css) %d"
      % (len(page), len(data), len(three), len(page) - len(data) - len(three)))
PY
# The flags of tests/apps/view_browser_test.py (docs/view.md explains them).
shot() {  # shot PAGE TIME PNG
  local profile
  profile=$(mktemp -d)
  chromium --headless --no-sandbox --disable-gpu --use-angle=swiftshader --enable-unsafe-swiftshader \
    --disable-background-networking --disable-component-update --disable-sync --no-first-run \
    --disable-quic --disable-extensions --hide-scrollbars --user-data-dir="${profile}" \
    --window-size=1280,800 --virtual-time-budget=10000 --screenshot="$(pwd)/$3" \
    "file://$1#t=$2" 2>/dev/null
  rm -rf "${profile}"
  echo "wrote $3"
}
shot "${page}" 4 docs/img/view.png
# Table III: the task's box as a wireframe and the push as an arrow.
"${hitask}" run scenarios/table3_cup_holding.yaml --out out/table3_cup_holding >/dev/null 2>&1
shot "$(pwd)/out/table3_cup_holding/view.html" 3 docs/img/view_table3.png
