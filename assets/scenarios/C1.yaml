name: C1
description: "Section VII-D comparison: ARAP-SS-like surface-only numeric Jacobian on the outer lattice nodes (thick A4, T2.4 shapes); run with servo.jacobian=exact, servo.region.kind=full for the lattice controller"
seed: 51
object: {kind: paper, size: [0.297, 0.21, 0.002], position: [0, 0, 0.25], surface_facing: up}
lattice: {nodes: [8, 8, 3]}
grippers:
  - {name: left,  grasp: [-0.13, -0.085, 0], radius: 0.02}
  - {name: right, grasp: [0.13, 0.085, 0],  radius: 0.02}
desired_path:
  from: rest
  segments:
    - duration: 3.0
      grippers:
        - {translate: [0.04, 0.01, 0.02], rotate: [0.2, -0.5, 0]}
        - {translate: [-0.04, -0.01, 0.02], rotate: [-0.2, 0.5, 0]}
initial_path:
  segments:
    - duration: 3.0
      grippers:
        - {translate: [-0.02, 0.02, -0.02], rotate: [-0.3, 0.4, 0.2]}
        - {translate: [0.02, -0.02, -0.02], rotate: [0.3, -0.4, 0.2]}
servo:
  region: {kind: outer_surface}
  jacobian: numeric
  action_mask: full
  gain: 1.0
camera: {eye: [0, -0.25, 0.95], target: [0, 0, 0.25], up: [0, 1, 0]}
stop: {duration: 25, threshold: 0.005}
