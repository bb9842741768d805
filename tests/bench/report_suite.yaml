name: report
description: "Tiny suite for bench_report_browser: 2 shortened T2.1 episodes, one failing its gate (for the failures section)"
seeds: [1]
# The smoke sweep's shortening: coarse sheet, 1 s paths, 1 s of servoing, few surface samples.
set: ["stop.duration=1", "object.surface_samples=300", "sim.dt=0.016666666666666666", "object.resolution=[7, 5, 2]",
      "desired_path.segments.0.duration=1", "initial_path.segments.0.duration=1",
      "desired_path.settle=0.2", "initial_path.settle=0.2"]
gates: {status: [converged, stalled, diverged, tracking_lost], max_final_shape_rmse: 0, min_reduction: 0}
timeout: 120
episodes:
  - {scenario: T2.1, name: sheet}
  # 1 s of servoing cannot reach 0.1 mm: this row fails its gate.
  - {scenario: T2.1, name: sheet-strict, gates: {status: [converged], max_final_shape_rmse: 0.0001, min_reduction: 0.999}}
