# Jacobian comparison vs the number of grippers on the paper sheet: the cost of
# `numeric` (and `sim`) grows ~linearly with m (6 m perturbations), `exact` stays ~flat
# (one factorisation, 6 m right-hand sides).
# Run: softbench jacobians assets/jacobians/grippers.yaml [--out DIR]
study: grippers
description: "T2.1 sheet held by 1, 2, 3, 4 grippers (small desired/initial moves)"
set: [stop.duration=1.5, object.surface_samples=600, sim.dt=0.016666666666666666]
frames: "0,30"
twists: 6
runs:
  - name: g1
    scenario: T2.1
    set:
      - "grippers=[{name: left, grasp: [-0.14, 0, 0], radius: 0.02}]"
      - "desired_path.segments=[{duration: 2.0, grippers: [{translate: [0.03, 0, 0.03], rotate: [0, -0.3, 0]}]}]"
      - "initial_path.segments=[{duration: 2.0, grippers: [{translate: [-0.02, 0.01, -0.02], rotate: [0, 0.2, 0]}]}]"
  - name: g2
    scenario: T2.1
    set:
      - "grippers=[{name: left, grasp: [-0.14, 0, 0], radius: 0.02}, {name: right, grasp: [0.14, 0, 0], radius: 0.02}]"
      - "desired_path.segments=[{duration: 2.0, grippers: [{translate: [0.03, 0, 0.02], rotate: [0, -0.3, 0]}, {translate: [-0.03, 0, 0.02], rotate: [0, 0.3, 0]}]}]"
      - "initial_path.segments=[{duration: 2.0, grippers: [{translate: [-0.02, 0.01, -0.01], rotate: [0, 0.2, 0]}, {translate: [0.02, -0.01, -0.01], rotate: [0, -0.2, 0]}]}]"
  - name: g3
    scenario: T2.1
    set:
      - "grippers=[{name: left, grasp: [-0.14, 0, 0], radius: 0.02}, {name: right, grasp: [0.14, 0, 0], radius: 0.02}, {name: front, grasp: [0, 0.095, 0], radius: 0.02}]"
      - "desired_path.segments=[{duration: 2.0, grippers: [{translate: [0.02, 0, 0.02], rotate: [0, -0.2, 0]}, {translate: [-0.02, 0, 0.02], rotate: [0, 0.2, 0]}, {translate: [0, -0.01, 0.03]}]}]"
      - "initial_path.segments=[{duration: 2.0, grippers: [{translate: [-0.01, 0.01, -0.01]}, {translate: [0.01, -0.01, -0.01]}, {translate: [0, 0.005, -0.02]}]}]"
  - name: g4
    scenario: T2.1
    set:
      - "grippers=[{name: lb, grasp: [-0.14, -0.08, 0], radius: 0.02}, {name: lf, grasp: [-0.14, 0.08, 0], radius: 0.02}, {name: rb, grasp: [0.14, -0.08, 0], radius: 0.02}, {name: rf, grasp: [0.14, 0.08, 0], radius: 0.02}]"
      - "desired_path.segments=[{duration: 2.0, grippers: [{translate: [0.02, 0, 0.02]}, {translate: [0.02, 0, 0.02]}, {translate: [-0.02, 0, 0.02]}, {translate: [-0.02, 0, 0.02]}]}]"
      - "initial_path.segments=[{duration: 2.0, grippers: [{translate: [-0.01, 0, -0.01]}, {translate: [-0.01, 0.005, -0.01]}, {translate: [0.01, 0, -0.01]}, {translate: [0.01, -0.005, -0.01]}]}]"
