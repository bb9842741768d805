name: ci
description: "Every task, shortened (fits 10 min on 2 cores); gates on status and final error"
seeds: [1]
set: ["stop.duration=12", "object.surface_samples=600", "sim.dt=0.016666666666666666", "stop.threshold=0.005"]
# Threshold rule, one for every task: success = the TRUE shape RMSE (the simulator's servoed
# region vs the true desired shape) below 5 mm, held for stop.hold = 1 s; the same 5 mm as the
# gate's final-error bound. No per-task thresholds: a controller's own estimate does not
# decide, so there is no estimate floor to tune around.
# Gate: the status must be converged and the final true shape RMSE <= 5 mm or reduced by >= 90 %.
gates: {status: [converged], max_final_shape_rmse: 0.005, min_reduction: 0.9}
timeout: 300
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
  - {scenario: C1.yaml, name: C1-arapss, set: ["sim.control_rate=10"], gates: {status: [converged, stalled, diverged, tracking_lost], max_final_shape_rmse: 0, min_reduction: 0}}  # numeric Jacobian: ~0.4 s per frame
  - {scenario: C1.yaml, name: C1-lattice, set: ["servo.jacobian=exact", "servo.region.kind=full"]}
  # Cloth: the paper predicts trouble under gravity; recorded, not gated.
  - {scenario: CL1.yaml, gates: {status: [converged, stalled, diverged, tracking_lost], max_final_shape_rmse: 0, min_reduction: 0}}
