"""Hypothesis strategies and small builders shared by the engine tests."""

import numpy as np
from hypothesis import strategies as st

from scoring.engine.data import Trajectory

finite = st.floats(min_value=-1e3, max_value=1e3, allow_nan=False, allow_infinity=False)
angle = st.floats(min_value=-10.0, max_value=10.0, allow_nan=False, allow_infinity=False)
rigid = st.tuples(finite, finite, angle)  # (x, y, theta): a rigid motion of the plane


def poses(n: int, seed: int) -> np.ndarray:
    """(n, 3) random poses: a random walk, so they look like a trajectory."""
    rng = np.random.default_rng(seed)
    xy = np.cumsum(rng.normal(0.0, 1.0, (n, 2)), axis=0)
    theta = np.cumsum(rng.normal(0.0, 0.3, n))
    return np.column_stack([xy, theta])


def trajectory(t: np.ndarray, poses: np.ndarray, name: str = "traj.csv") -> Trajectory:
    from scoring.engine.data import Origin
    from scoring.engine.se2 import wrap

    return Trajectory(t=t, xy=poses[:, :2], theta=wrap(poses[:, 2]), origin=Origin(name))
