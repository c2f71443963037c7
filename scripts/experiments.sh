#!/usr/bin/env bash
# Runs every scenario of the paper on the default solver and copies the plots into docs/img/
# for docs/experiments.md. Usage: bash scripts/experiments.sh
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)" --target hitask
mkdir -p docs/img out  # out/ before tee opens its summary file
for name in table2_point_to_point table2_point_to_point_5nm fig4_joint_limit table3_cup_holding \
  fig5_rho0 fig5_rho0_no_x; do
  echo "=== ${name} ==="
  ./build/release/apps/hitask run "scenarios/${name}.yaml" --out "out/${name}" | tee "out/${name}.summary.txt"
  cp "out/${name}/fig4.png" "docs/img/${name}.png"
  cp "out/${name}/positions.png" "docs/img/${name}_positions.png"
done
