"""Python controllers that misbehave in act(), one way each (containment tests: every one must
end the episode with status error and a message naming the controller and the problem).

    --set controller.script=tests/python/bad_controllers.py --set controller.class=NAME
"""
import time

import numpy as np


class _Zeros:
    def __init__(self, options):
        self.options = options
        self.g = 0

    def begin(self, info):
        self.g = info["num_grippers"]

    def zeros(self, extra=0):
        return np.zeros((self.g + extra, 6))


def _divide(x):
    return x / 0


class Raises(_Zeros):
    def act(self, t):
        _divide(1)
        return self.zeros()


class NanTwist(_Zeros):
    def act(self, t):
        twists = self.zeros()
        twists[0, 0] = np.nan
        return twists


class WrongCount(_Zeros):
    def act(self, t):
        return self.zeros(extra=1)


class Sleeps(_Zeros):
    """Blocks in C (time.sleep) for options sleep_s (default 2 s): run with a smaller timeout_s."""

    def act(self, t):
        time.sleep(float(self.options.get("sleep_s", 2.0)))
        return self.zeros()
