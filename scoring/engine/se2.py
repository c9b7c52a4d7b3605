"""SE(2) algebra on arrays of poses.

A pose is `(x, y, theta)`: metres, metres, radians. Functions take (N, 3) arrays, or (3,)
for a single pose, broadcast like numpy, return new arrays and never change their inputs.
Angles come out wrapped to (-pi, pi].
"""

from __future__ import annotations

import numpy as np


def wrap(angle: np.ndarray | float) -> np.ndarray:
    """Angles wrapped to (-pi, pi]: pi stays pi, -pi becomes pi.

    Angles already inside are returned bit for bit (the modulo would round them).
    """
    angle = np.asarray(angle, dtype=np.float64)
    outside = ~((angle > -np.pi) & (angle <= np.pi))
    result = np.array(angle, dtype=np.float64)  # a copy: the caller's array is never changed
    if result.ndim == 0:
        return np.asarray(np.pi - np.mod(np.pi - result, 2.0 * np.pi)) if outside else result
    # The modulo only where it is needed: most angles a trajectory holds are inside already.
    if outside.any():
        result[outside] = np.pi - np.mod(np.pi - angle[outside], 2.0 * np.pi)
    return result


def compose(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a ⊕ b: the pose b, given in the frame of a, expressed in a's parent frame. (N, 3)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    cos, sin = np.cos(a[..., 2]), np.sin(a[..., 2])
    x = a[..., 0] + cos * b[..., 0] - sin * b[..., 1]
    y = a[..., 1] + sin * b[..., 0] + cos * b[..., 1]
    return np.stack([x, y, wrap(a[..., 2] + b[..., 2])], axis=-1)


def inverse(a: np.ndarray) -> np.ndarray:
    """a⁻¹, so that compose(a, inverse(a)) is the identity. (N, 3)."""
    a = np.asarray(a, dtype=np.float64)
    cos, sin = np.cos(a[..., 2]), np.sin(a[..., 2])
    x = -cos * a[..., 0] - sin * a[..., 1]
    y = sin * a[..., 0] - cos * a[..., 1]
    return np.stack([x, y, wrap(-a[..., 2])], axis=-1)


def relative(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """a⁻¹ ⊕ b: the motion from pose a to pose b, in the frame of a. (N, 3)."""
    return compose(inverse(a), b)


def rotate(xy: np.ndarray, theta: np.ndarray | float) -> np.ndarray:
    """Points (N, 2) rotated by theta (radians, scalar or (N,)) about the origin."""
    xy = np.asarray(xy, dtype=np.float64)
    cos, sin = np.cos(theta), np.sin(theta)
    return np.stack(
        [cos * xy[..., 0] - sin * xy[..., 1], sin * xy[..., 0] + cos * xy[..., 1]], axis=-1
    )
