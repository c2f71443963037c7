#!/usr/bin/env python3
# Copyright (c) hitask contributors. BSD-3-Clause.
"""Records the level QPs of 0.4 s (200 cycles) of the Table II scenario and replays them
through every backend compiled into this build: solve times, iterations and agreement with the
recording (Ipopt takes a while: about 10 ms per QP).

Run from the repository root:  PYTHONPATH=build/release/python python3 examples/python/compare_backends.py
"""
import os
import tempfile

import hitask

SCENARIO = "scenarios/table2_point_to_point.yaml"

with tempfile.TemporaryDirectory() as work:
    path = os.path.join(work, "qps.jsonl")
    hitask.run_scenario(SCENARIO, duration=0.4, record_qps=path)
    recording = hitask.read_qp_recording(path)

print(f"{len(recording)} QPs in {recording.cycles} cycles, largest {recording.max_dims}")
results = []
for name, available in hitask.backends():
    if not available:
        print(f"{name}: not compiled in")
        continue
    r = hitask.replay(recording, name, clock="thread_cpu")
    results.append(r)
    solved = r.status_counts[hitask.QpStatus.solved]
    print(f"{name:12s} median {r.qp_ns.median / 1e3:8.1f} us  p99 {r.qp_ns.p99 / 1e3:8.1f} us  "
          f"solved {solved}/{r.qps}  max |dx| {r.max_dx:.2e}")
print()
print(hitask.replay_summary(recording, results, clock="thread_cpu"))
