robot: lbr4
stiffness: 200
tasks:
  - type: cartesian_pose
    name: height
    axes: [z]
    min: 0.3
    gain: 3
  - level:
      - type: cartesian_pose
        name: reach
        axes: [x, y]
        target: [0.5, 0.2]
        gain: 3
      - type: joint_position
        name: wrist
        joints: [7]
        target: 0
        gain: 1
  - type: joint_position
    name: posture
    target: 0
    gain: 0.3
