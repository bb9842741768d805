name: T2.3
description: "A4 paper, one quarter servoed, translation-only action"
seed: 23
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
        - {translate: [0.05, 0.02, 0.03]}
        - {translate: [-0.04, -0.02, -0.01]}
initial_path:
  segments:
    - duration: 3.0
      grippers:
        - {translate: [-0.03, -0.03, -0.03]}
        - {translate: [0.03, 0.03, 0.02]}
servo:
  region: {kind: quarter, axis: 0}
  action_mask: translation
  gain: 0.6
camera: {eye: [0, -0.25, 0.95], target: [0, 0, 0.25], up: [0, 1, 0]}
stop: {duration: 25, threshold: 0.005}
