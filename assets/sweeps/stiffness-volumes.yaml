name: stiffness-volumes
description: "The two volume kinds (T3.1 shoe sole, T3.3 foam cylinder): true Young's modulus over 2 decades, same ARAP controller"
scenarios: [T3.1, T3.3]
seeds: [1]
# ci settings (assets/suites/ci.yaml `set:`).
set: ["stop.duration=12", "object.surface_samples=600", "sim.dt=0.016666666666666666"]
parameters:
  object.stiffness.youngs_modulus: [1e4, 3e4, 1e5, 3e5, 1e6]   # defaults: shoe sole 3e5, foam cylinder 5e4 Pa
timeout: 300
