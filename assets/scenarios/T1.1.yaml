name: T1.1
description: "Rope on a table, in-plane large deformation, full servoing (planar action: vx, vy, wz)"
seed: 11
object:
  kind: rope            # 0.7 m tet rope, ~1 cm thick (engine default E)
  surface_facing: up    # p^u = the upper half of the rope (the paper's semi-cylinder)
lattice: {nodes: [15, 3, 3]}
table: {enabled: true, height: 0.0, friction: 0.3}
grippers:
  - {name: left,  grasp: [-0.33, 0, 0], radius: 0.025}
  - {name: right, grasp: [0.33, 0, 0],  radius: 0.025}
# Grippers lift 2 cm so the held ends clear the table; the rope stays on it in between.
desired_path:
  from: rest
  segments:
    - duration: 1.0
      grippers: [{translate: [0, 0, 0.02]}, {translate: [0, 0, 0.02]}]
    - duration: 3.0
      grippers:
        - {translate: [0.08, 0.10, 0], rotate: [0, 0, 0.7]}
        - {translate: [-0.08, 0.05, 0], rotate: [0, 0, -0.5]}
initial_path:
  segments:
    - duration: 3.0
      grippers:
        - {translate: [-0.04, -0.12, 0], rotate: [0, 0, -1.0]}
        - {translate: [0.05, -0.10, 0], rotate: [0, 0, 0.9]}
servo: {action_mask: planar, gain: 1.0}
# Linear objects: the paper doubles the D435 resolution (848x480, §VI). At 424x240 a 1 cm rope is
# ~4 px wide at 0.6 m and the tracked rope error on the table reached 10-14 mm (T1.1 seed 2
# stalled at 18.7 mm lattice RMSE); at 848x480 T1.1 seeds 1-3 and T1.2/T1.3 seed 1 converge (ci settings).
camera: {eye: [0, -0.15, 0.6], target: [0, 0.02, 0.0], up: [0, 1, 0],
         intrinsics: {width: 848, height: 480, fx: 424.23, fy: 424.23, cx: 423.43, cy: 236.36}}
stop: {duration: 25, threshold: 0.005}  # one rule: 5 mm true shape RMSE held 1 s (docs: results/README.md)
