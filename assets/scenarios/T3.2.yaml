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
# One intermediate target: the shape halfway (2.0 s, ~75 deg of roll) along the initial path,
# servoed before s* (planner, as in S3 / paper section VII-E). Why: the initial shape is ~150 deg
# of roll from s*, far outside the control law's linear range. Servoed directly (full length,
# seed 1) the exact-Jacobian law answered the 150 deg error mostly with yaw and pitch (median
# |w_x|/|w| 0.57 per gripper), the sole twisted edge-on to the camera and the tracker lost it
# (tracking RMSE 5 -> 46-85 mm); the Jacobian stayed well conditioned (sigma_min >= 0.03) and
# |w| saturated at 0.6 rad/s, like the 0.65 rad/s open-loop legs that tracked fine (<= 6 mm).
# The outcome after the loss is chaotic: stalled at 40 mm (d40c185), at 73 mm (cfabd28+), or
# recovered and converged (ci settings, and one later build). With the halfway target each leg
# is a ~75 deg roll: |w_x|/|w| 0.98, tracking <= 9 mm; full length seeds 1-3 converge at
# 7.1-7.2 s (true 69.7 -> 2.0, 68.4 -> 2.0, 68.7 -> 1.9 mm), ci settings at 6.8-6.9 s
# (2.1 / 2.4 / 1.7 mm). Targets [1, 2, 3] s also converge, but each switch restarts the 2 s
# gain ramp (9.9 s of servo): the ci suite's 12 s cap wants the single target.
planner: {mode: targets, targets: [2.0], switch_threshold: 0.015}
