#!/usr/bin/env bash
# Everything CI checks, from a fresh Debian 12 machine: installs the packages, builds Release with
# -Werror and runs the tests, then builds and runs the tests under ASan + UBSan and with
# EIGEN_RUNTIME_NO_MALLOC, then the minimal build without optional backends, and finally builds
# the example consumer against the installed package.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh

jobs=$(nproc)
run_suite() {
  local preset=$1
  shift
  echo "=== ${preset} ==="
  cmake --preset "${preset}" "$@" >/dev/null
  cmake --build --preset "${preset}" -j "${jobs}"
  ctest --preset "${preset}" -j "${jobs}"
}

run_suite ci
# Third-party leaks only (see the file); hitask's own code is never suppressed.
LSAN_OPTIONS="suppressions=$(pwd)/tests/sanitizer/lsan.supp:print_suppressions=0" run_suite sanitize
run_suite eigen-no-malloc
run_suite minimal
# Install the ci tree (already built) and build the consumer example against it.
HITASK_BUILD_DIR="$(pwd)/build/ci" bash scripts/check-install.sh
