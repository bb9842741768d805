name: S2
description: "Thick A4 paper, compressed into an arch: curved down -> curved up against gravity, no plan (the paper's singular passage)"
# Paper §VII-E: the flat sheet is a singular shape; going from curved down to curved up against
# gravity its controller cannot pass it without intermediate targets (S3). Here the grippers'
# rotation about y goes from +0.6 rad (initial) through 0 (edges level: the flat passage) to
# -0.6 rad (desired). Measured (docs/singular-shapes.md): sigma_min of the exact J_sp stays within
# 0.057-0.064 along the whole passage (0.061 at the start), with and without gravity, so the
# passage is not singular for this sheet, and the exact Jacobian passes it and converges. The
# paper's Jacobian stops short of the flat passage (edges still at +0.25 rad, true RMSE ~6 mm)
# where its command, judged by the exact Jacobian, no longer reduces the error: its failure is
# its Jacobian's error, not the singularity, and near the threshold it is seed dependent.
# Gate (assets/suites/*.yaml): the singular passage itself, S2 with `exact` must converge;
# S2 with `paper` is recorded.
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
