name: T3.3
description: "Dense octagonal foam cylinder, pure twist"
seed: 33
object: {kind: foam_cylinder, position: [0, 0, 0.25], surface_facing: all}
lattice: {nodes: [8, 4, 4]}
grippers:
  - {name: left,  grasp: [-0.14, 0, 0], radius: 0.03}
  - {name: right, grasp: [0.14, 0, 0],  radius: 0.03}
desired_path:
  from: rest
  segments:
    - duration: 3.0
      grippers:
        - {rotate: [-0.6, 0, 0]}
        - {rotate: [0.6, 0, 0]}
initial_path:
  segments:
    - duration: 3.0
      grippers:
        - {rotate: [0.9, 0, 0]}
        - {rotate: [-0.9, 0, 0]}
servo: {action_mask: full, gain: 1.0}
camera: {eye: [0, -0.25, 0.95], target: [0, 0, 0.25], up: [0, 1, 0]}
stop: {duration: 25, threshold: 0.005}  # one rule: 5 mm true shape RMSE held 1 s (docs: results/README.md)
