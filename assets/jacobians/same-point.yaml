# Every Jacobian variant against a converged derivative at the same point (sheet, volume,
# rope): at the ARAP equilibrium reached from the tracked shape, and at the tracked shape with
# the numeric derivative that keeps the free nodes' ARAP residual fixed; plus the paper's
# Jacobian under each reading of its §V-A (docs/paper-jacobian.md). Frames where a reference
# did not converge are flagged and left out (bench/include/softbench/bench/jacobians.h).
# Run: softbench jacobians assets/jacobians/same-point.yaml [--out DIR]
study: same-point
description: "sheet T2.1, volume T3.3, rope T1.2: like-with-like Jacobian errors and the paper's readings"
set: [stop.duration=1.5, object.surface_samples=600, sim.dt=0.016666666666666666]
frames: "0,30"
twists: 6
paper_readings: true
runs:
  - {name: sheet, scenario: T2.1}
  - {name: volume, scenario: T3.3}
  - {name: rope, scenario: T1.2}
