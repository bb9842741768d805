"""ctest: the softbench Python module through Debian's interpreter.

  PYTHONPATH=build/python /usr/bin/python3 tests/python/test_module.py OUT_DIR   (from the repository)

  - controllers() and load_scenario();
  - Env: reset/step twice with the same seed give identical observations and errors; another
    seed differs (negative control); a wrong twist array is a ValueError;
  - run_episode with a Python object (examples/python/proportional.py), with a registered name,
    and with an object that raises (status error naming its class and the problem);
  - the GIL is released while an episode runs (a Python thread keeps running).
"""
import os
import sys
import threading

import numpy as np

import softbench

OUT = sys.argv[1] if len(sys.argv) > 1 else "/tmp/softbench-test-module"
# The smoke sweep's short episodes (coarse sheet, 1 s paths, 1 s of servoing).
SHORT = ["stop.duration=1", "object.surface_samples=300", "sim.dt=0.016666666666666666",
         "object.resolution=[7, 5, 2]", "desired_path.segments.0.duration=1",
         "initial_path.segments.0.duration=1", "desired_path.settle=0.2", "initial_path.settle=0.2"]
failures = []


def check(cond, what):
    print(("ok   " if cond else "FAIL ") + what, flush=True)
    if not cond:
        failures.append(what)


names = [n for n, _ in softbench.controllers()]
check("arap" in names and "python" in names, f"controllers() lists arap and python: {names}")
yaml = softbench.load_scenario("T2.3", set=["stop.duration=1"])
check("T2.3" in yaml and "duration: 1" in yaml, "load_scenario resolves a shipped name with overrides")


def env_episode(seed, steps=6):
    frames = []
    with softbench.Env("T2.3", seed=seed, set=SHORT) as env:
        obs = env.reset()
        frames.append((obs, None))
        info = env.info
        twist = np.tile([0.004, -0.002, 0.003, 0, 0, 0], (info["num_grippers"], 1))
        for _ in range(steps):
            obs, rmse, done, step_info = env.step(twist)
            frames.append((obs, rmse))
            if done:
                break
        try:
            env.step(np.zeros((info["num_grippers"] + 1, 6)))
            wrong = False
        except ValueError as e:
            wrong = "twists" in str(e)
    return frames, info, wrong


def same(a, b):
    if len(a) != len(b):
        return False
    for (oa, ra), (ob, rb) in zip(a, b):
        if ra != rb and not (ra is None and rb is None):
            return False
        for k in ("cloud", "depth", "X_WG"):
            if oa[k].shape != ob[k].shape or not np.array_equal(oa[k], ob[k]):
                return False
        if (oa["time"], oa["phase"]) != (ob["time"], ob["phase"]):
            return False
    return True


a, info, wrong = env_episode(1)
b, _, _ = env_episode(1)
c, _, _ = env_episode(2)
obs0 = a[0][0]
# The observation the first servo command acts on (the last frame before the servo phase).
check(obs0["phase"] in ("servo", "initial_settle") and obs0["cloud"].ndim == 2 and obs0["cloud"].shape[1] == 3
      and obs0["depth"].dtype == np.float32 and obs0["X_WG"].shape == (info["num_grippers"], 4, 4),
      f"Env.reset() gives the observation before servoing ({obs0['phase']}): cloud {obs0['cloud'].shape}, "
      f"depth {obs0['depth'].shape}")
check(a[1][0]["phase"] == "servo", "Env.step() observations are servo frames")
check(info["rest_cloud"].shape[1] == 3 and len(info["allowed"]) == 6, "Env.info holds rest_cloud N×3 and allowed")
check(len(a) > 3 and all(np.isfinite(r) for _, r in a[1:]), f"Env.step returns finite errors ({len(a) - 1} steps)")
check(same(a, b), "Env: the same seed twice gives identical observations and errors")
check(not same(a, c), "Env: another seed gives other observations (negative control)")
check(wrong, "Env.step with the wrong number of twists raises ValueError")

sys.path.insert(0, os.path.join(os.getcwd(), "examples", "python"))
import proportional  # noqa: E402

quiet = dict(plots=False, figures=False)
s = softbench.run_episode("T2.3", proportional.Controller({}), out=os.path.join(OUT, "object"), set=SHORT, **quiet)
check(s["status"] != "error" and s["steps"] > 0, f"run_episode(proportional object): {s['status']}, {s['steps']} steps")
check(os.path.exists(os.path.join(OUT, "object", "steps.csv")), "run_episode writes the results folder")
with open(os.path.join(OUT, "object", "scenario.resolved.yaml")) as f:
    resolved = f.read()
check("examples/python/proportional.py" in resolved and "Controller" in resolved,
      "scenario.resolved.yaml names the Python controller's script and class")
s = softbench.run_episode("T2.3", proportional.Controller, out=os.path.join(OUT, "class"), set=SHORT, **quiet)
check(s["status"] != "error", f"run_episode(proportional class): {s['status']}")


class Exploding:
    def act(self, t):
        raise KeyError("no twist today")


s = softbench.run_episode("T2.3", Exploding(), out=os.path.join(OUT, "raises"), set=SHORT, **quiet)
check(s["status"] == "error" and "Exploding" in s["message"] and "KeyError" in s["message"],
      f"a raising object: status {s['status']}: {s['message'].splitlines()[0] if s['message'] else ''}")

ticks = [0]
stop = threading.Event()


def count():
    while not stop.is_set():
        ticks[0] += 1


t = threading.Thread(target=count)
t.start()
s = softbench.run_episode("T2.3", "arap", out=os.path.join(OUT, "arap"), set=SHORT, **quiet)
stop.set()
t.join()
check(s["status"] != "error", f"run_episode(name 'arap'): {s['status']}")
check(ticks[0] > 1000, f"a Python thread ran during the episode (GIL released): {ticks[0]} ticks")

if failures:
    print(f"{len(failures)} failed", file=sys.stderr)
    sys.exit(1)
print("all passed")
