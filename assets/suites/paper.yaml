name: paper
description: "Every task at full length, 3 seeds"
seeds: [1, 2, 3]
# Threshold rule as in ci: the true shape RMSE below 5 mm held for 1 s (every scenario's own
# stop.threshold and stop.hold), no per-task thresholds.
# Gate: the status must be converged and the final true shape RMSE <= 5 mm or reduced by >= 90 %.
gates: {status: [converged], max_final_shape_rmse: 0.005, min_reduction: 0.9}
timeout: 1800
episodes:
  - {scenario: T1.1.yaml}
  - {scenario: T1.2.yaml}
  - {scenario: T1.3.yaml}
  - {scenario: T2.1.yaml}
  - {scenario: T2.2.yaml}
  - {scenario: T2.3.yaml}
  - {scenario: T2.4.yaml}
  - {scenario: T2.5.yaml}
  - {scenario: T2.6.yaml}
  - {scenario: T3.1.yaml}
  - {scenario: T3.2.yaml}
  - {scenario: T3.3.yaml}
  - {scenario: T3.4.yaml}
  - {scenario: S1.yaml}
  # S2 (curved down -> up against gravity, no plan): the gate is the paper's singular passage,
  # which a correct Jacobian must pass: S2 with `exact` converges (measured seed 1: 23.4 -> 2.0 mm).
  # S2 with `paper` is recorded, not gated: it stops short of the flat passage at ~6 mm, just
  # above the threshold, because its Jacobian's command stops reducing the error there (seed 1
  # stalled at 6.1 mm, seed 2 converged at 4.8 mm); see assets/scenarios/S2.yaml.
  - {scenario: S2.yaml, name: S2-paper, set: ["servo.jacobian=paper"], gates: {status: [converged, stalled, diverged, tracking_lost], max_final_shape_rmse: 0, min_reduction: 0}}
  - {scenario: S2.yaml, name: S2-exact, set: ["servo.jacobian=exact"]}
  - {scenario: S3.yaml}
  # C1-arapss is the comparison baseline (surface-only numeric Jacobian): recorded, not gated.
  - {scenario: C1.yaml, name: C1-arapss, gates: {status: [converged, stalled, diverged, tracking_lost], max_final_shape_rmse: 0, min_reduction: 0}}
  - {scenario: C1.yaml, name: C1-lattice, set: ["servo.jacobian=exact", "servo.region.kind=full"]}
  # Cloth: the paper predicts trouble under gravity; recorded, not gated.
  - {scenario: CL1.yaml, gates: {status: [converged, stalled, diverged, tracking_lost], max_final_shape_rmse: 0, min_reduction: 0}}
