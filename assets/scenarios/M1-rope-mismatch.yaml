name: M1-rope-mismatch
description: "Stiffness-mismatch task: a 0.5 m rope held at one end in the air (cantilever), drooping under gravity; the servo re-orients the grip"
seed: 71
# Why this task: with displacement-driven grippers the response to gripper TRANSLATION is a
# rigid motion whatever the stiffness, and on a table (T1.1) or a sheet stretched between two
# grippers (T2.1) gravity barely changes the shape, so k_model does not matter. A cantilever
# rope is the opposite: its droop (~ w L^4 / EI) is a large fraction of its length at the true
# E, so the response to a gripper ROTATION ranges from "the rope swings like a rigid rod"
# (stiff model) to "the rope just keeps hanging" (soft model).
object:
  kind: rope
  size: [0.5, 0.01, 0.01]
  resolution: [26, 3, 3]            # ~2 cm along the rope (engine default 1.4 cm): the sim Jacobian settles 13 clones per update
  stiffness: {youngs_modulus: 2e6}  # true E (engine rope default 1e7): soft enough to droop visibly
  position: [0, 0, 0.45]
  surface_facing: all               # the camera looks from the side
  # 25 /s (engine default 5): the sim Jacobian settles every clone to a 1e-5 m window within
  # 4 s; the drooping rope at 5 /s does not (not_converged), at 25 /s it does (status ok).
  mass_damping: 25
lattice: {nodes: [9, 3, 3]}
table: {enabled: false}
grippers:
  - {name: hand, grasp: [-0.23, 0, 0], radius: 0.025}   # clamps the last ~4.5 cm of the rope
desired_path:
  from: rest
  segments:
    - duration: 3.0
      grippers: [{translate: [0.0, 0.0, 0.02], rotate: [0, -0.15, 0.1]}]   # pitch the free end up, yaw it
initial_path:
  segments:
    - duration: 3.0
      grippers: [{translate: [0.01, 0.0, -0.01], rotate: [0, 0.3, -0.25]}]
servo: {action_mask: full, gain: 1.0}
# Side view (the droop is in the x-z plane); 848x480 as for the other rope tasks.
camera: {eye: [0, -0.7, 0.4], target: [0, 0, 0.38], up: [0, 0, 1],
         intrinsics: {width: 848, height: 480, fx: 424.23, fy: 424.23, cx: 423.43, cy: 236.36}}
stop: {duration: 12, threshold: 0.005}  # one rule: 5 mm true shape RMSE held 1 s (docs: results/README.md)
