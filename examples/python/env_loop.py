"""Step-wise episodes with softbench.Env: your loop is the controller (e.g. a learning agent).

    PYTHONPATH=build/python /usr/bin/python3 examples/python/env_loop.py [SCENARIO] [SEED]

reset() runs the scripted phases (grasp, desired path, initial path) and returns the first
servo-phase observation; each step(twists) applies one twist per gripper for one control period
and returns (obs, shape_rmse_m, done, info). shape_rmse_m is the ground-truth error to the desired
shape — a reward signal for learning, which a deployed controller would not have.

This loop is a stand-in for an agent: a greedy random search on the ground-truth error (keep a
twist direction while the error drops, draw a new one when it rises), for at most 90 frames.
"""
import sys

import numpy as np

import softbench

scenario = sys.argv[1] if len(sys.argv) > 1 else "T2.3"
seed = int(sys.argv[2]) if len(sys.argv) > 2 else 1

with softbench.Env(scenario, seed=seed, set=["stop.duration=3"]) as env:
    obs = env.reset()
    info = env.info
    g = info["num_grippers"]
    print(f"{scenario} seed {seed}: {g} grippers {info['gripper_names']}, dt {info['dt']:.4f} s, "
          f"cloud {obs['cloud'].shape}, depth {obs['depth'].shape}, allowed {info['allowed'].astype(int)}")
    rng = np.random.default_rng(seed)
    speed = 0.01  # [m/s]

    def draw():
        d = rng.normal(size=(g, 6)) * info["allowed"]
        d[:, 3:] = 0.0  # translations only
        return speed * d / max(np.linalg.norm(d), 1e-12)

    twists, best = draw(), None
    for k in range(90):
        obs, rmse, done, step_info = env.step(twists)
        if best is not None and rmse > best:
            twists = draw()
        best = rmse if best is None else min(best, rmse)
        if k % 15 == 0 or done:
            print(f"  frame {k + 1:3d}  true RMSE {1e3 * rmse:6.2f} mm  {step_info['status']}")
        if done:
            break
    summary = env.close()
print(f"status {summary['status']}; true RMSE {summary['shape_rmse_m']}")
