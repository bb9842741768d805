name: mismatch
description: "Stiffness mismatch: model-based baseline (sim Jacobian from a Bullet clone with k_model = scale x k_true) vs the ARAP exact and paper Jacobians"
scenarios: [T2.1, T3.1]   # paper sheet and shoe sole: one `set:` fits both
seeds: [1]
# ci settings (assets/suites/ci.yaml `set:`).
set: ["stop.duration=12", "object.surface_samples=600", "sim.dt=0.016666666666666666"]
# One axis: the controller. `~` = not set (the ARAP variants do not use a stiffness).
# Cheap ARAP cells and the matched model first, so a cut-short run still has the anchors.
# servo.jacobian_every=60 for the sim cells (as mismatch-rope/-cloth): with the auto rate (20)
# the first T2.1 cell (x0.1, an undamped soft clone that settles slowly) had not finished
# after 9 min of wall time on the loaded 2-core machine.
zip:
  - servo.jacobian:            [exact, paper, sim, sim, sim, sim, sim]
    servo.sim_stiffness_scale: [~,     ~,     1,   0.1, 10,  0.3, 3]
    servo.jacobian_every:      [~,     ~,     60,  60,  60,  60,  60]
timeout: 900
