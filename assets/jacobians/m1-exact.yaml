# Why the ARAP `exact` controller stalls on the rope cantilever M1-rope-mismatch:
# along the exact cell of assets/sweeps/mismatch-rope.yaml (same settings, seed 1), every
# variant vs the true motion, plus `hessian_check`: exact's H_rr spectrum at the tracked shape
# and "exact_abs" (|λ|, saddle-free), see bench/include/softbench/bench/jacobians.h.
# Run: softbench jacobians assets/jacobians/m1-exact.yaml [--out DIR]
study: m1-exact
description: "M1 rope cantilever, exact controller (mismatch-rope cell), Jacobians along the episode"
set: ["stop.duration=12", "object.surface_samples=600", "sim.dt=0.016666666666666666", "stop.threshold=0.008",
      "servo.jacobian=exact", "seed=1"]
frames: "0,40,80,120,160,200"
twists: 6
hessian_check: true
runs:
  - {name: m1_exact, scenario: M1-rope-mismatch}
