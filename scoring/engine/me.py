"""ME, the Mapping Error (D4.1; recommended).

Over all k unordered pairs of associations: D^GT between the two mappingGT corners, D between
their reconstructed features, N = (D − D^GT)/D^GT; ME = stats(N). ME needs no alignment. For
BSs that cannot know the scale (monocular), the scale is first fitted from the mappingGT: the
least-squares similarity of the associated features onto their corners (the same fit as
`align`), so that `scale` means here what it means everywhere (GT ≈ scale·R·p + t).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import cached_property

import numpy as np

from scoring.engine.align import ScaleMode, associated_points, fit_points
from scoring.engine.data import Associations, Landmarks
from scoring.engine.errors import MeasureError
from scoring.engine.stats import Stats, stats


@dataclass(frozen=True, eq=False)
class MEResult:
    """ME over k = n(n−1)/2 pairs of n associations.

    Per-pair arrays, (k,): gt_a, gt_b (corner ids of the pair), d_gt and d (m), normalized (N).
    gt_ids: (n,) the associations' corner ids, in order; the pairs are its upper triangle
    (`np.triu_indices(n, k=1)`), as the distances are.
    """

    normalized: Stats
    pairs: int
    associations: int
    scale: float
    gt_ids: np.ndarray
    d_gt: np.ndarray
    d: np.ndarray
    normalized_values: np.ndarray

    # The pairs' ids are text: at 2,000 associations two gathers of 2M ids were 80 MB and
    # 50 ms of every ME (the score needs none of them). Made when first asked for (a chart,
    # the per-pair file), then kept.
    @cached_property
    def gt_a(self) -> np.ndarray:
        return self._pair_ids(0)

    @cached_property
    def gt_b(self) -> np.ndarray:
        return self._pair_ids(1)

    def _pair_ids(self, side: int) -> np.ndarray:
        ids = self.gt_ids[np.triu_indices(len(self.gt_ids), k=1)[side]]
        ids.setflags(write=False)
        return ids

    @property
    def vector(self) -> tuple[float, float | None, float | None, float | None]:
        return self.normalized.vector

    def summary(self) -> dict[str, object]:
        """The JSON `python -m scoring me` prints."""
        return {
            "normalized": self.normalized.to_dict(),
            "pairs": self.pairs,
            "associations": self.associations,
            "scale": self.scale,
        }


def me(
    features: Landmarks,
    corners: Landmarks,
    associations: Associations,
    *,
    scale: ScaleMode = ScaleMode.KNOWN,
) -> MEResult:
    """ME of a BS map (features, item 10) against mappingGT corners through item 11."""
    if len(associations) < 2:
        raise MeasureError(
            f"ME needs at least 2 associations, found {len(associations)}", file=associations.name
        )
    feature_xy, corner_xy = associated_points(features, corners, associations)
    factor = 1.0
    if scale is ScaleMode.UNKNOWN:
        factor = fit_points(feature_xy, corner_xy, scale=ScaleMode.UNKNOWN).rt.scale
    a, b = np.triu_indices(len(associations), k=1)
    # As complex numbers a distance is one subtraction and one abs: 4× faster than np.hypot
    # on the 2M pairs of 2,000 associations.
    corner_z = corner_xy[:, 0] + 1j * corner_xy[:, 1]
    feature_z = feature_xy[:, 0] + 1j * feature_xy[:, 1]
    d_gt = np.abs(corner_z[a] - corner_z[b])
    d = factor * np.abs(feature_z[a] - feature_z[b])
    coincident = np.flatnonzero(d_gt == 0.0)
    if coincident.size:
        pair = int(coincident[0])
        raise MeasureError(
            f"corners {associations.gt_ids[a[pair]]} and {associations.gt_ids[b[pair]]} of "
            f"{corners.name} coincide: their distance cannot normalise an error",
            file=associations.name,
        )
    normalized = (d - d_gt) / d_gt
    return MEResult(
        normalized=stats(normalized, what="normalized distance differences"),
        pairs=len(normalized),
        associations=len(associations),
        scale=factor,
        gt_ids=associations.gt_ids,
        d_gt=d_gt,
        d=d,
        normalized_values=normalized,
    )
