#!/usr/bin/env bash
# The main job, from a fresh Debian 12 machine: installs the packages, builds Release and runs
# the LBR IV point-to-point experiment (paper Table II) on the default solver, writing its plots.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake --preset release >/dev/null
cmake --build --preset release -j "$(nproc)"
./build/release/apps/hitask demo "$@"
