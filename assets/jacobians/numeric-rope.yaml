# Is `numeric` farther from `sim` than `exact` on the rope because of its step / ARAP solve
# tolerance, or genuinely? (the stiffness study's rope rows: numeric vs sim 0.66-0.99,
# exact vs sim 0.26-0.54, numeric status not_converged at the reference's 1000 iterations.)
# The reference numeric (step 1e-4, 1000 it, 1e-10 m) plus variants with a 10x longer / tighter
# solve and with steps 1e-3 and 1e-5; per frame `arap_equilibrium` says how far the tracked
# lattice is from an ARAP equilibrium for its own gripped positions (see jacobians.h).
# Run: softbench jacobians assets/jacobians/numeric-rope.yaml [--out DIR]
study: numeric-rope
description: "T1.1 rope at the engine default E (1e7 Pa): numeric Jacobian vs step and ARAP solve tolerance"
set: [stop.duration=1.5, object.surface_samples=600, sim.dt=0.016666666666666666]
frames: "0,30"
twists: 6
numeric_checks:
  - {max_iterations: 10000, tolerance: 1e-13}
  - {step: 1e-3}
  - {step: 1e-5, max_iterations: 10000, tolerance: 1e-13}
runs:
  - {name: rope_E1e7, scenario: T1.1, set: [object.stiffness.youngs_modulus=1e7]}
