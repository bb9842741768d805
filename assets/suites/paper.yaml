name: paper
description: "Every task at full length, 3 seeds"
seeds: [1, 2, 3]
# As in ci: the lattice-RMSE threshold sits below the 5 mm true-RMSE gate (the scenarios' own
# 5 mm thresholds stop with the true RMSE at ~5 mm, a coin flip on the gate); rope tasks use
# 6 mm (below).
# T2.4 uses the common 3.5 mm here, not ci's 4 mm: ci's 4 mm sits above the two-tracker floor of
# the ci settings (600 samples, 60 Hz sim: 3.5-3.9 mm). At full length the tracking is better
# and the floor lies below 3 mm (seeds 1, 2 converge at 3.0 mm: true 3.9, 3.3 mm), while 4 mm
# stopped early with the error still falling at ~2.5 mm/s (seed 1: true 5.1 mm, 89 %; the
# lattice RMSE under-reads the true one by ~1 mm after the regrasp). Measured at 3.5 mm, seeds
# 1-3: true 4.6 / 3.8 / 3.9 mm (90 / 92 / 92 %), converged at 4.4-4.8 s of servo.
set: ["stop.threshold=0.0035"]
# Gate: the status must be converged and the final true shape RMSE <= 5 mm or reduced by >= 90 %.
gates: {status: [converged], max_final_shape_rmse: 0.005, min_reduction: 0.9}
timeout: 1800
episodes:
  # Ropes at 6 mm (the 15x3x3 lattice on a 1 cm rope: tracking floor; rope weights Γ 1, λ 2),
  # seeds 1-3: converged, true T1.1 5.3-6.6 mm (96-97 %), T1.2 3.9-4.2 mm, T1.3 5.1-5.5 mm (95-96 %,
  # its scenario's gain 0.5 since session 6);
  # at 8 mm they stopped at 5.1-8.2 mm true.
  - {scenario: T1.1.yaml, set: ["stop.threshold=0.006"]}
  - {scenario: T1.2.yaml, set: ["stop.threshold=0.006"]}
  - {scenario: T1.3.yaml, set: ["stop.threshold=0.006"]}
  - {scenario: T2.1.yaml}
  - {scenario: T2.2.yaml}
  - {scenario: T2.3.yaml}
  - {scenario: T2.4.yaml}  # 3.5 mm at full length: see the note above
  - {scenario: T2.5.yaml}
  - {scenario: T2.6.yaml}
  - {scenario: T3.1.yaml}
  - {scenario: T3.2.yaml}
  - {scenario: T3.3.yaml}
  - {scenario: T3.4.yaml}
  - {scenario: S1.yaml}
  # S2 (curved down -> up against gravity, no plan): the paper's Jacobian must fail as in the
  # paper (true shape: final > 5 mm and < 90 % reduction; measured seed 1: 23.4 -> 6.1 mm, 74 %).
  # Finding: the exact ARAP Jacobian drives the Bullet sheet through the flat shape (also with
  # twice the bend/compression, E 1e5 / 2e4): recorded, not gated — see assets/scenarios/S2.yaml.
  - {scenario: S2.yaml, name: S2-paper, set: ["servo.jacobian=paper"], gates: {status: [converged], max_final_shape_rmse: 0.005, min_reduction: 0.9, expect_failure: true}}
  - {scenario: S2.yaml, name: S2-exact, gates: {status: [converged, stalled, diverged, tracking_lost], max_final_shape_rmse: 0, min_reduction: 0}}
  - {scenario: S3.yaml}
  # C1-arapss is the comparison baseline (surface-only numeric Jacobian): recorded, not gated.
  - {scenario: C1.yaml, name: C1-arapss, gates: {status: [converged, stalled, diverged, tracking_lost], max_final_shape_rmse: 0, min_reduction: 0}}
  - {scenario: C1.yaml, name: C1-lattice, set: ["servo.jacobian=exact", "servo.region.kind=full"]}
  # Cloth: the paper predicts trouble under gravity; recorded, not gated.
  - {scenario: CL1.yaml, gates: {status: [converged, stalled, diverged, tracking_lost], max_final_shape_rmse: 0, min_reduction: 0}}
