name: mismatch
description: "Stiffness mismatch: model-based baseline (sim Jacobian from a Bullet clone with k_model = scale x k_true) vs the ARAP exact and paper Jacobians"
scenarios: [T2.1, T3.1]   # paper sheet and shoe sole: same ci threshold, so one `set:` fits both
seeds: [1]
# ci settings (assets/suites/ci.yaml `set:`).
set: ["stop.duration=12", "object.surface_samples=600", "sim.dt=0.016666666666666666", "stop.threshold=0.0035"]
# One axis: the controller. `~` = not set (the ARAP variants do not use a stiffness).
zip:
  - servo.jacobian:            [sim, sim, sim, sim, sim, exact, paper]
    servo.sim_stiffness_scale: [0.1, 0.3, 1,   3,   10,  ~,     ~]
timeout: 900
