"""Test controllers for PyController's conversions and call contract (test_py_controller.cpp)."""
import numpy as np


class Recorder:
    """Records every call and what it received; replies with what `reply` says."""

    def __init__(self, options):
        self.options = dict(options)
        self.calls = []
        self.info = self.grasp = self.obs = None
        self.reply_observe = None
        self.reply_act = None

    def begin(self, info):
        self.calls.append("begin")
        self.info = info

    def on_grasp(self, grasp):
        self.calls.append("on_grasp")
        self.grasp = grasp

    def observe(self, obs):
        self.calls.append("observe")
        self.obs = obs
        return self.reply_observe

    def on_desired_shape(self):
        self.calls.append("on_desired_shape")

    def on_servo_start(self):
        self.calls.append("on_servo_start")

    def act(self, t):
        self.calls.append("act")
        if self.reply_act is not None:
            return self.reply_act
        g = self.info["num_grippers"]
        return np.arange(6 * g, dtype=float).reshape(g, 6) * 0.01


class WithInfo:
    """__init__(info, options): instantiated at begin."""

    def __init__(self, info, options):
        self.g = info["num_grippers"]
        self.gain = options.get("gain", 1.0)

    def act(self, t):
        return [[self.gain] * 6 for _ in range(self.g)]


class ActOnly:
    def __init__(self, options):
        pass

    def act(self, t):
        return np.zeros((2, 6))


class NoAct:
    def __init__(self, options):
        pass


class BadInit:
    def __init__(self, options):
        raise ValueError("gain must be positive")


class Busy:
    """Spins in pure Python past the limit: the watchdog interrupts it."""

    def __init__(self, options):
        pass

    def act(self, t):
        while True:
            pass
