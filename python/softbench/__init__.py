"""softbench for Python: run shape-servoing episodes with a controller written in Python.

Two entry points (the same episodes, scenarios and results as the ``softbench`` CLI):

``run_episode(scenario, controller, out=None, seed=None, set=[])``
    The bench drives: it calls the controller's methods and writes the results folder
    (scenario.resolved.yaml, meta.json, steps.csv, summary.json, ...). Returns summary.json.

``Env(scenario, seed=None, set=[], out=None)``
    You drive: ``obs = env.reset()``, then ``obs, shape_rmse_m, done, info = env.step(twists)``
    until ``done``; ``env.close()`` returns summary.json (and writes the folder when ``out``).

A controller is any object with ``act(t)`` and, optionally, ``begin(info)``,
``on_grasp(grasp)``, ``observe(obs)``, ``on_desired_shape()``, ``on_servo_start()``. Frames
and units: world W (z up) [m], [rad], [s]; points are N×3 float64 arrays, poses 4×4 matrices,
twists G×6 rows [vx vy vz wx wy wz] in W (v of the gripper origin). ``controllers()`` lists
the registered C++ controllers; ``load_scenario(name)`` shows a resolved scenario.
"""
import os as _os

# Bit-stable, single-threaded software depth rendering (what the bench's scripts pin).
_os.environ.setdefault("GALLIUM_DRIVER", "llvmpipe")
_os.environ.setdefault("LP_NUM_THREADS", "0")

from . import _softbench  # noqa: E402

__all__ = ["run_episode", "Env", "load_scenario", "controllers", "episodes_available"]


def _sets(set):
    """--set overrides as a list of "key.path=value" (also accepts one string or a dict)."""
    if set is None:
        return []
    if isinstance(set, str):
        return [set]
    if isinstance(set, dict):
        return [f"{k}={_yaml_scalar(v)}" for k, v in set.items()]
    return [str(s) for s in set]


def _yaml_scalar(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_yaml_scalar(x) for x in v) + "]"
    return repr(v) if isinstance(v, float) else str(v)


def _seed(seed):
    return None if seed is None else int(seed)


def run_episode(scenario, controller, out=None, seed=None, set=(), plots=True, figures=True, timeout=0.0,
                verbose=False):
    """Runs one episode and returns its summary.json as a dict.

    scenario: a shipped name ("T2.1", see ``softbench list``) or a scenario file path.
    controller: a Python controller (an instance, or a class instantiated with the options dict
        ``controller.options``), or the name of a registered controller ("arap", see
        ``controllers()``).
    out: the results folder (default ``results/<scenario name>``, as the CLI).
    seed: the episode seed (default: the scenario's). set: overrides "key.path=value".
    plots/figures/timeout/verbose: as the CLI's --no-plots, --no-figures, --timeout, --verbose.
    The GIL is released while the episode runs; Python controller methods take it back.
    """
    return _softbench.run_episode(_os.fspath(scenario), controller, None if out is None else _os.fspath(out),
                                  _seed(seed), _sets(set), plots, figures, float(timeout), verbose)


class Env:
    """A step-wise episode: the caller is the controller.

    ``reset()`` runs the grasp, desired and initial phases and returns the first servo-phase
    observation; ``step(twists)`` applies one control frame (G×6 array, world frame) and returns
    ``(obs, shape_rmse_m, done, info)`` with ``info = {"status": "running" | final status}``;
    ``info`` (property) is the episode info dict; ``close()`` ends the episode and returns
    summary.json (writing the results folder when ``out`` is given). Usable as a context manager.
    """

    def __init__(self, scenario, seed=None, set=(), out=None):
        self._env = _softbench.Env(_os.fspath(scenario), _seed(seed), _sets(set),
                                   None if out is None else _os.fspath(out))

    def reset(self):
        return self._env.reset()

    def step(self, twists):
        return self._env.step(twists)

    @property
    def info(self):
        return self._env.info

    @property
    def scenario_yaml(self):
        """The resolved scenario (YAML text)."""
        return self._env.scenario_yaml

    def close(self):
        return self._env.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False


def load_scenario(name_or_file, set=()):
    """The resolved scenario (every default filled in) as YAML text."""
    return _softbench.load_scenario(_os.fspath(name_or_file), _sets(set))


def controllers():
    """The registered controllers as a list of (name, description)."""
    return _softbench.controllers()


def episodes_available():
    """True when the episode runner (engine, camera, tracker, servo) was built in."""
    return _softbench.episodes_available()
