name: stiffness-rope
description: "Rope on a table (T1.1): true Young's modulus over 2.5 decades, same ARAP controller, ci-length episodes"
scenario: T1.1
seeds: [1]
# ci settings (assets/suites/ci.yaml `set:`); the threshold is the scenario's (5 mm held 1 s).
set: ["stop.duration=12", "object.surface_samples=600", "sim.dt=0.016666666666666666"]
parameters:
  object.stiffness.youngs_modulus: [3e5, 1e6, 3e6, 1e7, 3e7, 1e8]   # engine default 1e7 Pa
timeout: 300
