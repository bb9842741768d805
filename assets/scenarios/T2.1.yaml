name: T2.1
description: "A4 paper sheet held at its short edges, large deformation, full servoing"
seed: 21
object: {kind: paper, position: [0, 0, 0.25], surface_facing: up}
lattice: {nodes: [8, 8, 3]}
grippers:
  - {name: left,  grasp: [-0.14, 0, 0], radius: 0.02}
  - {name: right, grasp: [0.14, 0, 0],  radius: 0.02}
desired_path:
  from: rest
  segments:
    - duration: 3.0
      grippers:
        - {translate: [0.06, 0.02, 0.02], rotate: [0.3, -0.6, 0.2]}
        - {translate: [-0.06, -0.02, 0.02], rotate: [-0.3, 0.6, 0.2]}
initial_path:
  segments:
    - duration: 3.0
      grippers:
        - {translate: [-0.04, -0.03, -0.02], rotate: [-0.4, 0.5, -0.3]}
        - {translate: [0.03, 0.03, -0.03], rotate: [0.3, -0.4, -0.3]}
servo: {action_mask: full, gain: 1.0}
camera: {eye: [0, -0.25, 0.95], target: [0, 0, 0.25], up: [0, 1, 0]}
stop: {duration: 25, threshold: 0.005}
