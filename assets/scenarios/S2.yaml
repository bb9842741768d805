name: S2
description: "Thick A4 paper: curved down -> curved up against gravity, no plan (the paper Jacobian fails, as in the paper)"
# Paper §VII-E: the flat sheet is a singular shape; going down -> up against gravity the paper's
# controller cannot pass it. Here the `paper` Jacobian stalls short of s* (seed 1, ci settings:
# true RMSE 23.4 -> 6.1 mm, 74 %). Finding: the `exact` Jacobian does pass it on the Bullet sheet
# (converges; also with twice the bend and compression, translate 0.07 / rotate 0.9: 32.2 -> 2.1 mm,
# and with E 1e5 and 2e4), so the suites gate the expected failure on S2-paper only.
seed: 42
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
