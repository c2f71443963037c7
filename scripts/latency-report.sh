#!/usr/bin/env bash
# The 500 Hz latency report of docs/benchmarks.md, regenerated in one command:
#   1. builds Release (hitask and hitask_bench_cycle) in $BUILD (default build/report);
#   2. records the QPs of a 20 s Table II run (10,000 cycles, active_set in the loop);
#   3. replays the recording with every compiled-in backend, timing each solve with $CLOCK
#      (default thread_cpu: CPU time of the replaying thread, so that a shared machine's
#      preemptions do not count; CLOCK=wall for the steady clock), all 10,000 cycles except for
#      ipopt, which replays the first $IPOPT_CYCLES (default 2000) cycles (about 10 ms per QP);
#      then every backend again with the wall clock (ipopt: the first $IPOPT_WALL_CYCLES, default
#      500, cycles) for the median ratios, where the cost of reading the thread CPU clock (about
#      1 us per solve on this machine) would distort the in-house solver's few microseconds;
#   4. runs the scaled-stack cycle benchmark (2/4/8 levels x 7/14/28 joints) to JSON;
#   5. prints the Markdown tables and draws docs/img/latency_cdf.png, docs/img/cost_joints.png
#      and docs/img/cost_levels.png with gnuplot.
# Needs: cmake, ninja, gnuplot, jq. Intermediate files go to $OUT (default out/latency-report).
# Example: IPOPT_CYCLES=10000 BUILD=build/replay scripts/latency-report.sh
# SKIP_RUN=1 only redraws the tables and PNGs from the files already in $OUT.
set -euo pipefail
cd "$(dirname "$0")/.."
BUILD=${BUILD:-build/report}
OUT=${OUT:-out/latency-report}
DURATION=${DURATION:-20}
IPOPT_CYCLES=${IPOPT_CYCLES:-2000}
IPOPT_WALL_CYCLES=${IPOPT_WALL_CYCLES:-500}
SKIP_RUN=${SKIP_RUN:-}
CLOCK=${CLOCK:-thread_cpu}
JOBS=${JOBS:-2}
mkdir -p "$OUT" docs/img

if [[ -z "$SKIP_RUN" ]]; then
  cmake -S . -B "$BUILD" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD" -j "$JOBS" --target hitask hitask_bench_cycle
fi
HITASK="$BUILD/apps/hitask"
mapfile -t SOLVERS < <("$HITASK" solvers | awk 'NR > 1 && $2 == "yes" { print $1 }')

if [[ -z "$SKIP_RUN" ]]; then

echo "== recording a ${DURATION} s Table II run"
"$HITASK" run scenarios/table2_point_to_point.yaml --duration "$DURATION" \
  --record-qps "$OUT/table2.jsonl" --out "$OUT/run" >"$OUT/run.txt"

echo "== replaying"
for s in "${SOLVERS[@]}"; do
  limit=()
  if [[ "$s" == ipopt ]]; then limit=(--max-cycles "$IPOPT_CYCLES"); fi
  echo "   $s ${limit[*]}"
  "$HITASK" replay "$OUT/table2.jsonl" --solver "$s" "${limit[@]}" --clock "$CLOCK" --json \
    --cycle-times "$OUT/cycles_$s.tsv" >"$OUT/replay_$s.json"
done
echo "== replaying with the wall clock"
for s in "${SOLVERS[@]}"; do
  limit=()
  if [[ "$s" == ipopt ]]; then limit=(--max-cycles "$IPOPT_WALL_CYCLES"); fi
  echo "   $s ${limit[*]}"
  "$HITASK" replay "$OUT/table2.jsonl" --solver "$s" "${limit[@]}" --clock wall --json \
    >"$OUT/replay_${s}_wall.json"
done

echo "== scaled-stack cycle benchmark"
"$BUILD/bench/hitask_bench_cycle" --benchmark_filter='BM_Cycle_Scaled' \
  --benchmark_format=json --benchmark_min_time=0.2 >"$OUT/cycle_bench.json"
fi  # SKIP_RUN

echo
echo "| backend | cycles | median (us) | p99 (us) | p99.9 (us) | max (us) | p99 / 2 ms | cycles > 2 ms | QP statuses |"
echo "|---|---|---|---|---|---|---|---|---|"
for s in "${SOLVERS[@]}"; do
  jq -r '.solvers[0] | "| \(.solver) | \(.cycles) | \(.cycle_ns.median/1000*10|round/10) | \(.cycle_ns.p99/1000*10|round/10) | \(.cycle_ns["p99.9"]/1000*10|round/10) | \(.cycle_ns.max/1000*10|round/10) | \(.budget_share_p99*1000|round/10) % | \(.cycles_over_budget) | \(.status|to_entries|map("\(.key) \(.value)")|join(", ")) |"' \
    "$OUT/replay_$s.json"
done
echo
echo "| backend | QPs | QP median (us) | QP p99 (us) | iterations median / max | compared | max abs dx | max abs df | max violation |"
echo "|---|---|---|---|---|---|---|---|---|"
for s in "${SOLVERS[@]}"; do
  jq -r '.solvers[0] | "| \(.solver) | \(.qps) | \(.qp_ns.median/1000*10|round/10) | \(.qp_ns.p99/1000*10|round/10) | \(.iterations.median) / \(.iterations.max) | \(.agreement.compared) | \(.agreement.max_dx) | \(.agreement.max_objective_gap) | \(.agreement.max_violation) |"' \
    "$OUT/replay_$s.json"
done
echo
echo "| backend (wall clock) | cycles | median per cycle (us) | median ratio to active_set | cycles > 2 ms (wall) |"
echo "|---|---|---|---|---|"
a=$(jq '.solvers[0].cycle_ns.median' "$OUT/replay_active_set_wall.json")
for s in "${SOLVERS[@]}"; do
  jq -r --argjson a "$a" '.solvers[0] | "| \(.solver) | \(.cycles) | \(.cycle_ns.median/1000*10|round/10) | \(.cycle_ns.median/$a*10|round/10) | \(.cycles_over_budget) |"' \
    "$OUT/replay_${s}_wall.json"
done

# Latency CDFs per backend (per cycle QP time, log x).
plot_args=()
for s in "${SOLVERS[@]}"; do
  tail -n +2 "$OUT/cycles_$s.tsv" | cut -f3 | sort -n |
    awk '{ v[NR] = $1 } END { for (i = 1; i <= NR; ++i) print v[i] / 1000, i / NR }' >"$OUT/cdf_$s.dat"
  plot_args+=("'$OUT/cdf_$s.dat' using 1:2 with lines lw 2 title '$s'")
done
joined=$(IFS=,; echo "${plot_args[*]}")
gnuplot <<EOF
set terminal pngcairo noenhanced size 900,560 font "sans,11"
set output 'docs/img/latency_cdf.png'
set title 'Table II, ${DURATION} s run: QP time per 2 ms cycle (all levels), replayed per backend (${CLOCK} clock)'
set logscale x
set xlabel 'QP time per cycle (us, log scale)'
set ylabel 'fraction of cycles'
set key bottom right
set grid
set arrow from 2000, graph 0 to 2000, graph 1 nohead dt 2 lc rgb 'red'
set label '2 ms budget' at 2000, graph 0.05 right offset -0.5,0 tc rgb 'red'
plot $joined
EOF

# Cost vs joints (4 levels) and vs levels (7 joints): Google Benchmark mean of the
# manual time per cycle.
for s in "${SOLVERS[@]}"; do
  jq -r --arg s "$s" '.benchmarks[] | select(.label == $s and .levels == 4) | "\(.joints) \(.real_time)"' \
    "$OUT/cycle_bench.json" | sort -n >"$OUT/joints_$s.dat"
  jq -r --arg s "$s" '.benchmarks[] | select(.label == $s and .joints == 7) | "\(.levels) \(.real_time)"' \
    "$OUT/cycle_bench.json" | sort -n >"$OUT/levels_$s.dat"
done
for what in joints levels; do
  plot_args=()
  for s in "${SOLVERS[@]}"; do
    plot_args+=("'$OUT/${what}_$s.dat' using 1:2 with linespoints lw 2 pt 7 title '$s'")
  done
  joined=$(IFS=,; echo "${plot_args[*]}")
  if [[ $what == joints ]]; then
    title='Full cycle (resolve) vs joints, 4 levels'; xlabel='joints'; xtics='(7, 14, 28)'; xrange='[5:40]'
  else
    title='Full cycle (resolve) vs levels, 7 joints'; xlabel='priority levels'; xtics='(2, 4, 8)'; xrange='[1.6:11]'
  fi
  gnuplot <<EOF
set terminal pngcairo noenhanced size 800,520 font "sans,11"
set output 'docs/img/cost_$what.png'
set title '$title'
set logscale xy
set xtics $xtics
set xrange $xrange
set xlabel '$xlabel'
set ylabel 'thread CPU time per cycle (us, log scale)'
set key top left
set grid
set arrow from graph 0, first 2000 to graph 1, first 2000 nohead dt 2 lc rgb 'red'
set label '2 ms' at graph 0.98, first 2300 right tc rgb 'red'
plot $joined
EOF
done
echo
echo "wrote docs/img/latency_cdf.png, docs/img/cost_joints.png, docs/img/cost_levels.png"
