name: T3.2
description: "Shoe sole, severe rotation and flip about its long axis (the visible side changes)"
seed: 32
object: {kind: shoe_sole, position: [0, 0, 0.25], surface_facing: all}
lattice: {nodes: [8, 4, 4]}
grippers:
  - {name: heel, grasp: [-0.12, 0, 0], radius: 0.025}
  - {name: toe,  grasp: [0.12, 0, 0],  radius: 0.025}
# Both grippers turn about the common long axis: the sole rolls over (plus a slight bend).
desired_path:
  from: rest
  segments:
    - duration: 4.0
      grippers:
        - {translate: [0.02, 0, 0], rotate: [2.6, -0.3, 0]}
        - {translate: [-0.02, 0, 0], rotate: [2.6, 0.3, 0]}
initial_path:
  segments:
    - duration: 4.0
      grippers:
        - {translate: [0, 0, 0], rotate: [-2.6, 0, 0]}
        - {translate: [0, 0, 0], rotate: [-2.6, 0, 0]}
servo: {action_mask: full, gain: 1.0, max_angular_speed: 0.6}
camera: {eye: [0, -0.25, 0.95], target: [0, 0, 0.25], up: [0, 1, 0]}
stop: {duration: 30, threshold: 0.005}
