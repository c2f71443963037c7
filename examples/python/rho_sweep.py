#!/usr/bin/env python3
# Copyright (c) hitask contributors. BSD-3-Clause.
"""Sweeps rho over the Table II scenario and plots the contact force and the position error.

Writes rho_sweep.png (matplotlib, Agg backend: no display needed). 4 s of simulation per value.
Run from the repository root:  PYTHONPATH=build/release/python python3 examples/python/rho_sweep.py
"""
import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

import hitask

SCENARIO = "scenarios/table2_point_to_point.yaml"
GOAL = np.array([0.8, 0.0, 0.3])  # m, the file's position target (inside the wall)

fig, (force, error) = plt.subplots(2, 1, sharex=True, figsize=(7, 6))
for rho in [0.001, 0.01, 0.1, 1.0]:
    run = hitask.run_scenario(SCENARIO, duration=4.0, rho=rho)
    t = run["t"]
    p = np.stack([run["p_" + a] for a in "xyz"], axis=1)
    force.plot(t, run["h_fx"], label=f"rho = {rho:g}")
    error.plot(t, np.linalg.norm(p[:, 1:] - GOAL[1:], axis=1), label=f"rho = {rho:g}")
    print(f"rho = {rho:g}: final h_fx = {run['h_fx'][-1]:.2f} N, failed cycles {run.failed_cycles}")
force.axhspan(5.0, 10.0, color="0.9", label="force band")
force.set_ylabel("contact force h_x [N]")
force.legend()
error.set_ylabel("|(y, z) - goal| [m]")
error.set_xlabel("t [s]")
fig.tight_layout()
fig.savefig("rho_sweep.png", dpi=100)
print("wrote rho_sweep.png")
