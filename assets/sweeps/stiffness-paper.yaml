name: stiffness-paper
description: "Paper sheet (T2.1): true Young's modulus over 2 decades, same ARAP controller, ci-length episodes"
scenario: T2.1
seeds: [1]
# The ci suite's settings (assets/suites/ci.yaml `set:`): 12 s of servoing, 600 surface samples.
set: ["stop.duration=12", "object.surface_samples=600", "sim.dt=0.016666666666666666"]
parameters:
  object.stiffness.youngs_modulus: [1e5, 3e5, 1e6, 3e6, 1e7]   # engine default 1e6 Pa
timeout: 300
