"""The cheapest possible Python controllers: the per-frame cost of the Python seam itself."""
import numpy as np


class ActOnly:
    """No observe(): the bench then skips building the observation dict."""

    def __init__(self, options):
        self.zeros = None

    def begin(self, info):
        self.zeros = np.zeros((info["num_grippers"], 6))

    def act(self, t):
        return self.zeros


class Trivial(ActOnly):
    def observe(self, obs):
        return None
