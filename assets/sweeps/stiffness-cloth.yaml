name: stiffness-cloth
description: "Mass-spring cloth under gravity (CL1): per-link stretch stiffness over 2 decades, same ARAP controller"
scenario: CL1
seeds: [1]
# ci settings (assets/suites/ci.yaml `set:`).
set: ["stop.duration=12", "object.surface_samples=600", "sim.dt=0.016666666666666666"]
parameters:
  object.stiffness.stretch: [1e2, 3e2, 1e3, 3e3, 1e4]   # ks [N/m]; engine default 1e3
timeout: 300
