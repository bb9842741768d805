name: CL1
description: "Soft mass-spring cloth (A4) held at two corners: gravity matters, the paper's method ignores it"
seed: 61
object: {kind: cloth, position: [0, 0, 0.25], surface_facing: all}
lattice: {nodes: [8, 8, 3]}
grippers:
  - {name: left,  grasp: [-0.14, 0.10, 0], radius: 0.02}
  - {name: right, grasp: [0.14, 0.10, 0],  radius: 0.02}
desired_path:
  from: rest
  segments:
    - duration: 3.0
      grippers:
        - {translate: [0.04, 0, 0.02], rotate: [0, 0, 0.3]}
        - {translate: [-0.04, 0, 0.02], rotate: [0, 0, -0.3]}
initial_path:
  segments:
    - duration: 3.0
      grippers:
        - {translate: [-0.03, 0.02, -0.02]}
        - {translate: [0.03, -0.02, 0.0]}
servo: {action_mask: translation, gain: 1.0}
camera: {eye: [0, -0.25, 0.95], target: [0, 0, 0.2], up: [0, 1, 0]}
stop: {duration: 25, threshold: 0.005}  # one rule: 5 mm true shape RMSE held 1 s (docs: results/README.md)
