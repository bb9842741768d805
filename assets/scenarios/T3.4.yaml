name: T3.4
description: "Dense octagonal foam cylinder, twist and bend at the same time"
seed: 34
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
        - {translate: [0.02, 0, 0.02], rotate: [-0.5, -0.4, 0]}
        - {translate: [-0.02, 0, 0.02], rotate: [0.5, 0.4, 0]}
initial_path:
  segments:
    - duration: 3.0
      grippers:
        - {translate: [-0.02, 0.02, -0.02], rotate: [0.8, 0.5, 0.2]}
        - {translate: [0.02, -0.02, -0.02], rotate: [-0.8, -0.5, 0.2]}
servo: {action_mask: full, gain: 1.0}
camera: {eye: [0, -0.25, 0.95], target: [0, 0, 0.25], up: [0, 1, 0]}
stop: {duration: 25, threshold: 0.005}
