name: T1.3
description: "Rope in the air, out-of-plane deformation, full servoing with full 6-DOF action"
seed: 13
object: {kind: rope, position: [0, 0, 0.25], surface_facing: all}
lattice: {nodes: [15, 3, 3]}
grippers:
  - {name: left,  grasp: [-0.33, 0, 0], radius: 0.025}
  - {name: right, grasp: [0.33, 0, 0],  radius: 0.025}
desired_path:
  from: rest
  segments:
    - duration: 3.0
      grippers:
        - {translate: [0.10, 0.0, 0.06], rotate: [0.6, 0.4, 0]}
        - {translate: [-0.08, 0.04, -0.04], rotate: [-0.3, -0.5, 0.2]}
initial_path:
  segments:
    - duration: 3.0
      grippers:
        - {translate: [-0.05, 0.05, -0.05], rotate: [-0.5, -0.3, 0.3]}
        - {translate: [0.04, -0.06, 0.06], rotate: [0.4, 0.5, -0.2]}
servo: {action_mask: full, gain: 1.0}
camera: {eye: [0, -0.15, 0.85], target: [0, 0, 0.25], up: [0, 1, 0]}
stop: {duration: 25, threshold: 0.008}  # rope: 15x3x3 lattice on a 1 cm rope, tracking floor ~5 mm
