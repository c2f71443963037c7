#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: installs the packages, builds Release and runs
# the LBR IV constrained point-to-point experiment (paper Table II, 15 Nm) on the default solver.
# Writes out/table2_point_to_point/{run.csv,fig4.png,positions.png,view.html}. Extra arguments go to
# `hitask run` (e.g. --solver ipopt, --duration 5).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
./build/release/apps/hitask run scenarios/table2_point_to_point.yaml \
  --out out/table2_point_to_point "$@"
