#!/usr/bin/env bash
# Proves that hitask embeds: builds the project (Release) if needed, installs it into a temporary
# prefix, builds examples/embedded_loop against the installed package with
# find_package(hitask CONFIG REQUIRED) and runs it; imports the installed Python module if built.
#   HITASK_BUILD_DIR  build tree to install from (default build/install-check; configured and
#                     built here if it has no build.ninja/Makefile yet)
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
build=${HITASK_BUILD_DIR:-${root}/build/install-check}
jobs=${HITASK_JOBS:-$(nproc)}

if [[ ! -f "${build}/CMakeCache.txt" ]]; then
  cmake -S "${root}" -B "${build}" -G Ninja -DCMAKE_BUILD_TYPE=Release \
    -DHITASK_BUILD_TESTS=OFF -DHITASK_BUILD_BENCHMARKS=OFF -DHITASK_BUILD_APPS=OFF >/dev/null
fi
# A fresh tree holds only the libraries; a given one is usually built already (a no-op).
cmake --build "${build}" -j "${jobs}"

work=$(mktemp -d)
trap 'rm -rf "${work}"' EXIT
prefix="${work}/prefix"
cmake --install "${build}" --prefix "${prefix}" >/dev/null
echo "installed into ${prefix}:"
(cd "${prefix}" && find . -name 'hitaskConfig.cmake' -o -name 'libhitask_*' | sort)

# The Python module, if this build has one, loads from the prefix through its RPATH.
module=$(find "${prefix}" -name 'hitask.cpython-*.so' | head -n 1)
if [[ -n "${module}" ]]; then
  python=$(sed -n 's/^Python3_EXECUTABLE:FILEPATH=//p' "${build}/CMakeCache.txt")
  PYTHONPATH=$(dirname "${module}") "${python:-python3}" -c \
    'import hitask; print("python module", hitask.__version__, "loads from", hitask.__file__)'
fi

cmake -S "${root}/examples/embedded_loop" -B "${work}/example" -G Ninja \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="${prefix}" >/dev/null
cmake --build "${work}/example" -j "${jobs}"
"${work}/example/embedded_loop"
echo "check-install: OK"
