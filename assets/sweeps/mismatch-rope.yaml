name: mismatch-rope
description: "Stiffness mismatch where gravity matters: rope cantilever (M1-rope-mismatch), model-based sim Jacobian with k_model/k_true in {0.1, 0.3, 1, 3, 10} vs the ARAP exact and paper Jacobians"
scenario: M1-rope-mismatch
seeds: [1]
# ci settings (assets/suites/ci.yaml `set:`); the threshold is the scenario's (5 mm held 1 s).
# The mismatch axis is the zip below; the ARAP variants need no stiffness.
set: ["stop.duration=12", "object.surface_samples=600", "sim.dt=0.016666666666666666"]
zip:
  # Cheap ARAP cells and the matched model first, so a cut-short run still has the anchors.
  - servo.jacobian:            [exact, paper, sim, sim, sim, sim, sim]
    servo.sim_stiffness_scale: [~,     ~,     1,   0.1, 10,  0.3, 3]
    servo.jacobian_every:      [~,     ~,     60,  60,  60,  60,  60]   # see mismatch-cloth.yaml
timeout: 2400
