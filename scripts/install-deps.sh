#!/usr/bin/env bash
# Installs every Debian 12 package hitask needs to build, test, benchmark and plot.
# Idempotent: does nothing when all of them are present. Run as root.
# Installed with --no-install-recommends, so everything used is listed here by name (see the
# table in README.md, "Building by hand"); scripts/check-fresh-debian.sh proves the list on a
# pristine Debian 12 root.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev
  coinor-libipopt-dev
  # Ipopt's pkg-config link line names -llapack -lblas -lgfortran; the runtime libraries come
  # with Ipopt, the .so development links only with these.
  liblapack-dev libblas-dev libgfortran-12-dev
  libnlopt-dev      # the NLopt CMake config (NLopt::nlopt)
  libnlopt-cxx-dev  # nlopt.hpp
  libsuitesparse-dev  # LDL and AMD of the sparse_ldl_ip backend (never its CHOLMOD)
  liborocos-kdl-dev liburdfdom-dev
  libconsole-bridge-dev  # named in robots/' pkg_check_modules next to urdfdom
  libyaml-cpp-dev nlohmann-json3-dev libcli11-dev
  libgtest-dev libbenchmark-dev
  gnuplot-nox
  fonts-dejavu-core  # the "Sans" font of the pngcairo plots (otherwise only an alternative)
  jq                 # scripts/latency-report.sh reads the benchmark JSON
  # The Python module (pybind11, the interpreter's headers), its tests and examples.
  pybind11-dev python3-dev python3-numpy python3-pytest python3-matplotlib
  libjs-three  # three.js, inlined into the view.html of `hitask run` (HITASK_WITH_VIEW)
  chromium     # the view.html test in a headless browser, docs/img/view.png (docs/view.md)
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]} == 0)); then
  exit 0
fi
echo "installing: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends "${missing[@]}"
