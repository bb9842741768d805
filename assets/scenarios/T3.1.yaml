name: T3.1
description: "Shoe sole held at toe and heel, large bending deformation, full servoing"
seed: 31
object: {kind: shoe_sole, position: [0, 0, 0.25], surface_facing: all}
lattice: {nodes: [8, 4, 4]}
grippers:
  - {name: heel, grasp: [-0.12, 0, 0], radius: 0.025}
  - {name: toe,  grasp: [0.12, 0, 0],  radius: 0.025}
desired_path:
  from: rest
  segments:
    - duration: 3.0
      grippers:
        - {translate: [0.03, 0, 0.03], rotate: [0.2, -0.6, 0]}
        - {translate: [-0.03, 0, 0.03], rotate: [-0.2, 0.6, 0]}
initial_path:
  segments:
    - duration: 3.0
      grippers:
        - {translate: [-0.02, 0.03, -0.03], rotate: [-0.3, 0.8, 0.2]}
        - {translate: [0.02, -0.02, -0.03], rotate: [0.3, -0.8, 0.2]}
servo: {action_mask: full, gain: 1.0}
camera: {eye: [0, -0.25, 0.95], target: [0, 0, 0.25], up: [0, 1, 0]}
stop: {duration: 25, threshold: 0.005}
