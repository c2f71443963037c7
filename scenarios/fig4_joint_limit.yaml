# Variant of the paper's Table II constrained point-to-point motion (Lutscher & Cheng, Fig. 4):
# same robot, limits, rho and task stack as table2_point_to_point.yaml; only the start pose and
# the wall position differ. From this start (tool at (0.44, 0.54, 0.49) m, wrist bent) the
# forearm roll (joint 5, KUKA A4) is driven to its -120 deg limit at t = 3.4 s and stays there;
# the force, orientation and y/z position tasks are completed with the remaining six joints.
# The goal (0.8, 0, 0.3) m lies inside the obstacle (wall at x = 0.61 m), so x stops at the wall.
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
  torque: 15               # |K (q_v - q)| <= 15 Nm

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

simulation:                # the run of `hitask run` (reference: docs/task-stack.md, simulation)
  duration: 12             # s
  start_pose_deg: [70, -53, -32, 49, -56, -79, 1]   # tool at (0.44, 0.54, 0.49) m, wrist bent
  planes:                  # the obstacle: a wall normal to x, met before x = 0.8
    - point: [0.61, 0, 0]  # m
      normal: [-1, 0, 0]   # points out of the wall, towards the robot
      stiffness: 5000      # N/m
      damping: 100         # Ns/m
