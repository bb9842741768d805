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
# Gain 0.5, not 1: at 1 the servo (30 Hz) and the rope's pendulum swing between the grippers
# (~0.4 s) form a limit cycle; the true RMSE swung 22-36 mm over the last 1.5 s and the episode
# "converged" on a trough (ci seed 1 after a round-off-level tracker change: stalled at 36.5 mm).
# At 0.5 (3 seeds): swing 10.7-13 mm, converged at true 5.1-5.5 mm (paper suite) and 5.2-5.8 mm
# (ci settings), 95-96 %; ~2.7 s slower.
servo: {action_mask: full, gain: 0.5}
# Linear objects: the paper doubles the D435 resolution (848x480, §VI). At 424x240 a 1 cm rope is
# ~4 px wide at 0.6 m and the tracked rope error on the table reached 10-14 mm (T1.1 seed 2
# stalled at 18.7 mm lattice RMSE); at 848x480 T1.1 seeds 1-3 and T1.2/T1.3 seed 1 converge (ci settings).
camera: {eye: [0, -0.15, 0.85], target: [0, 0, 0.25], up: [0, 1, 0],
         intrinsics: {width: 848, height: 480, fx: 424.23, fy: 424.23, cx: 423.43, cy: 236.36}}
stop: {duration: 25, threshold: 0.005}  # one rule: 5 mm true shape RMSE held 1 s (docs: results/README.md)
