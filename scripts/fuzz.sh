#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/) with clang, ASan and UBSan in build/fuzz and runs each
# for SECONDS (default 60) starting from its seed corpus in fuzz/corpus/<target>. New inputs go
# to build/fuzz/corpus/<target>; crashes to build/fuzz/artifacts/<target>/. A crash input
# becomes a regression test by copying it to tests/robustness/data/<target>/.
#   scripts/fuzz.sh [SECONDS] [TARGET...]     TARGET: qp_solver task_stack qp_replay
# Needs clang-14 and libclang-rt-14-dev (Debian 12).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
((${#targets[@]})) || targets=(qp_solver task_stack qp_replay)
build=build/fuzz
jobs=${HITASK_FUZZ_JOBS:-2}

cmake -S . -B "${build}" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_COMPILER="${CXX:-clang++-14}" -DBUILD_SHARED_LIBS=OFF \
  -DHITASK_BUILD_FUZZERS=ON -DHITASK_SANITIZE=ON \
  -DHITASK_BUILD_TESTS=OFF -DHITASK_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "${build}" -j "${jobs}" --target "${targets[@]/#/hitask_fuzz_}"

status=0
for t in "${targets[@]}"; do
  mkdir -p "${build}/corpus/${t}" "${build}/artifacts/${t}"
  echo "=== ${t}: ${seconds} s ==="
  # Inputs above 64 KiB are ignored by the targets. Fork mode keeps fuzzing after a finding
  # (every one is written to the artifacts directory) until the time is up.
  if ! "${build}/fuzz/hitask_fuzz_${t}" -max_total_time="${seconds}" -max_len=65536 \
      -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 -fork=1 -ignore_crashes=1 \
      -artifact_prefix="${build}/artifacts/${t}/" \
      "${build}/corpus/${t}" "fuzz/corpus/${t}"; then
    echo "!!! ${t}: crash or property violation, inputs in ${build}/artifacts/${t}/"
    status=1
  fi
done
exit "${status}"
