"""A simulated BS map: features (item 10) and associations (item 11) for a list of corners."""

from __future__ import annotations

import numpy as np

from scoring.engine.align import RT
from scoring.engine.data import Associations, Landmarks, Origin
from scoring.engine.se2 import rotate

# Reconstructed features get ids from here on, so they never look like corner ids.
FEATURE_ID_BASE = 10_001


def features_for(
    corners: Landmarks,
    *,
    rt: RT,
    noise_m: float = 0.02,
    seed: int,
    missing: float = 0.1,
    extra: float = 0.05,
    n_associations: int | None = None,
) -> tuple[Landmarks, Associations]:
    """A BS map for `corners`: features (item 10) in the BS frame, and associations (item 11).

    rt: the BS's RT (GT ≈ rt(BS), rt.scale included): features are the corners moved into the
    BS frame by its inverse. noise_m: standard deviation of each of x and y of a feature, in
    metres of the GT. missing: share of corners not reconstructed; extra: spurious features
    (no corner), as a share of the corners, anywhere in the corners' bounding box.
    n_associations: how many reconstructed corners to associate (all when None).
    Feature ids start at FEATURE_ID_BASE in an order unrelated to the corners', and the
    features file order is shuffled.
    """
    if not (0.0 <= missing < 1.0 and extra >= 0.0 and noise_m >= 0.0):
        raise ValueError("missing must be in [0, 1), extra and noise_m non-negative")
    rng = np.random.default_rng(seed)
    k = len(corners)
    found = np.sort(rng.choice(k, size=k - round(missing * k), replace=False))
    gt_xy = corners.xy[found] + noise_m * rng.standard_normal((len(found), 2))
    low, high = corners.xy.min(axis=0), corners.xy.max(axis=0)
    spurious = rng.uniform(low, high, size=(round(extra * k), 2))
    in_gt = np.concatenate([gt_xy, spurious])
    in_bs = rotate((in_gt - np.array([rt.x, rt.y])) / rt.scale, -rt.theta)
    ids = FEATURE_ID_BASE + rng.permutation(len(in_bs))
    count = len(found) if n_associations is None else n_associations
    if not 0 <= count <= len(found):
        raise ValueError(f"n_associations must be in 0..{len(found)} (the corners reconstructed)")
    chosen = rng.choice(len(found), size=count, replace=False)
    order = rng.permutation(len(in_bs))
    features = Landmarks(
        ids=ids[order], xy=in_bs[order], origin=Origin(name=f"synthetic features (seed {seed})")
    )
    associations = Associations(
        gt_ids=corners.ids[found[chosen]],
        rec_ids=ids[chosen],
        origin=Origin(name=f"synthetic associations (seed {seed})"),
    )
    return features, associations
