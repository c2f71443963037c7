# Two arms carry a bar: dual_lbr4 holds a 0.6 m bar between its tools and moves it. The coupling
# task `relative_position` is not built in: examples/dual_arm_carry/relative_position_task.hpp
# defines it with the public task API and registers it, and its program runs this file
# (docs/experiments.md, "Two arms carry a bar"; `hitask run` alone does not know the type).
robot:
  name: dual_lbr4
  tip: left_tool
control_rate: 500
stiffness: 300
rho: 0.01

limits:
  position_deg: 120
  velocity_deg: 20
  acceleration_deg: 1000
  torque: 15

tasks:
  - type: relative_position  # 1: the bar: right tool 0.6 m from the left one along -y
    name: bar
    from: left_tool
    to: right_tool
    target: [0.0, -0.6, 0.0]
    gain: 5
  - level:                   # 2: both tools keep their orientation at start
      - {type: cartesian_pose, name: left_orientation, frame: left_tool, axes: [rx, ry, rz],
         target: 0, gain: 3}
      - {type: cartesian_pose, name: right_orientation, frame: right_tool, axes: [rx, ry, rz],
         target: 0, gain: 3}
  - type: cartesian_pose     # 3: carry: the left end of the bar to (0.55, -0.2, 0.45) m
    name: carry
    frame: left_tool
    axes: [x, y, z]
    target: [0.55, -0.2, 0.45]
    gain: 2
  - type: joint_position     # 4: both arms' joints towards 0
    name: posture
    target: 0
    gain: 0.3

simulation:
  duration: 6
  # Tools at (0.67, -0.2, 0.30) and (0.67, -0.8, 0.30) m: the bar is 0.6 m long.
  start_pose_deg: [-16.6, -58.0, 0, 54.0, 0, -68.0, 0, 16.6, -58.0, 0, 54.0, 0, -68.0, 0]
