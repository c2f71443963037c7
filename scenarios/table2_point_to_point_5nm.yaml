# Constrained point-to-point motion: the paper's Table II (Lutscher & Cheng), second run with the
# torque limit lowered to |tau| <= 5 Nm and nothing else changed. In a dynamic simulation the
# torque shaping becomes the bottleneck and the motion is slower (docs/experiments.md).
# Field reference: docs/task-stack.md.
robot: lbr4
control_rate: 500          # Hz (T = 2 ms)
stiffness: 200             # Nm/rad: K = 200 I
rho: 0.01                  # regularization of |qd_v|^2
freezing: shifted_band     # the paper's frozen rows
backend: active_set

limits:                    # the hard top level (all joints)
  position_deg: 120        # |q_v| <= 120 deg
  velocity_deg: 20         # |qd_v| <= 20 deg/s
  acceleration_deg: 1000   # |qdd_v| <= 1000 deg/s^2
  torque: 5                # |K (q_v - q)| <= 5 Nm

tasks:                     # priority order, highest first
  - type: wrench           # 1: force along base x in [5, 10] N
    name: contact_force
    axes: [x]
    min: 5                 # N
    max: 10                # N
    gain: 100              # 1/s
  - type: cartesian_pose   # 2: keep the orientation at start
    name: orientation
    axes: [rx, ry, rz]
    reference_orientation: initial
    target: 0              # rad (rotation vector of R R_ref^T)
    gain: 3
  - type: cartesian_pose   # 3: tool point to p_d
    name: position
    axes: [x, y, z]
    target: [0.8, 0.0, 0.3]  # m, base axes
    gain: 3
  - type: joint_position   # 4: joints away from their limits (towards 0)
    name: joint_centre
    target: 0              # rad
    gain: 0.3

simulation:                # as table2_point_to_point.yaml
  duration: 12             # s
  start_pose_deg: [45, -50, 0, 60, 0, -70, 0]
  planes:
    - point: [0.70, 0, 0]  # m
      normal: [-1, 0, 0]
      stiffness: 5000      # N/m
      damping: 100         # Ns/m
