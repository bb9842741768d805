name: smoke
description: "Tiny sweep for the tests: 2 stiffness values x 2 Jacobians on a shortened T2.1 (seconds per cell)"
scenario: T2.1
seeds: [1]
# Very short, coarse episodes: 1 s desired and initial paths, 1 s of servoing, a 7x5x2-node
# sheet (the simulation dominates the cost), few surface samples.
set: ["stop.duration=1", "object.surface_samples=300", "sim.dt=0.016666666666666666", "object.resolution=[7, 5, 2]",
      "desired_path.segments.0.duration=1", "initial_path.segments.0.duration=1",
      "desired_path.settle=0.2", "initial_path.settle=0.2"]
parameters:
  object.stiffness.youngs_modulus: [3e5, 1e6]
  servo.jacobian: [exact, paper]
timeout: 120
