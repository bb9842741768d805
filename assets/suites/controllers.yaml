name: controllers
description: "Every controller on every task (ci settings, one seed): the benchmark's headline table"
seeds: [1]
# The ci suite's settings and its one threshold rule (true shape RMSE below 5 mm held for 1 s).
set: ["stop.duration=12", "object.surface_samples=600", "sim.dt=0.016666666666666666", "stop.threshold=0.005"]
# Recorded, not gated: the table compares controllers; the ci suite gates the arap controller.
gates: {status: [converged, stalled, diverged, tracking_lost, timeout, error], max_final_shape_rmse: 0, min_reduction: 0}
timeout: 300
episodes:
  # arap
  - {scenario: T1.1.yaml, name: T1.1-arap}
  - {scenario: T1.2.yaml, name: T1.2-arap}
  - {scenario: T1.3.yaml, name: T1.3-arap}
  - {scenario: T2.1.yaml, name: T2.1-arap}
  - {scenario: T2.2.yaml, name: T2.2-arap}
  - {scenario: T2.3.yaml, name: T2.3-arap}
  - {scenario: T2.4.yaml, name: T2.4-arap}
  - {scenario: T2.5.yaml, name: T2.5-arap}
  - {scenario: T2.6.yaml, name: T2.6-arap}
  - {scenario: T3.1.yaml, name: T3.1-arap}
  - {scenario: T3.2.yaml, name: T3.2-arap}
  - {scenario: T3.3.yaml, name: T3.3-arap}
  - {scenario: T3.4.yaml, name: T3.4-arap}
  # pose-replay
  - {scenario: T1.1.yaml, name: T1.1-pose-replay, set: ["controller.name=pose-replay"]}
  - {scenario: T1.2.yaml, name: T1.2-pose-replay, set: ["controller.name=pose-replay"]}
  - {scenario: T1.3.yaml, name: T1.3-pose-replay, set: ["controller.name=pose-replay"]}
  - {scenario: T2.1.yaml, name: T2.1-pose-replay, set: ["controller.name=pose-replay"]}
  - {scenario: T2.2.yaml, name: T2.2-pose-replay, set: ["controller.name=pose-replay"]}
  - {scenario: T2.3.yaml, name: T2.3-pose-replay, set: ["controller.name=pose-replay"]}
  - {scenario: T2.4.yaml, name: T2.4-pose-replay, set: ["controller.name=pose-replay"]}
  - {scenario: T2.5.yaml, name: T2.5-pose-replay, set: ["controller.name=pose-replay"]}
  - {scenario: T2.6.yaml, name: T2.6-pose-replay, set: ["controller.name=pose-replay"]}
  - {scenario: T3.1.yaml, name: T3.1-pose-replay, set: ["controller.name=pose-replay"]}
  - {scenario: T3.2.yaml, name: T3.2-pose-replay, set: ["controller.name=pose-replay"]}
  - {scenario: T3.3.yaml, name: T3.3-pose-replay, set: ["controller.name=pose-replay"]}
  - {scenario: T3.4.yaml, name: T3.4-pose-replay, set: ["controller.name=pose-replay"]}
  # adaptive
  - {scenario: T1.1.yaml, name: T1.1-adaptive, set: ["controller.name=adaptive"]}
  - {scenario: T1.2.yaml, name: T1.2-adaptive, set: ["controller.name=adaptive"]}
  - {scenario: T1.3.yaml, name: T1.3-adaptive, set: ["controller.name=adaptive"]}
  - {scenario: T2.1.yaml, name: T2.1-adaptive, set: ["controller.name=adaptive"]}
  - {scenario: T2.2.yaml, name: T2.2-adaptive, set: ["controller.name=adaptive"]}
  - {scenario: T2.3.yaml, name: T2.3-adaptive, set: ["controller.name=adaptive"]}
  - {scenario: T2.4.yaml, name: T2.4-adaptive, set: ["controller.name=adaptive"]}
  - {scenario: T2.5.yaml, name: T2.5-adaptive, set: ["controller.name=adaptive"]}
  - {scenario: T2.6.yaml, name: T2.6-adaptive, set: ["controller.name=adaptive"]}
  - {scenario: T3.1.yaml, name: T3.1-adaptive, set: ["controller.name=adaptive"]}
  - {scenario: T3.2.yaml, name: T3.2-adaptive, set: ["controller.name=adaptive"]}
  - {scenario: T3.3.yaml, name: T3.3-adaptive, set: ["controller.name=adaptive"]}
  - {scenario: T3.4.yaml, name: T3.4-adaptive, set: ["controller.name=adaptive"]}
  # python
  - {scenario: T1.1.yaml, name: T1.1-python, set: ["controller.name=python", "controller.script=examples/python/proportional.py"]}
  - {scenario: T1.2.yaml, name: T1.2-python, set: ["controller.name=python", "controller.script=examples/python/proportional.py"]}
  - {scenario: T1.3.yaml, name: T1.3-python, set: ["controller.name=python", "controller.script=examples/python/proportional.py"]}
  - {scenario: T2.1.yaml, name: T2.1-python, set: ["controller.name=python", "controller.script=examples/python/proportional.py"]}
  - {scenario: T2.2.yaml, name: T2.2-python, set: ["controller.name=python", "controller.script=examples/python/proportional.py"]}
  - {scenario: T2.3.yaml, name: T2.3-python, set: ["controller.name=python", "controller.script=examples/python/proportional.py"]}
  - {scenario: T2.4.yaml, name: T2.4-python, set: ["controller.name=python", "controller.script=examples/python/proportional.py"]}
  - {scenario: T2.5.yaml, name: T2.5-python, set: ["controller.name=python", "controller.script=examples/python/proportional.py"]}
  - {scenario: T2.6.yaml, name: T2.6-python, set: ["controller.name=python", "controller.script=examples/python/proportional.py"]}
  - {scenario: T3.1.yaml, name: T3.1-python, set: ["controller.name=python", "controller.script=examples/python/proportional.py"]}
  - {scenario: T3.2.yaml, name: T3.2-python, set: ["controller.name=python", "controller.script=examples/python/proportional.py"]}
  - {scenario: T3.3.yaml, name: T3.3-python, set: ["controller.name=python", "controller.script=examples/python/proportional.py"]}
  - {scenario: T3.4.yaml, name: T3.4-python, set: ["controller.name=python", "controller.script=examples/python/proportional.py"]}
