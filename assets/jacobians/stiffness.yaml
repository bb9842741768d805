# Jacobian comparison vs the TRUE stiffness: how well does each ARAP Jacobian
# (paper, exact, laplacian, diminishing-rigidity; numeric = the ARAP reference) approximate
# the true one (sim, and the settled motion of the Bullet world), per material?
# Run: softbench jacobians assets/jacobians/stiffness.yaml [--out DIR]
study: stiffness
description: "sheet (T2.1) and rope (T1.1), true E over two decades; ci-length episodes"
set: [stop.duration=1.5, object.surface_samples=600, sim.dt=0.016666666666666666]
frames: "0,30"
twists: 6
runs:
  - {name: sheet_E1e5, scenario: T2.1, set: [object.stiffness.youngs_modulus=1e5]}
  - {name: sheet_E1e6, scenario: T2.1, set: [object.stiffness.youngs_modulus=1e6]}
  - {name: sheet_E1e7, scenario: T2.1, set: [object.stiffness.youngs_modulus=1e7]}
  - {name: rope_E1e6, scenario: T1.1, set: [object.stiffness.youngs_modulus=1e6]}
  - {name: rope_E1e7, scenario: T1.1, set: [object.stiffness.youngs_modulus=1e7]}
  - {name: rope_E1e8, scenario: T1.1, set: [object.stiffness.youngs_modulus=1e8]}
