name: suite-kill
description: "Tiny suite for bench_suite_kill_resume: 3 shortened T2.1 episodes (seconds each), gates only record"
seeds: [1, 2, 3]
# The smoke sweep's shortening: coarse sheet, 1 s paths, 1 s of servoing, few surface samples.
set: ["stop.duration=1", "object.surface_samples=300", "sim.dt=0.016666666666666666", "object.resolution=[7, 5, 2]",
      "desired_path.segments.0.duration=1", "initial_path.segments.0.duration=1",
      "desired_path.settle=0.2", "initial_path.settle=0.2"]
gates: {status: [converged, stalled, diverged, tracking_lost], max_final_shape_rmse: 0, min_reduction: 0}
timeout: 120
episodes:
  - {scenario: T2.1, name: sheet}
