name: T2.4
description: "Thicker A4 paper, middle two quarters servoed, grasp points moved between desired and initial"
seed: 24
object:
  kind: paper
  size: [0.297, 0.21, 0.002]  # the paper's "slightly thicker A4" so far corners do not flop
  position: [0, 0, 0.25]
  surface_facing: up
lattice: {nodes: [8, 8, 3]}
# Desired: both grippers near the middle. Initial: fresh sheet, grippers in opposite corners.
grippers:
  - {name: left,  grasp: [-0.06, 0, 0], regrasp: [-0.13, -0.085, 0], radius: 0.02}
  - {name: right, grasp: [0.06, 0, 0],  regrasp: [0.13, 0.085, 0],  radius: 0.02}
desired_path:
  from: rest
  segments:
    - duration: 3.0
      grippers:
        - {translate: [0.01, 0, 0.02], rotate: [0, -0.4, 0]}
        - {translate: [-0.01, 0, 0.02], rotate: [0, 0.4, 0]}
initial_path:
  from: rest
  segments:
    - duration: 3.0
      grippers:
        - {translate: [0.03, 0.01, 0.02], rotate: [0.3, -0.3, 0]}
        - {translate: [-0.03, -0.01, 0.0], rotate: [-0.3, 0.3, 0]}
servo:
  region: {kind: sections, axis: 0, of: 4, sections: [2, 3]}
  action_mask: full
  gain: 0.6
camera: {eye: [0, -0.25, 0.95], target: [0, 0, 0.25], up: [0, 1, 0]}
stop: {duration: 25, threshold: 0.005}
