# Cup holding: the paper's Table III (Lutscher & Cheng). A person pushes the tool: the arm yields
# (joint torques driven to zero) but keeps the cup level and the tool inside a box.
# Field reference: docs/task-stack.md.
robot: lbr4
control_rate: 500          # Hz (T = 2 ms)
stiffness: 200             # Nm/rad: K = 200 I
rho: 0.01
freezing: shifted_band
backend: active_set

limits:
  position_deg: 120        # |q_v| <= 120 deg
  velocity_deg: 20         # |qd_v| <= 20 deg/s
  acceleration_deg: 1000   # |qdd_v| <= 1000 deg/s^2
  torque: 15               # |K (q_v - q)| <= 15 Nm

tasks:
  - type: cartesian_pose   # 1: keep the orientation at start (the cup stays level)
    name: orientation
    axes: [rx, ry, rz]
    reference_orientation: initial
    target: 0              # rad
    gain: 3                # 1/s
  - type: cartesian_pose   # 2: tool point inside the box, m, base axes
    name: position_box
    axes: [x, y, z]
    min: [0.2, 0.2, 0.4]
    max: [0.5, 0.5, 0.7]
    gain: 3
  - type: joint_torque     # 3: yield: static joint torques to zero
    name: zero_torque
    target: 0              # Nm
    gain: 100

simulation:                # the run of `hitask run` (reference: docs/task-stack.md, simulation)
  duration: 10             # s
  start_pose_deg: [45, -10, 0, 90, 0, -80, 0]   # tool at (0.32, 0.32, 0.56) m, inside the box
  pushes:                  # a person pushes the tool (N, base axes), ramped over `ramp` s
    - start: 1.0           # s: push towards +x, beyond the box face x = 0.5
      duration: 4.0
      ramp: 0.3
      force: [25, 0, 0]
    - start: 6.0           # s: push down, beyond the box floor z = 0.4
      duration: 3.0
      ramp: 0.3
      force: [0, 0, -15]
