name: mismatch-cloth
description: "Stiffness mismatch where gravity matters: cloth hanging from two corners (CL1), model-based sim Jacobian with k_model/k_true (stretch and bend) in {0.1, 0.3, 1, 3, 10} vs the ARAP exact and paper Jacobians"
scenario: CL1
seeds: [1]
# ci settings (assets/suites/ci.yaml `set:`), plus:
# - object.mass_damping=25 (engine default 5 /s): the sim Jacobian settles each clone to a
#   1e-5 m window within 4 s; the hanging cloth at 5 /s does not (its first recomputation was
#   not_converged after 120 s wall, and a not-ok Jacobian is recomputed every frame). At 25 /s
#   it settles (status ok). Every cell, ARAP ones included, uses the same damped cloth.
# - servo.jacobian_every=60 for the sim cells only (2 s between recomputations instead of the
#   auto 20): one recomputation is 1 + 12 m = 25 settles (~75 s wall on the loaded 2-core
#   machine), so the auto rate would cost ~20 min per cell. The ARAP cells recompute every frame.
set: ["stop.duration=12", "object.surface_samples=600", "sim.dt=0.016666666666666666",
      "object.mass_damping=25"]
zip:
  # Cheap ARAP cells and the matched model first, so a cut-short run still has the anchors.
  - servo.jacobian:            [exact, paper, sim, sim, sim, sim, sim]
    servo.sim_stiffness_scale: [~,     ~,     1,   0.1, 10,  0.3, 3]
    servo.jacobian_every:      [~,     ~,     60,  60,  60,  60,  60]
timeout: 2400
