#!/usr/bin/env python3
# Copyright (c) hitask contributors. BSD-3-Clause.
"""A task stack built in Python on the LBR IV, driven for 300 cycles (0.6 s at 500 Hz).

Priorities: tool position to a goal, orientation kept, joints drawn towards zero. The set point
is integrated from qd_v; the physical arm is assumed to follow it (q = q_v), so this shows the
resolver alone. `hitask.run_scenario` runs the full simulation instead.
Run from the repository root:  PYTHONPATH=build/release/python python3 examples/python/lbr4_stack.py
"""
import numpy as np

import hitask

robot = hitask.load_robot("lbr4")
n = robot.dof
limits = robot.limits
limits.velocity_max = np.full(n, np.deg2rad(30.0))
limits.acceleration_max = np.full(n, np.deg2rad(1000.0))
robot.set_limits(limits)

position = hitask.CartesianPoseTask("position")
position.set_subspace(np.eye(6)[:3])  # x, y, z
position.set_target(np.array([0.55, 0.20, 0.40]))  # m
position.set_gain(3.0)  # 1/s
orientation = hitask.CartesianPoseTask("orientation")
orientation.set_subspace(np.eye(6)[3:])  # rx, ry, rz relative to the start orientation
orientation.set_target(np.zeros(3))
orientation.set_gain(3.0)
centre = hitask.JointPositionTask("centre", n)
centre.set_target(np.zeros(n))
centre.set_gain(0.3)

options = hitask.ResolverOptions()
options.rho = 0.01
resolver = hitask.Resolver(robot, 200.0 * np.eye(n), [position, orientation, centre],
                           "active_set", options)

q_v = np.deg2rad([45.0, -50.0, 0.0, 60.0, 0.0, -70.0, 0.0])
# Two buffers swapped every cycle: resolve_into writes qd_v in place, no new array per cycle.
qd_v, qd_v_prev = np.zeros(n), np.zeros(n)
for cycle in range(300):
    resolver.resolve_into(q_v, q_v, qd_v_prev, qd_v)
    q_v += options.period * qd_v
    qd_v, qd_v_prev = qd_v_prev, qd_v

report = resolver.report
p, _ = robot.forward_kinematics(q_v)
print(report.summary())
print("tool at", np.round(p, 4), "m; distance to goal %.4f m" % np.linalg.norm(p - [0.55, 0.2, 0.4]))
