"""Map helpers D4.1 asks for: turn a BS's walls into "reconstructed corners".

The mappingGT is a list of corners, "the intersections between two non-parallel segments in
the birds-eye view" (D4.1, "Definition of features"). A BS whose map is not corner based
derives its corners with these steps:

- 3D segment maps: project the segments' 3D extrema on the floor (`read_segments` drops z),
  then intersect the support lines of adjacent segments (`corners_from_segments`);
- 3D point and grid maps: project the points on the floor, cluster them into walls (a human
  does this), fit the support line of each wall (`fit_line`) and intersect the lines of
  consecutive walls (`corners_from_clusters`).

`corners_text` writes the corners as an `id x y` file that `read_landmarks` reads back.

Units: metres for coordinates and distances, degrees for the angle options (a human types
them), radians nowhere. Angles between lines are undirected, in [0, 90] degrees.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.spatial import KDTree

from scoring.engine.data import Landmarks, Origin, Segments, frozen_array
from scoring.engine.errors import MeasureError

# Two lines are parallel for `intersect_lines` when the sine of the angle between them is
# below this. Where float64 rounding starts to matter: the intersection of two lines a metre
# apart at this angle lies 1e6 km away, and no corner of a building is that.
PARALLEL_SIN_TOLERANCE = 1e-9

# A support line needs points spread along one direction. Points spread less than this share
# of their own size (or of their distance to the origin) coincide for the fit; points whose
# scatter differs along its two axes by less than this share have no dominant direction.
_DEGENERATE_SHARE = 1e-12

# The bounds of `corners_from_segments`, so that one request costs seconds and megabytes, not
# minutes and gigabytes: pairs of ends within the tolerance grow with the square of the walls
# (1,000 random walls at a 1,000 km tolerance are 500,000 pairs). A building's map has hundreds
# of walls and corners, RAWSEEDS' largest mappingGT about a hundred corners. The page lists
# every corner: rendering 10,000 rows took 4 s, so 5,000 keeps the worst answer near 2 s.
MAX_SEGMENTS = 10_000
MAX_CORNERS = 5_000
# Walls meet within centimetres to a metre (D4.1's default is 0.5 m); beyond 10 m an "adjacent"
# pair no longer says anything about a corner.
MAX_TOLERANCE_M = 10.0
# Below a degree, the intersection of two near-parallel walls a metre apart lies ~60 m away:
# no longer a corner of theirs.
MIN_ANGLE_FLOOR_DEG = 1.0


@dataclass(frozen=True, eq=False)
class Line:
    """A total-least-squares support line.

    point: (2,) metres, the centroid of the fitted points (the line passes through it).
    direction: (2,) unit vector along the line, oriented with x > 0 (or straight up, (0, 1),
    for a vertical line) so that a line has one representation.
    normal: (2,) unit vector, direction rotated by +90°.
    residual_rms: metres, the RMS perpendicular distance of the points to the line.
    n: how many points were fitted.
    """

    point: np.ndarray
    direction: np.ndarray
    normal: np.ndarray
    residual_rms: float
    n: int

    def __post_init__(self) -> None:
        object.__setattr__(self, "point", frozen_array(self.point, ndim=1))
        object.__setattr__(self, "direction", frozen_array(self.direction, ndim=1))
        object.__setattr__(self, "normal", frozen_array(self.normal, ndim=1))

    def to_dict(self) -> dict[str, object]:
        return {
            "point": [float(v) for v in self.point],
            "direction": [float(v) for v in self.direction],
            "residual_rms": self.residual_rms,
            "n": self.n,
        }


def _fit_lines(
    points: np.ndarray, group: np.ndarray, count: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """Support lines of `count` groups of points at once, from per-group moments.

    points: (N, 2) metres; group: (N,) int in [0, count), every group non-empty.
    Returns centroids (C, 2), directions (C, 2), residual RMS (C,), sizes (C,) and two (C,)
    bool masks: groups whose points coincide, groups with no dominant direction.
    """
    sizes = np.bincount(group, minlength=count)
    centroid = np.column_stack(
        [np.bincount(group, weights=points[:, k], minlength=count) / sizes for k in (0, 1)]
    )
    # Second moments about each group's own centroid (two passes), not raw sums of squares:
    # map coordinates are large next to a wall's thickness, and x² − x̄² would cancel.
    centred = points - centroid[group]
    sxx = np.bincount(group, weights=centred[:, 0] ** 2, minlength=count) / sizes
    syy = np.bincount(group, weights=centred[:, 1] ** 2, minlength=count) / sizes
    sxy = np.bincount(group, weights=centred[:, 0] * centred[:, 1], minlength=count) / sizes
    # The scatter's major axis in closed form; atan2 ∈ (−π, π] gives an angle in (−π/2, π/2],
    # i.e. a direction with x > 0 or exactly (0, 1): the orientation `Line` documents.
    angle = 0.5 * np.arctan2(2.0 * sxy, sxx - syy)
    direction = np.column_stack([np.cos(angle), np.sin(angle)])
    normal = np.column_stack([-direction[:, 1], direction[:, 0]])
    distance = np.sum(centred * normal[group], axis=1)
    residual = np.sqrt(np.bincount(group, weights=distance**2, minlength=count) / sizes)

    spread = sxx + syy  # mean squared distance to the centroid, metres²
    anisotropy = np.hypot(sxx - syy, 2.0 * sxy)  # λ_major − λ_minor of the scatter
    size = np.maximum(np.abs(centroid).max(axis=1), 1.0)  # metres; a metre at the origin
    coincident = np.sqrt(spread) <= _DEGENERATE_SHARE * size
    isotropic = ~coincident & (anisotropy <= _DEGENERATE_SHARE * spread)
    return centroid, direction, residual, sizes, coincident, isotropic


def fit_line(points: np.ndarray) -> Line:
    """Total-least-squares support line of (N, 2) points in metres, N ≥ 2.

    Minimises the sum of squared perpendicular distances (not of y residuals: walls can be
    vertical). Refuses (MeasureError) fewer than 2 points, coincident points, and points with
    no dominant direction (a scatter equal along every axis, such as a square's 4 corners).
    """
    xy = np.asarray(points, dtype=np.float64)
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise ValueError(f"points must have shape (N, 2), got {xy.shape}")
    if len(xy) < 2:
        raise MeasureError(f"a support line needs at least 2 points, got {len(xy)}")
    if not np.isfinite(xy).all():
        raise MeasureError("the points of a support line must be finite numbers")
    centroid, direction, residual, _, coincident, isotropic = _fit_lines(
        xy, np.zeros(len(xy), dtype=np.intp), 1
    )
    if coincident[0]:
        raise MeasureError(f"all the {len(xy)} points coincide: they have no support line")
    if isotropic[0]:
        raise MeasureError(f"the {len(xy)} points have no dominant direction: no support line")
    return _line(centroid[0], direction[0], float(residual[0]), len(xy))


def _line(point: np.ndarray, direction: np.ndarray, residual: float, n: int) -> Line:
    normal = np.array([-direction[1], direction[0]])
    return Line(point=point, direction=direction, normal=normal, residual_rms=residual, n=n)


def intersect_lines(
    point_a: np.ndarray,
    direction_a: np.ndarray,
    point_b: np.ndarray,
    direction_b: np.ndarray,
    *,
    parallel_sin: float = PARALLEL_SIN_TOLERANCE,
) -> np.ndarray:
    """Intersections of K pairs of lines, each line a point and a direction.

    point_a, direction_a, point_b, direction_b: (K, 2) arrays (or (2,), broadcast), metres;
    directions need not be unit, only non-zero. Returns (K, 2) metres (or (2,) when every
    input is (2,)). A pair whose lines are parallel (or coincide, or has a zero direction)
    has no single intersection and gives a NaN row: parallel means that the sine of the
    angle between the two directions is below `parallel_sin` (PARALLEL_SIN_TOLERANCE, 1e-9).
    """
    pa, da, pb, db = np.broadcast_arrays(
        *(np.asarray(v, dtype=np.float64) for v in (point_a, direction_a, point_b, direction_b))
    )
    if pa.shape[-1] != 2:
        raise ValueError(f"points and directions must end in 2 coordinates, got {pa.shape}")
    cross = da[..., 0] * db[..., 1] - da[..., 1] * db[..., 0]
    scale = np.hypot(da[..., 0], da[..., 1]) * np.hypot(db[..., 0], db[..., 1])
    # Written as a product, not a division by `scale`: zero directions stay out of the test.
    crossing = np.abs(cross) >= parallel_sin * scale
    crossing &= scale > 0
    gap = pb - pa
    # pa + t·da = pb + s·db  ⇒  t = (gap × db) / (da × db).
    t = np.divide(
        gap[..., 0] * db[..., 1] - gap[..., 1] * db[..., 0],
        cross,
        out=np.full(cross.shape, np.nan),
        where=crossing,
    )
    return pa + t[..., None] * da


def _undirected_angle_deg(da: np.ndarray, db: np.ndarray) -> np.ndarray:
    """(K,) degrees in [0, 90] between the lines of (K, 2) directions (not unit, non-zero)."""
    cross = da[:, 0] * db[:, 1] - da[:, 1] * db[:, 0]
    dot = np.sum(da * db, axis=1)
    # atan2 of |sin| and |cos| is accurate at every angle, unlike arcsin or arccos alone.
    return np.degrees(np.arctan2(np.abs(cross), np.abs(dot)))


def _check_min_angle(min_angle_deg: float) -> float:
    value = float(min_angle_deg)
    if not 0.0 < value <= 90.0:
        raise ValueError(f"min_angle_deg must be in (0, 90] degrees, got {min_angle_deg}")
    return value


def _check_candidates(
    tree: KDTree, tolerance: float, count: int, max_corners: int, name: str
) -> None:
    """Refuse ends that could make more than `max_corners` corners, before listing any pair.

    A dual-tree count adds up whole boxes of ends within the tolerance without listing their
    pairs, so its cost stays near linear however many pairs there are. A pair of segments has
    up to 4 pairs of close ends and a segment's own two ends may be close (one pair each):
    more end pairs than 4·max_corners + count means more than max_corners adjacent pairs of
    segments, each a corner unless parallel. Past this check the pairs listed are bounded.
    """
    ordered = int(tree.count_neighbors(tree, tolerance))  # every end counts itself once
    end_pairs = (ordered - tree.n) // 2
    limit = 4 * max_corners + count
    if end_pairs > limit:
        raise MeasureError(
            f"{end_pairs} pairs of segment ends lie within {tolerance:g} m of each other, "
            f"which can make more than the limit of {max_corners} corners: "
            "lower the tolerance",
            file=name,
        )


@dataclass(frozen=True, eq=False)
class CornersResult:
    """Corners reconstructed from a segment map.

    corners: Landmarks with ids 1..K, in the order of segment_pairs.
    segment_pairs: (K, 2) int64, 0-based rows (i < j) of the two segments of each corner,
    sorted by i then j. angles_deg: (K,) degrees in [0, 90] between the two segments.
    adjacent_pairs: how many pairs of segments have ends within `tolerance`.
    skipped_pairs: (M, 2) int64, the adjacent pairs closer than `min_angle_deg` to parallel.
    """

    corners: Landmarks
    segment_pairs: np.ndarray
    angles_deg: np.ndarray
    tolerance: float
    min_angle_deg: float
    adjacent_pairs: int
    skipped_pairs: np.ndarray
    segments: Segments

    def __post_init__(self) -> None:
        for name in ("segment_pairs", "skipped_pairs"):
            object.__setattr__(
                self, name, frozen_array(getattr(self, name), dtype=np.int64, ndim=2)
            )
        object.__setattr__(self, "angles_deg", frozen_array(self.angles_deg, ndim=1))

    def __len__(self) -> int:
        return len(self.corners)

    def summary(self) -> dict[str, object]:
        """The JSON the portal shows: every corner with the segments (rows and lines) it joins."""
        line_of = self.segments.origin.line_of
        corners = [
            {
                "id": int(corner_id),
                "x": float(x),
                "y": float(y),
                "segments": [int(i), int(j)],
                "lines": [line_of(int(i)), line_of(int(j))],
                "angle_deg": float(angle),
            }
            for corner_id, (x, y), (i, j), angle in zip(
                self.corners.ids, self.corners.xy, self.segment_pairs, self.angles_deg, strict=True
            )
        ]
        return {
            "corners": corners,
            "n": len(self.corners),
            "tolerance": self.tolerance,
            "min_angle_deg": self.min_angle_deg,
            "adjacent_pairs": self.adjacent_pairs,
            "skipped_parallel": self.skipped_pairs.tolist(),
        }


def corners_from_segments(
    segments: Segments,
    *,
    tolerance: float = 0.5,
    min_angle_deg: float = 20.0,
    max_segments: int = MAX_SEGMENTS,
    max_corners: int = MAX_CORNERS,
) -> CornersResult:
    """D4.1's corners of a 3D segment map, once projected on the floor (`read_segments`).

    Two segments are adjacent when an end of one lies within `tolerance` metres of an end of
    the other (distance ≤ tolerance). Each adjacent pair whose directions differ by at least
    `min_angle_deg` degrees gives one corner: the intersection of the two support lines (a
    corner is the intersection of two non-parallel segments, D4.1). The corner is that of the
    lines, not of the drawn ends: a BS's walls seldom meet exactly.

    A wall split into collinear pieces meeting another wall gives one corner per piece, all at
    the same place; they are kept, one per pair, so that every corner names its segments.

    Refused (MeasureError) before any pair is built: more than `max_segments` segments, a
    tolerance above MAX_TOLERANCE_M, a min angle below MIN_ANGLE_FLOOR_DEG, and ends so close
    together that they could make more than `max_corners` corners; and, once the corners are
    known, more than `max_corners` of them. The offline command line can raise both counts.
    """
    tolerance, min_angle_deg = _check_bounds(segments, tolerance, min_angle_deg, max_segments)
    ends = segments.ends
    direction = _segment_directions(segments)
    pairs = _adjacent_pairs(ends, tolerance, max_corners, segments.name)
    angles = _undirected_angle_deg(direction[pairs[:, 0]], direction[pairs[:, 1]])
    keep = angles >= min_angle_deg
    kept = pairs[keep]
    if len(kept) > max_corners:
        raise MeasureError(
            f"{len(kept)} corners is above the limit of {max_corners} corners: "
            "lower the tolerance or raise the min angle",
            file=segments.name,
        )
    xy = intersect_lines(
        ends[kept[:, 0], 0], direction[kept[:, 0]], ends[kept[:, 1], 0], direction[kept[:, 1]]
    ).reshape(-1, 2)
    corners = Landmarks(
        ids=np.arange(1, len(kept) + 1),
        xy=xy,
        origin=Origin(name=f"corners from {segments.name}"),
    )
    return CornersResult(
        corners=corners,
        segment_pairs=kept,
        angles_deg=angles[keep],
        tolerance=tolerance,
        min_angle_deg=min_angle_deg,
        adjacent_pairs=len(pairs),
        skipped_pairs=pairs[~keep],
        segments=segments,
    )


def _check_bounds(
    segments: Segments, tolerance: float, min_angle_deg: float, max_segments: int
) -> tuple[float, float]:
    """The tolerance (m) and min angle (degrees) as floats, once they and the segments'
    count are inside the bounds of one request."""
    tolerance = float(tolerance)
    if not (np.isfinite(tolerance) and tolerance >= 0.0):
        raise ValueError(f"tolerance must be a finite distance ≥ 0 m, got {tolerance}")
    min_angle_deg = _check_min_angle(min_angle_deg)
    if tolerance > MAX_TOLERANCE_M:
        raise MeasureError(
            f"the tolerance {tolerance:g} m is above the limit of {MAX_TOLERANCE_M:g} m",
            file=segments.name,
        )
    if min_angle_deg < MIN_ANGLE_FLOOR_DEG:
        raise MeasureError(
            f"the min angle {min_angle_deg:g}° is below the limit of {MIN_ANGLE_FLOOR_DEG:g}°",
            file=segments.name,
        )
    if len(segments.ends) > max_segments:
        raise MeasureError(
            f"{len(segments.ends)} segments is above the limit of {max_segments} segments",
            file=segments.name,
        )
    return tolerance, min_angle_deg


def _segment_directions(segments: Segments) -> np.ndarray:
    """(N, 2) metres, end minus start of each segment, once every segment has finite ends
    and a length on the floor."""
    ends = segments.ends
    if ends.shape[1:] != (2, 2):
        raise ValueError(f"segment ends must have shape (N, 2, 2), got {ends.shape}")
    if not np.isfinite(ends).all():
        row = int(np.flatnonzero(~np.isfinite(ends).all(axis=(1, 2)))[0])
        raise MeasureError(
            "a segment end is not a finite number",
            file=segments.name,
            line=segments.origin.line_of(row),
        )
    direction = ends[:, 1] - ends[:, 0]
    # hypot, not a sum of squares: that underflows to zero for tiny but real lengths.
    degenerate = np.flatnonzero(np.hypot(direction[:, 0], direction[:, 1]) == 0.0)
    if degenerate.size:
        row = int(degenerate[0])
        raise MeasureError(
            "the segment has zero length on the floor: it has no support line",
            file=segments.name,
            line=segments.origin.line_of(row),
        )
    return direction


def _adjacent_pairs(ends: np.ndarray, tolerance: float, max_corners: int, name: str) -> np.ndarray:
    """(P, 2) int64, the rows (i < j) of the segments with ends within `tolerance`, sorted."""
    # All end pairs within the tolerance at once: a k-d tree finds them without the (2N)²
    # distance matrix. End e belongs to segment e // 2.
    flat = ends.reshape(-1, 2)
    close = np.empty((0, 2), dtype=np.intp)
    if len(flat):
        tree = KDTree(flat)
        _check_candidates(tree, tolerance, len(ends), max_corners, name)
        close = tree.query_pairs(tolerance, output_type="ndarray").reshape(-1, 2)
    pairs = close // 2
    pairs = pairs[pairs[:, 0] != pairs[:, 1]]  # the two ends of one short segment
    pairs = np.sort(pairs, axis=1)
    # One corner per unordered pair, whichever (and however many) of its ends are close;
    # np.unique also sorts the pairs by (i, j): the deterministic order of the ids.
    return np.unique(pairs, axis=0).reshape(-1, 2).astype(np.int64)


@dataclass(frozen=True, eq=False)
class ClusterCornersResult:
    """Corners reconstructed from points clustered into consecutive walls.

    corners: Landmarks with ids 1..K, in the order of the walls.
    labels: (C,) int64, the cluster labels in the order of their first appearance (the walls).
    lines: the C support lines, lines[k] that of labels[k].
    cluster_pairs: (K, 2) int64, the labels of the two walls of each corner.
    angles_deg: (K,) degrees in [0, 90] between the two support lines of each corner.
    skipped_pairs: (M, 2) int64, labels of consecutive walls closer than `min_angle_deg` to
    parallel; skipped_angles_deg: (M,) their angles.
    """

    corners: Landmarks
    labels: np.ndarray
    lines: tuple[Line, ...]
    cluster_pairs: np.ndarray
    angles_deg: np.ndarray
    closed: bool
    min_angle_deg: float
    skipped_pairs: np.ndarray
    skipped_angles_deg: np.ndarray

    def __post_init__(self) -> None:
        object.__setattr__(self, "labels", frozen_array(self.labels, dtype=np.int64, ndim=1))
        for name in ("cluster_pairs", "skipped_pairs"):
            object.__setattr__(
                self, name, frozen_array(getattr(self, name), dtype=np.int64, ndim=2)
            )
        for name in ("angles_deg", "skipped_angles_deg"):
            object.__setattr__(self, name, frozen_array(getattr(self, name), ndim=1))

    def __len__(self) -> int:
        return len(self.corners)

    def summary(self) -> dict[str, object]:
        """The JSON the portal shows: corners, the walls' support lines, the skipped pairs."""
        corners = [
            {
                "id": int(corner_id),
                "x": float(x),
                "y": float(y),
                "clusters": [int(a), int(b)],
                "angle_deg": float(angle),
            }
            for corner_id, (x, y), (a, b), angle in zip(
                self.corners.ids, self.corners.xy, self.cluster_pairs, self.angles_deg, strict=True
            )
        ]
        lines = [
            {"label": int(label), **line.to_dict()}
            for label, line in zip(self.labels, self.lines, strict=True)
        ]
        skipped = [
            {"clusters": [int(a), int(b)], "angle_deg": float(angle)}
            for (a, b), angle in zip(self.skipped_pairs, self.skipped_angles_deg, strict=True)
        ]
        return {
            "corners": corners,
            "n": len(self.corners),
            "closed": self.closed,
            "min_angle_deg": self.min_angle_deg,
            "lines": lines,
            "skipped": skipped,
        }


def corners_from_clusters(
    points: np.ndarray,
    labels: np.ndarray,
    *,
    closed: bool = False,
    min_angle_deg: float = 20.0,
    name: str = "<memory>",
) -> ClusterCornersResult:
    """D4.1's corners of a point or grid map whose points a human clustered into walls.

    points: (N, 2) metres, already on the floor. labels: (N,) integers, one per point; points
    with the same label are one wall (every label is one, −1 too: there is no noise label,
    a human leaves stray points out), and the walls, in the order their labels first appear,
    go round the room: corner k intersects the support lines of walls k and k+1, and, when
    `closed`, the last wall's with the first's. Consecutive walls closer than `min_angle_deg`
    degrees to parallel give no corner (a wall drawn in two pieces) and are reported.
    name: what the points came from, for the corners' origin ("corners from <name>").
    """
    min_angle_deg = _check_min_angle(min_angle_deg)
    xy, group, wall_labels = _walls(points, labels, name)
    count = len(wall_labels)
    centroid, direction, residual, sizes, coincident, isotropic = _fit_lines(xy, group, count)
    for mask, reason in (
        (sizes < 2, "has fewer than 2 points"),
        (coincident, "has all its points at one place"),
        (isotropic, "has no dominant direction"),
    ):
        if mask.any():
            bad = wall_labels[np.flatnonzero(mask)[0]]
            raise MeasureError(f"cluster {bad} {reason}: it has no support line", file=name)
    a, b = _consecutive_walls(count, closed)
    angles = _undirected_angle_deg(direction[a], direction[b])
    keep = angles >= min_angle_deg
    xy_corners = intersect_lines(
        centroid[a[keep]], direction[a[keep]], centroid[b[keep]], direction[b[keep]]
    ).reshape(-1, 2)
    corners = Landmarks(
        ids=np.arange(1, int(keep.sum()) + 1),
        xy=xy_corners,
        origin=Origin(name=f"corners from {name}"),
    )
    lines = tuple(
        _line(point, unit, float(rms), int(n))
        for point, unit, rms, n in zip(centroid, direction, residual, sizes, strict=True)
    )
    pairs = np.column_stack([wall_labels[a], wall_labels[b]])
    return ClusterCornersResult(
        corners=corners,
        labels=wall_labels,
        lines=lines,
        cluster_pairs=pairs[keep].reshape(-1, 2),
        angles_deg=angles[keep],
        closed=bool(closed),
        min_angle_deg=min_angle_deg,
        skipped_pairs=pairs[~keep].reshape(-1, 2),
        skipped_angles_deg=angles[~keep],
    )


def _walls(
    points: np.ndarray, labels: np.ndarray, name: str
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(N, 2) float64 points, (N,) the 0-based wall of each, and (C,) int64 the walls'
    labels in the order they first appear; at least 2 walls."""
    xy = np.asarray(points, dtype=np.float64)
    if xy.ndim != 2 or xy.shape[1] != 2:
        raise ValueError(f"points must have shape (N, 2), got {xy.shape}")
    raw = np.asarray(labels)
    if raw.shape != (len(xy),):
        raise ValueError(f"labels must have shape ({len(xy)},), got {raw.shape}")
    if raw.size and not np.issubdtype(raw.dtype, np.integer):
        if not (np.isfinite(raw).all() and np.all(raw == np.round(raw))):
            raise ValueError("labels must be integers")
    label_values = raw.astype(np.int64)
    if not np.isfinite(xy).all():
        raise MeasureError("the points must be finite numbers", file=name)
    unique, first, inverse = np.unique(label_values, return_index=True, return_inverse=True)
    order = np.argsort(first)  # walls in the order of their first appearance
    rank = np.empty(len(unique), dtype=np.intp)
    rank[order] = np.arange(len(unique))
    wall_labels = unique[order]
    if len(wall_labels) < 2:
        raise MeasureError(
            f"corners need at least 2 clusters of points (walls), got {len(wall_labels)}",
            file=name,
        )
    return xy, rank[inverse.reshape(-1)], wall_labels


def _consecutive_walls(count: int, closed: bool) -> tuple[np.ndarray, np.ndarray]:
    """The 0-based walls (a[k], b[k]) of each corner: every wall and the next, and the last
    and the first when `closed`."""
    a = np.arange(count - 1)
    # A closed loop of 2 walls would intersect the same pair twice: one corner per pair.
    if closed and count > 2:
        a = np.append(a, count - 1)
    return a, (a + 1) % count


def corners_text(landmarks: Landmarks) -> str:
    """`id x y` lines, coordinates in metres with 6 decimals (a micrometre), for a corner
    file that `read_landmarks` reads back. No header; an empty map gives an empty string
    (which `read_landmarks` refuses, as it refuses any empty file)."""
    if not np.isfinite(landmarks.xy).all():
        raise MeasureError("a corner is not a finite point", file=landmarks.name)
    # Round first so that −0.0000001 prints as 0.000000, not −0.000000 (adding 0.0 turns −0.0
    # into 0.0).
    xy = np.round(landmarks.xy, 6) + 0.0
    # Text is made one line at a time whatever does it (np.savetxt loops the same way).
    return "".join(
        f"{corner_id} {x:.6f} {y:.6f}\n"
        for corner_id, (x, y) in zip(landmarks.ids.tolist(), xy.tolist(), strict=True)
    )
