name: S3
description: "S2 with intermediate targets recorded along the initial path (succeeds)"
seed: 43
object: {kind: paper, size: [0.297, 0.21, 0.002], position: [0, 0, 0.25], surface_facing: up}
lattice: {nodes: [8, 8, 3]}
grippers:
  - {name: left,  grasp: [-0.14, 0, 0], radius: 0.02}
  - {name: right, grasp: [0.14, 0, 0],  radius: 0.02}
# Desired: curved up.
desired_path:
  from: rest
  segments:
    - duration: 3.0
      grippers:
        - {translate: [0.05, 0, 0], rotate: [0, -0.6, 0]}
        - {translate: [-0.05, 0, 0], rotate: [0, 0.6, 0]}
# Initial: curved down.
initial_path:
  segments:
    - duration: 4.0
      grippers:
        - {rotate: [0, 1.2, 0]}
        - {rotate: [0, -1.2, 0]}
servo: {action_mask: full, gain: 1.0}
camera: {eye: [0, -0.25, 0.95], target: [0, 0, 0.25], up: [0, 1, 0]}
stop: {duration: 25, threshold: 0.005}
# Intermediate targets: the shapes at 1.5 s (near flat) and 3.0 s along the initial path,
# servoed in reverse order before s*.
planner: {mode: targets, targets: [1.5, 3.0], switch_threshold: 0.015}
