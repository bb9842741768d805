"""A model-free proportional shape-servoing controller on the camera cloud.

At on_desired_shape() it keeps the cloud it saw as the target. In the servo phase, for each
gripper it takes the current cloud points near the gripper, matches them to the target cloud by
nearest neighbours and fits the rigid motion (R, t) that moves them onto their matches (a few
ICP iterations, Kabsch). The gripper is then commanded toward that motion:

    v = gain * (R o + t - o)        (o: gripper origin, world frame)   [m/s]
    w = gain * rotvec(R)                                                [rad/s]

saturated at max_linear_speed / max_angular_speed and masked by the task's allowed components.
It needs no object model, lattice or Jacobian: a baseline, not the paper's method.

Run it:
    ./build/bench/softbench run T2.1 --set controller.name=python \\
        --set controller.script=examples/python/proportional.py
or from Python:
    import softbench, proportional
    softbench.run_episode("T2.1", proportional.Controller({}), out="results/t21-py")

Options (controller.options.KEY): gain [1/s], radius_m [m], max_linear_speed [m/s],
max_angular_speed [rad/s], target_points and region_points (subsample sizes), icp_iterations.
"""
import numpy as np

try:  # a k-d tree when SciPy is installed (python3-scipy); NumPy brute force otherwise
    from scipy.spatial import cKDTree
except ImportError:
    cKDTree = None


class NearestNeighbours:
    """Index of the nearest target point (rows of a K×3 array) for each query point."""

    def __init__(self, target):
        self.target = target
        self.tree = cKDTree(target) if cKDTree is not None else None
        self.sq = np.einsum("ij,ij->i", target, target)

    def __call__(self, a, chunk=512):
        if self.tree is not None:
            return self.tree.query(a)[1]
        idx = np.empty(len(a), dtype=np.int64)
        for s in range(0, len(a), chunk):
            idx[s:s + chunk] = np.argmin(self.sq[None, :] - 2.0 * a[s:s + chunk] @ self.target.T, axis=1)
        return idx


def kabsch(p, q):
    """Rigid (R, t) minimising sum |R p_i + t - q_i|² (rows are points)."""
    cp, cq = p.mean(axis=0), q.mean(axis=0)
    u, _, vt = np.linalg.svd((p - cp).T @ (q - cq))
    d = np.sign(np.linalg.det(vt.T @ u.T))
    R = vt.T @ np.diag([1.0, 1.0, d]) @ u.T
    return R, cq - R @ cp


def rotvec(R):
    """Rotation vector (axis × angle) of a rotation matrix."""
    angle = np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0))
    axis = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    s = np.sin(angle)
    if s < 1e-9:
        return 0.5 * axis  # small angle: R ≈ I + [w]×
    return axis * (angle / (2.0 * s))


def saturate(x, limit):
    n = np.linalg.norm(x)
    return x if n <= limit else x * (limit / n)


class Controller:
    def __init__(self, options):
        self.gain = float(options.get("gain", 1.0))
        self.radius = float(options.get("radius_m", 0.06))
        self.max_v = float(options.get("max_linear_speed", 0.05))
        self.max_w = float(options.get("max_angular_speed", 0.5))
        self.target_points = int(options.get("target_points", 3000))
        self.region_points = int(options.get("region_points", 300))
        self.iterations = int(options.get("icp_iterations", 4))
        self.cloud = None
        self.target = None

    def begin(self, info):
        self.num_grippers = info["num_grippers"]
        self.allowed = np.asarray(info["allowed"], dtype=float)
        self.rng = np.random.default_rng(info["seed"])

    def observe(self, obs):
        if len(obs["cloud"]):
            self.cloud = obs["cloud"]
        self.X_WG = obs["X_WG"]
        if obs["phase"] != "servo" or self.target is None or self.cloud is None:
            return None
        # Own estimate of the error: RMS nearest-neighbour distance to the target (a sample).
        sample = self._sample(self.cloud, 500)
        d = sample - self.target[self.nearest(sample)]
        rms = float(np.sqrt(np.mean(np.einsum("ij,ij->i", d, d))))
        return {"estimate": rms, "diagnostics": {"nn_rms_m": rms}}

    def on_desired_shape(self):
        if self.cloud is None:
            raise RuntimeError("no cloud observed before the desired shape")
        self.target = self._sample(self.cloud, self.target_points)
        self.nearest = NearestNeighbours(self.target)

    def act(self, t):
        twists = np.zeros((self.num_grippers, 6))
        if self.cloud is None or self.target is None:
            return twists
        for g in range(self.num_grippers):
            o = self.X_WG[g][:3, 3]
            dist = np.linalg.norm(self.cloud - o, axis=1)
            near = self.cloud[dist < self.radius]
            if len(near) < 10:  # nothing seen at the gripper: its nearest points
                near = self.cloud[np.argsort(dist)[:30]]
            near = self._sample(near, self.region_points)
            R, tr = np.eye(3), np.zeros(3)
            for _ in range(self.iterations):
                moved = near @ R.T + tr
                R, tr = kabsch(near, self.target[self.nearest(moved)])
            v = saturate(self.gain * (R @ o + tr - o), self.max_v)
            w = saturate(self.gain * rotvec(R), self.max_w)
            twists[g] = np.concatenate([v, w]) * self.allowed
        return twists

    def _sample(self, points, n):
        if len(points) <= n:
            return points
        return points[self.rng.choice(len(points), n, replace=False)]
