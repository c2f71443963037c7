# Two arms in one controller: dual_lbr4 runs the paper's Table II on its left arm and Table III on
# its right arm, their levels alternating in one cascade (left 1, right 1, left 2, ...). The arms
# share no joint, no task row and no contact, so each level's QP separates into the two arms'
# and the left arm moves as in scenarios/table2_point_to_point.yaml (docs/experiments.md,
# "Two arms"). The tool frame is the left tool, so the run's tool columns are the left arm's.
robot:
  name: dual_lbr4
  tip: left_tool
control_rate: 500          # Hz (T = 2 ms)
stiffness: 200             # Nm/rad: K = 200 I
rho: 0.01
freezing: shifted_band
backend: active_set

limits:                    # both tables' limits, on all 14 joints
  position_deg: 120
  velocity_deg: 20
  acceleration_deg: 1000
  torque: 15

tasks:
  - type: wrench           # left 1: contact force along base x in [5, 10] N
    name: left_contact_force
    frame: left_tool
    axes: [x]
    min: 5
    max: 10
    gain: 100
  - type: cartesian_pose   # right 1: keep the cup level
    name: right_orientation
    frame: right_tool
    axes: [rx, ry, rz]
    reference_orientation: initial
    target: 0
    gain: 3
  - type: cartesian_pose   # left 2: keep the orientation at start
    name: left_orientation
    frame: left_tool
    axes: [rx, ry, rz]
    reference_orientation: initial
    target: 0
    gain: 3
  - type: cartesian_pose   # right 2: the cup inside Table III's box, moved with the right mount
    name: right_position_box
    frame: right_tool
    axes: [x, y, z]
    min: [0.2, -0.8, 0.4]
    max: [0.5, -0.5, 0.7]
    gain: 3
  - type: cartesian_pose   # left 3: tool point to p_d, inside the wall
    name: left_position
    frame: left_tool
    axes: [x, y, z]
    target: [0.8, 0.0, 0.3]
    gain: 3
  - type: joint_torque     # right 3: yield on the right arm's joints
    name: right_zero_torque
    joints: [right_A1, right_A2, right_E1, right_A3, right_A4, right_A5, right_A6]
    target: 0
    gain: 100
  - type: joint_position   # left 4: the left arm's joints towards 0
    name: left_joint_centre
    joints: [left_A1, left_A2, left_E1, left_A3, left_A4, left_A5, left_A6]
    target: 0
    gain: 0.3

simulation:
  duration: 12             # s
  start_pose_deg: [45, -50, 0, 60, 0, -70, 0, 45, -10, 0, 90, 0, -80, 0]
  planes:                  # Table II's wall, met by the left tool
    - point: [0.70, 0, 0]
      normal: [-1, 0, 0]
      stiffness: 5000
      damping: 100
      frame: left_tool
  pushes:                  # Table III's person, pushing the right tool
    - start: 1.0
      duration: 4.0
      ramp: 0.3
      force: [25, 0, 0]
      frame: right_tool
    - start: 6.0
      duration: 3.0
      ramp: 0.3
      force: [0, 0, -15]
      frame: right_tool
