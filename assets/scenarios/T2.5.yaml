name: T2.5
description: "Convoluted foam sheet, full servoing, translation-only action, large deformation"
seed: 25
object: {kind: convoluted_foam, position: [0, 0, 0.25], surface_facing: up}
lattice: {nodes: [8, 8, 3]}
grippers:
  - {name: left,  grasp: [-0.14, 0, 0], radius: 0.025}
  - {name: right, grasp: [0.14, 0, 0],  radius: 0.025}
desired_path:
  from: rest
  segments:
    - duration: 3.0
      grippers:
        - {translate: [0.06, 0.03, 0.04]}
        - {translate: [-0.05, -0.02, 0.02]}
initial_path:
  segments:
    - duration: 3.0
      grippers:
        - {translate: [-0.04, -0.05, -0.03]}
        - {translate: [0.04, 0.04, -0.02]}
servo: {action_mask: translation, gain: 1.0}
camera: {eye: [0, -0.25, 0.95], target: [0, 0, 0.25], up: [0, 1, 0]}
stop: {duration: 25, threshold: 0.005}
