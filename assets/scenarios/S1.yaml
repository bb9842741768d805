name: S1
description: "Thick A4 paper through its singular (flat) shape: curved up -> curved down (gravity helps; succeeds)"
seed: 41
object: {kind: paper, size: [0.297, 0.21, 0.002], position: [0, 0, 0.25], surface_facing: up}
lattice: {nodes: [8, 8, 3]}
grippers:
  - {name: left,  grasp: [-0.14, 0, 0], radius: 0.02}
  - {name: right, grasp: [0.14, 0, 0],  radius: 0.02}
# Desired: curved down (ends tilted so the middle hangs below them).
desired_path:
  from: rest
  segments:
    - duration: 3.0
      grippers:
        - {translate: [0.05, 0, 0], rotate: [0, 0.6, 0]}
        - {translate: [-0.05, 0, 0], rotate: [0, -0.6, 0]}
# Initial: curved up (ends tilted the other way).
initial_path:
  segments:
    - duration: 4.0
      grippers:
        - {rotate: [0, -1.2, 0]}
        - {rotate: [0, 1.2, 0]}
servo: {action_mask: full, gain: 1.0}
camera: {eye: [0, -0.25, 0.95], target: [0, 0, 0.25], up: [0, 1, 0]}
stop: {duration: 25, threshold: 0.005}
