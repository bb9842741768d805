name: T2.6
description: "Convoluted foam, two small separated regions (half of sections 2 and 4 of 5), desired = undeformed"
seed: 26
object: {kind: convoluted_foam, position: [0, 0, 0.25], surface_facing: up}
lattice: {nodes: [8, 8, 3]}
grippers:
  - {name: left,  grasp: [-0.14, 0, 0], radius: 0.025}
  - {name: right, grasp: [0.14, 0, 0],  radius: 0.025}
# The desired shape is the object as grasped at rest (no desired motion, as in the paper).
desired_path: {from: rest, segments: []}
initial_path:
  segments:
    - duration: 3.0
      grippers:
        - {translate: [0.05, 0.02, 0.03]}
        - {translate: [-0.04, -0.03, 0.01]}
servo:
  region: {kind: sections, axis: 0, of: 5, sections: [2, 4], half_axis: 1, half_side: 1}
  action_mask: translation
  gain: 0.6
camera: {eye: [0, -0.25, 0.95], target: [0, 0, 0.25], up: [0, 1, 0]}
stop: {duration: 25, threshold: 0.005}
