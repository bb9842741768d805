name: T2.2
description: "A4 paper, partial servoing of two separated regions (sections 2 and 4 of 5)"
seed: 22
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
        - {translate: [0.05, 0, 0.03], rotate: [0, -0.5, 0.2]}
        - {translate: [-0.05, 0, 0.0], rotate: [0, 0.4, 0.2]}
initial_path:
  segments:
    - duration: 3.0
      grippers:
        - {translate: [-0.03, 0.03, -0.03], rotate: [0.3, 0.4, -0.2]}
        - {translate: [0.02, -0.03, 0.02], rotate: [-0.3, -0.3, -0.2]}
servo:
  region: {kind: sections, axis: 0, of: 5, sections: [2, 4]}
  action_mask: full
  gain: 0.6
camera: {eye: [0, -0.25, 0.95], target: [0, 0, 0.25], up: [0, 1, 0]}
stop: {duration: 25, threshold: 0.005}
