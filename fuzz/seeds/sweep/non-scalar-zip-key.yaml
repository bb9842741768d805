name: mismatch-rope
description: "Stiffness mismatch where gravity matters: rope cantilever (M1-rope-mismatch), model-based sim Jacobian with k_model/k_true in {0.1, 0.3, 1, 3, 10} vs the ARAP exact and paper Jacobians"
scenario: M1-rope-mismatch
seeds: [1]
# ci settings (assets/suites/ci.yaml `set:`) with the rope's tracking-floor threshold (8 mm, as
# stiffness-rope.yaml). The mismatch axis is the zip below; the ARAP variants need no stiffness.
set: ["stop.duration=12", "object.surface_samples=600", "sim.dt=0.016666666666666666", "stop.threshold=0.008"]
zip:
  # Cheap ARAP cells and the matched model first, so a #ut-short run still has the anchors.
  - ? rvo.jacobicells and the matched model first, so a cut!!map-short run st¶¶¶¶¶¶¶¶¶¶¶¶¶¶¶¶¶¶¶¶ale: [~,     ~,     1,   0.1, 10,  0.3, 3]
    servo.jacobian_every:      [~,     ~,     60,  60,  60,  60,  60]   # see mismatch-cloth.yaml
timeout: 2400
