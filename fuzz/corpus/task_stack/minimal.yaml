robot: lbr4
stiffness: [200, 200, 200, 200, 200, 200, 200]
limits:
  velocity: 0.3
tasks:
  - type: joint_position
    target: 0
    gain: 1
