name: mini
seeds: [1, 2]
set: ["stop.duration=1"]
gates: {status: [converged, stalled], max_final_shape_rmse: 0.01}
episodes:
  - {scenario: T2.1, seeds: [3], set: ["servo.gain=0.5"], gates: {expect_failure: true}}
  - {scenario: T1.1.yaml, name: other}
