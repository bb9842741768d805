name: paper-protocol
description: "Every task under the paper's settings (its Jacobian, k_p 0.1 / 0.05, ramp, saturation), beside the exact Jacobian"
seeds: [1]
# The paper's protocol (§VI-A), as far as its text gives it, on every shipped task:
# - Jacobian: `paper` (eq. 9-24 as printed) and, on the line below it, `exact` with the same
#   settings, so the two columns differ in the Jacobian only.
# - Gain: k_p = 0.1 [1/s] for full shape servoing (servo.region.kind full) and 0.05 for partial
#   shape servoing (a servoed region smaller than the lattice: T1.2, T2.2, T2.3, T2.4, T2.6);
#   the paper's "full / partial" is the servoed region, not the action mask.
# - Gain ramp from 0 and saturated velocities: the paper gives neither the ramp time nor the
#   limits; the scenarios' servo.ramp (2 s) and max_linear_speed / max_angular_speed
#   (0.05 m/s, 0.5 rad/s; T3.2 0.6 rad/s) apply.
# - The eight nearest lattice nodes per gripper are the gripped / known nodes (the arap
#   controller's nodes_per_gripper, 8), control at 30 Hz (sim.control_rate, 30).
# Time cap rule: stop.duration = servo.ramp + 5 / k_p, i.e. 52 s at 0.1 and 102 s at 0.05. An
# error decaying as exp(-k_p t) after the ramp crosses the 5 mm threshold within that cap from
# any initial error below 5 mm * e^5 = 0.74 m (every shipped task starts below 0.17 m).
# Stall rule (servo::ServoOptions): the window opens when the ramp has ended and lasts
# max(stop.stall_window, stop.stall_time_constants / k_p) = 30 s at 0.1 and 60 s at 0.05, so a
# `stalled` status here is no progress over three time constants, never the ramp.
# Third column: `paper-centred`, the reading of the paper's Jacobian closest to the derivative
# (coordinates relative to node i, full 3-row blocks; docs/paper-jacobian.md), same settings.
# Recorded, not gated: the suite measures the method; docs/paper-protocol.md has the table.
gates: {status: [converged, stalled, diverged, tracking_lost], max_final_shape_rmse: 0, min_reduction: 0}
timeout: 7200
episodes:
  # T1.1: full shape servoing, k_p 0.1, cap 52 s
  - {scenario: T1.1.yaml, name: T1.1-paper, set: ["servo.jacobian=paper", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: T1.1.yaml, name: T1.1-exact, set: ["servo.jacobian=exact", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: T1.1.yaml, name: T1.1-paper-centred, set: ["servo.jacobian=paper-centred", "servo.gain=0.1", "stop.duration=52"]}
  # T1.2: partial shape servoing, k_p 0.05, cap 102 s
  - {scenario: T1.2.yaml, name: T1.2-paper, set: ["servo.jacobian=paper", "servo.gain=0.05", "stop.duration=102"]}
  - {scenario: T1.2.yaml, name: T1.2-exact, set: ["servo.jacobian=exact", "servo.gain=0.05", "stop.duration=102"]}
  - {scenario: T1.2.yaml, name: T1.2-paper-centred, set: ["servo.jacobian=paper-centred", "servo.gain=0.05", "stop.duration=102"]}
  # T1.3: full shape servoing, k_p 0.1, cap 52 s
  - {scenario: T1.3.yaml, name: T1.3-paper, set: ["servo.jacobian=paper", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: T1.3.yaml, name: T1.3-exact, set: ["servo.jacobian=exact", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: T1.3.yaml, name: T1.3-paper-centred, set: ["servo.jacobian=paper-centred", "servo.gain=0.1", "stop.duration=52"]}
  # T2.1: full shape servoing, k_p 0.1, cap 52 s
  - {scenario: T2.1.yaml, name: T2.1-paper, set: ["servo.jacobian=paper", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: T2.1.yaml, name: T2.1-exact, set: ["servo.jacobian=exact", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: T2.1.yaml, name: T2.1-paper-centred, set: ["servo.jacobian=paper-centred", "servo.gain=0.1", "stop.duration=52"]}
  # T2.2: partial shape servoing, k_p 0.05, cap 102 s
  - {scenario: T2.2.yaml, name: T2.2-paper, set: ["servo.jacobian=paper", "servo.gain=0.05", "stop.duration=102"]}
  - {scenario: T2.2.yaml, name: T2.2-exact, set: ["servo.jacobian=exact", "servo.gain=0.05", "stop.duration=102"]}
  - {scenario: T2.2.yaml, name: T2.2-paper-centred, set: ["servo.jacobian=paper-centred", "servo.gain=0.05", "stop.duration=102"]}
  # T2.3: partial shape servoing, k_p 0.05, cap 102 s
  - {scenario: T2.3.yaml, name: T2.3-paper, set: ["servo.jacobian=paper", "servo.gain=0.05", "stop.duration=102"]}
  - {scenario: T2.3.yaml, name: T2.3-exact, set: ["servo.jacobian=exact", "servo.gain=0.05", "stop.duration=102"]}
  - {scenario: T2.3.yaml, name: T2.3-paper-centred, set: ["servo.jacobian=paper-centred", "servo.gain=0.05", "stop.duration=102"]}
  # T2.4: partial shape servoing, k_p 0.05, cap 102 s
  - {scenario: T2.4.yaml, name: T2.4-paper, set: ["servo.jacobian=paper", "servo.gain=0.05", "stop.duration=102"]}
  - {scenario: T2.4.yaml, name: T2.4-exact, set: ["servo.jacobian=exact", "servo.gain=0.05", "stop.duration=102"]}
  - {scenario: T2.4.yaml, name: T2.4-paper-centred, set: ["servo.jacobian=paper-centred", "servo.gain=0.05", "stop.duration=102"]}
  # T2.5: full shape servoing, k_p 0.1, cap 52 s
  - {scenario: T2.5.yaml, name: T2.5-paper, set: ["servo.jacobian=paper", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: T2.5.yaml, name: T2.5-exact, set: ["servo.jacobian=exact", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: T2.5.yaml, name: T2.5-paper-centred, set: ["servo.jacobian=paper-centred", "servo.gain=0.1", "stop.duration=52"]}
  # T2.6: partial shape servoing, k_p 0.05, cap 102 s
  - {scenario: T2.6.yaml, name: T2.6-paper, set: ["servo.jacobian=paper", "servo.gain=0.05", "stop.duration=102"]}
  - {scenario: T2.6.yaml, name: T2.6-exact, set: ["servo.jacobian=exact", "servo.gain=0.05", "stop.duration=102"]}
  - {scenario: T2.6.yaml, name: T2.6-paper-centred, set: ["servo.jacobian=paper-centred", "servo.gain=0.05", "stop.duration=102"]}
  # T3.1: full shape servoing, k_p 0.1, cap 52 s
  - {scenario: T3.1.yaml, name: T3.1-paper, set: ["servo.jacobian=paper", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: T3.1.yaml, name: T3.1-exact, set: ["servo.jacobian=exact", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: T3.1.yaml, name: T3.1-paper-centred, set: ["servo.jacobian=paper-centred", "servo.gain=0.1", "stop.duration=52"]}
  # T3.2: full shape servoing, k_p 0.1, cap 52 s
  - {scenario: T3.2.yaml, name: T3.2-paper, set: ["servo.jacobian=paper", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: T3.2.yaml, name: T3.2-exact, set: ["servo.jacobian=exact", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: T3.2.yaml, name: T3.2-paper-centred, set: ["servo.jacobian=paper-centred", "servo.gain=0.1", "stop.duration=52"]}
  # T3.3: full shape servoing, k_p 0.1, cap 52 s
  - {scenario: T3.3.yaml, name: T3.3-paper, set: ["servo.jacobian=paper", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: T3.3.yaml, name: T3.3-exact, set: ["servo.jacobian=exact", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: T3.3.yaml, name: T3.3-paper-centred, set: ["servo.jacobian=paper-centred", "servo.gain=0.1", "stop.duration=52"]}
  # T3.4: full shape servoing, k_p 0.1, cap 52 s
  - {scenario: T3.4.yaml, name: T3.4-paper, set: ["servo.jacobian=paper", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: T3.4.yaml, name: T3.4-exact, set: ["servo.jacobian=exact", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: T3.4.yaml, name: T3.4-paper-centred, set: ["servo.jacobian=paper-centred", "servo.gain=0.1", "stop.duration=52"]}
  # S1: full shape servoing, k_p 0.1, cap 52 s
  - {scenario: S1.yaml, name: S1-paper, set: ["servo.jacobian=paper", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: S1.yaml, name: S1-exact, set: ["servo.jacobian=exact", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: S1.yaml, name: S1-paper-centred, set: ["servo.jacobian=paper-centred", "servo.gain=0.1", "stop.duration=52"]}
  # S2: curved down -> curved up against gravity, no plan (the paper's singular passage, §VII-E);
  # S2-auto: the same with the automatic planner (planner.mode auto) instead of the paper's
  # two hand-placed targets; S3: the paper's two intermediate targets (planner.mode targets).
  - {scenario: S2.yaml, name: S2-paper, set: ["servo.jacobian=paper", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: S2.yaml, name: S2-exact, set: ["servo.jacobian=exact", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: S2.yaml, name: S2-paper-centred, set: ["servo.jacobian=paper-centred", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: S2.yaml, name: S2-auto-paper, set: ["servo.jacobian=paper", "servo.gain=0.1", "stop.duration=52", "planner.mode=auto"]}
  - {scenario: S2.yaml, name: S2-auto-exact, set: ["servo.jacobian=exact", "servo.gain=0.1", "stop.duration=52", "planner.mode=auto"]}
  - {scenario: S2.yaml, name: S2-auto-paper-centred, set: ["servo.jacobian=paper-centred", "servo.gain=0.1", "stop.duration=52", "planner.mode=auto"]}
  - {scenario: S3.yaml, name: S3-paper, set: ["servo.jacobian=paper", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: S3.yaml, name: S3-exact, set: ["servo.jacobian=exact", "servo.gain=0.1", "stop.duration=52"]}
  - {scenario: S3.yaml, name: S3-paper-centred, set: ["servo.jacobian=paper-centred", "servo.gain=0.1", "stop.duration=52"]}
