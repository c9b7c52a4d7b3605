"""What changed between two versions of a ground-truth series (pure: engine containers in,
JSON-able dict out). Vectorised: a poseGT has hundreds of thousands of poses."""

from __future__ import annotations

import numpy as np

from groundtruth.parsing import KidnapSet, Parsed
from scoring.engine.data import Landmarks, Relations, Trajectory
from scoring.engine.se2 import wrap

# Coordinates are read from text with at most micrometre resolution: smaller differences are
# float noise, not amendments.
MOVED_TOLERANCE_M = 1e-9
# The diff lists at most this many moved corners one by one; the rest are counted.
MAX_LISTED = 500


def corners_diff(old: Landmarks, new: Landmarks) -> dict[str, object]:
    old_ids, new_ids = np.asarray(old.ids), np.asarray(new.ids)
    common, old_rows, new_rows = np.intersect1d(old_ids, new_ids, return_indices=True)
    shift = np.asarray(new.xy)[new_rows] - np.asarray(old.xy)[old_rows]
    distance = np.hypot(shift[:, 0], shift[:, 1])
    moved = np.flatnonzero(distance > MOVED_TOLERANCE_M)
    moved = moved[np.argsort(-distance[moved], kind="stable")]
    return {
        "kind": "corners",
        "added": np.setdiff1d(new_ids, old_ids).tolist(),
        "removed": np.setdiff1d(old_ids, new_ids).tolist(),
        "moved": [
            {
                "id": str(common[i]),
                "from": [float(v) for v in np.asarray(old.xy)[old_rows[i]]],
                "to": [float(v) for v in np.asarray(new.xy)[new_rows[i]]],
                "distance": float(distance[i]),
            }
            for i in moved[:MAX_LISTED]
        ],
        "moved_count": int(moved.size),
        "unchanged": int(common.size - moved.size),
    }


def poses_diff(old: Trajectory, new: Trajectory) -> dict[str, object]:
    common, old_rows, new_rows = np.intersect1d(
        np.asarray(old.t), np.asarray(new.t), return_indices=True
    )
    shift = np.asarray(new.xy)[new_rows] - np.asarray(old.xy)[old_rows]
    distance = np.hypot(shift[:, 0], shift[:, 1])
    turned = np.zeros(len(common))
    if old.theta is not None and new.theta is not None:
        turned = np.abs(wrap(np.asarray(new.theta)[new_rows] - np.asarray(old.theta)[old_rows]))
    changed = (distance > MOVED_TOLERANCE_M) | (turned > MOVED_TOLERANCE_M)
    return {
        "kind": "pose",
        "poses_before": len(old),
        "poses_after": len(new),
        "added": int(len(new) - common.size),
        "removed": int(len(old) - common.size),
        "changed": int(changed.sum()),
        "unchanged": int(common.size - changed.sum()),
        "max_displacement_m": float(distance.max()) if distance.size else 0.0,
        "mean_displacement_m": float(distance[changed].mean()) if changed.any() else 0.0,
        "max_rotation_rad": float(turned.max()) if turned.size else 0.0,
        "span_before": [float(old.t[0]), float(old.t[-1])],
        "span_after": [float(new.t[0]), float(new.t[-1])],
    }


def relations_diff(old: Relations, new: Relations) -> dict[str, object]:
    def keys(r: Relations) -> np.ndarray:
        return np.rec.fromarrays([np.asarray(r.t1), np.asarray(r.t2)]).astype(
            [("t1", "f8"), ("t2", "f8")]
        )

    old_keys, new_keys = keys(old), keys(new)
    common, old_rows, new_rows = np.intersect1d(old_keys, new_keys, return_indices=True)
    delta = np.asarray(new.delta)[new_rows] - np.asarray(old.delta)[old_rows]
    changed = np.any(np.abs(delta) > MOVED_TOLERANCE_M, axis=1)
    return {
        "kind": "relations",
        "relations_before": len(old),
        "relations_after": len(new),
        "added": int(len(new) - common.size),
        "removed": int(len(old) - common.size),
        "changed": int(changed.sum()),
    }


def kidnaps_diff(old: KidnapSet, new: KidnapSet) -> dict[str, object]:
    return {
        "kind": "kidnaps",
        "added": [float(t) for t in np.setdiff1d(new.t, old.t)],
        "removed": [float(t) for t in np.setdiff1d(old.t, new.t)],
    }


def diff(old: Parsed, new: Parsed) -> dict[str, object]:
    if isinstance(old, Landmarks) and isinstance(new, Landmarks):
        return corners_diff(old, new)
    if isinstance(old, Trajectory) and isinstance(new, Trajectory):
        return poses_diff(old, new)
    if isinstance(old, Relations) and isinstance(new, Relations):
        return relations_diff(old, new)
    if isinstance(old, KidnapSet) and isinstance(new, KidnapSet):
        return kidnaps_diff(old, new)
    raise TypeError(f"cannot compare {type(old).__name__} with {type(new).__name__}")
