"""The roto-translation RT(1st pose → GT frame), given or fitted.

A BS names how its RT was found (item 15): a submitted value, a least-squares fit of its
trajectory to the poseGT (what the RAWSEEDS toolkit does), or a fit of its features to the
mappingGT corners through its associations. Fits are closed form (2D Umeyama), never reflect,
and optionally fit a scale for BSs that cannot observe it (monocular).

Convention: GT ≈ scale·R(theta)·p + (x, y) for a BS point p, and an estimated heading maps to
heading + theta. Applying the fitted similarity uses exactly this formula: the 2009 MATLAB
toolkit fitted s·(R·p + t) and then applied R·(s·p) + t, which this engine does not copy.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from scoring.engine.data import Associations, Landmarks, Trajectory
from scoring.engine.errors import MeasureError
from scoring.engine.interpolate import Sampled, interpolate
from scoring.engine.se2 import rotate, wrap

# A BS is flagged when its mirrored fit leaves residuals below this share of the proper fit's:
# such a trajectory or map was most likely written with one axis flipped.
MIRROR_FLAG_RATIO = 0.5
# An RT fit (a rotation and a translation) needs at least this many point pairs.
MIN_FIT_PAIRS = 2


class RTSource(enum.Enum):
    """How a BS's RT was determined (item 15); the values are the manifest's words."""

    VALUE = "value"
    FIT_TRAJECTORY = "fit-trajectory"
    FIT_CORNERS = "fit-corners"


class ScaleMode(enum.Enum):
    """Whether the BS knows the metric scale (monocular BSs do not: it is fitted)."""

    KNOWN = "known"
    UNKNOWN = "unknown"


@dataclass(frozen=True)
class RT:
    """A planar similarity: x, y in metres (GT frame), theta in radians, scale unitless."""

    x: float = 0.0
    y: float = 0.0
    theta: float = 0.0
    scale: float = 1.0

    def apply_points(self, xy: np.ndarray) -> np.ndarray:
        """(N, 2) BS points in metres of the BS → (N, 2) GT-frame points."""
        xy = np.asarray(xy, dtype=np.float64)
        if xy.ndim != 2:
            return self.scale * rotate(xy, self.theta) + np.array([self.x, self.y])
        out = np.empty(xy.shape)
        out[:, 0], out[:, 1] = _moved(self.theta, self.scale, (self.x, self.y), xy[:, 0], xy[:, 1])
        return out

    def apply_headings(self, theta: np.ndarray) -> np.ndarray:
        """(N,) BS headings → (N,) GT-frame headings, wrapped."""
        return wrap(np.asarray(theta) + self.theta)

    def to_dict(self) -> dict[str, float]:
        return {"x": self.x, "y": self.y, "theta": self.theta, "scale": self.scale}

    @classmethod
    def parse(cls, text: str) -> RT:
        """`X,Y,THETA` or `X,Y,THETA,SCALE`, as the command line takes it."""
        parts = [part for part in text.replace(" ", "").split(",") if part]
        if len(parts) not in (3, 4):
            raise ValueError(f"RT must be X,Y,THETA or X,Y,THETA,SCALE, got {text!r}")
        numbers = [float(part) for part in parts]
        if not all(np.isfinite(numbers)):
            raise ValueError(f"RT must be finite numbers, got {text!r}")
        if len(numbers) == 4 and numbers[3] <= 0:
            raise ValueError(f"RT scale must be positive, got {numbers[3]}")
        return cls(*numbers)


@dataclass(frozen=True, eq=False)
class Fit:
    """A least-squares fit of BS points onto GT points.

    residuals: (N,) metres, ||gt_i − RT(bs_i)|| per pair. mirrored_rmse: the residual RMSE of
    the best fit of the mirrored points (y → −y); mirrored_better flags a BS whose mirrored fit
    is far better (below MIRROR_FLAG_RATIO of the proper one).
    """

    rt: RT
    residuals: np.ndarray
    rmse: float
    mirrored_rmse: float
    pairs: int

    @property
    def mirrored_better(self) -> bool:
        return self.mirrored_rmse < MIRROR_FLAG_RATIO * self.rmse

    def to_dict(self) -> dict[str, object]:
        return {
            "rt": self.rt.to_dict(),
            "pairs": self.pairs,
            "residual_rmse": self.rmse,
            "residual_max": float(self.residuals.max()),
            "mirrored_residual_rmse": self.mirrored_rmse,
            "mirrored_better": self.mirrored_better,
        }


def _moved(
    theta: float, scale: float, translation, x: np.ndarray, y: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """The points (x, y) moved by the similarity, a column at a time: the same operations, in
    the same order, as `scale * rotate(xy, theta) + translation` on (N, 2) (whose broadcasts
    over rows of two cost several times more)."""
    cos, sin = np.cos(theta), np.sin(theta)
    moved_x = cos * x
    moved_x -= sin * y
    moved_x *= scale
    moved_x += translation[0]
    moved_y = sin * x
    moved_y += cos * y
    moved_y *= scale
    moved_y += translation[1]
    return moved_x, moved_y


def distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """(N,) ||a_i − b_i|| of (N, 2) points: np.linalg.norm(a - b, axis=1) bit for bit, by
    columns."""
    dx = a[:, 0] - b[:, 0]
    dy = a[:, 1] - b[:, 1]
    return _hypot(dx, dy)


def _hypot(dx: np.ndarray, dy: np.ndarray) -> np.ndarray:
    """sqrt(dx² + dy²) as np.linalg.norm sums them (not np.hypot, which rounds otherwise)."""
    dx *= dx
    dy *= dy
    dx += dy
    return np.sqrt(dx, out=dx)


def _column_mean(values: np.ndarray) -> float:
    """The mean (N, 2).mean(axis=0) takes of a column, bit for bit: numpy sums along the
    rows one after another (a running sum, as cumsum's last), not pairwise."""
    return float(np.cumsum(values)[-1] / len(values))


def _rotation_fit(
    cross: tuple[float, float], spread: float, with_scale: bool
) -> tuple[float, float]:
    """theta, scale of the closed form from a = Σ ps·pt and b = Σ ps×pt."""
    a, b = cross
    theta = float(np.arctan2(b, a))
    scale = 1.0
    if with_scale:
        if spread == 0.0:
            raise MeasureError("cannot fit a scale: all the BS points coincide")
        scale = float(np.hypot(a, b) / spread)
    return theta, scale


def fit_points(
    source: np.ndarray, target: np.ndarray, *, scale: ScaleMode = ScaleMode.KNOWN
) -> Fit:
    """Fit RT so that target ≈ RT(source). source, target: (N, 2) metres, N ≥ 2.

    The closed form minimising Σ||target − s·R·source − t||², and the same for the mirrored
    points (y → −y), whose centred columns are the source's with y negated: both fits share
    the four products of the centred columns.
    """
    source = np.asarray(source, dtype=np.float64)
    target = np.asarray(target, dtype=np.float64)
    if len(source) < MIN_FIT_PAIRS:
        raise MeasureError(
            f"an RT fit needs at least {MIN_FIT_PAIRS} pairs of points, got {len(source)}"
        )
    with_scale = scale is ScaleMode.UNKNOWN
    sx, sy, tx, ty = source[:, 0], source[:, 1], target[:, 0], target[:, 1]
    mu_s = np.array([_column_mean(sx), _column_mean(sy)])
    mu_t = np.array([_column_mean(tx), _column_mean(ty)])
    psx, psy, ptx, pty = sx - mu_s[0], sy - mu_s[1], tx - mu_t[0], ty - mu_t[1]
    xx, yy, xy, yx = psx * ptx, psy * pty, psx * pty, psy * ptx
    spread = float(np.sum(np.column_stack([psx, psy]) ** 2)) if with_scale else 0.0
    theta, s = _rotation_fit((float(np.sum(xx + yy)), float(np.sum(xy - yx))), spread, with_scale)
    translation = mu_t - s * rotate(mu_s, theta)
    rt = RT(x=float(translation[0]), y=float(translation[1]), theta=theta, scale=s)
    moved_x, moved_y = _moved(theta, s, translation, sx, sy)
    residuals = _hypot(tx - moved_x, ty - moved_y)
    # Mirrored: (x, y) → (x, −y), so ps_y → −ps_y and the sums of a, b change sign in turn.
    m_theta, m_s = _rotation_fit(
        (float(np.sum(xx - yy)), float(np.sum(xy + yx))), spread, with_scale
    )
    mirrored_mean = mu_s * np.array([1.0, -1.0])
    m_translation = mu_t - m_s * rotate(mirrored_mean, m_theta)
    m_x, m_y = _moved(m_theta, m_s, m_translation, sx, -sy)
    m_x -= tx
    m_y -= ty
    squares = np.square(m_x, out=m_x)  # (fit − target)² is (target − fit)², bit for bit
    squares += np.square(m_y, out=m_y)
    mirrored_rmse = float(np.sqrt(np.mean(squares)))
    return Fit(
        rt=rt,
        residuals=residuals,
        rmse=float(np.sqrt(np.mean(residuals**2))),
        mirrored_rmse=mirrored_rmse,
        pairs=len(source),
    )


def fit_trajectory(
    estimate: Trajectory,
    ground_truth: Trajectory,
    *,
    interval: tuple[float, float] | None = None,
    scale: ScaleMode = ScaleMode.KNOWN,
    max_gap: float | None = None,
) -> Fit:
    """Fit RT of a BS trajectory to the poseGT, over the GT timestamps the estimate covers.

    interval: (t0, t1) seconds; only the GT timestamps inside it take part in the fit.
    """
    times = ground_truth.t
    if interval is not None:
        t0, t1 = interval
        if not t0 < t1:
            raise MeasureError(f"the fit interval {t0}..{t1} is empty")
        times = times[(times >= t0) & (times <= t1)]
    sampled = interpolate(estimate, times, max_gap=max_gap)
    if len(sampled) < MIN_FIT_PAIRS:
        raise MeasureError(
            f"fewer than {MIN_FIT_PAIRS} ground-truth timestamps fall inside the estimate's "
            "time span" + (" and the fit interval" if interval is not None else ""),
            file=estimate.name,
        )
    gt_rows = np.searchsorted(ground_truth.t, sampled.t)
    return fit_sampled(sampled, ground_truth, gt_rows, scale=scale)


def fit_sampled(
    sampled: Sampled,
    ground_truth: Trajectory,
    gt_rows: np.ndarray,
    *,
    scale: ScaleMode = ScaleMode.KNOWN,
) -> Fit:
    """Fit RT of an estimate already sampled at poseGT timestamps: `gt_rows` (M,) int64, the
    poseGT row of each sampled pose. `ate` samples the estimate once and fits and scores from
    that one sampling (a second interpolation was a third of its compute)."""
    return fit_points(sampled.xy, ground_truth.xy[gt_rows], scale=scale)


def associated_points(
    features: Landmarks, corners: Landmarks, associations: Associations
) -> tuple[np.ndarray, np.ndarray]:
    """(N, 2) feature points and (N, 2) corner points, row i for association i.

    Refuses an association naming an id its file does not contain, with its line.
    """
    feature_rows = _rows_of(features, associations.rec_ids, associations, "rec_id")
    corner_rows = _rows_of(corners, associations.gt_ids, associations, "gt_id")
    return features.xy[feature_rows], corners.xy[corner_rows]


def usable_associations(
    associations: Associations, corners: Landmarks
) -> tuple[Associations, list[str]]:
    """The associations naming corners the mappingGT version has, and the gt_ids of those
    dropped (a corner an amendment removed); line numbers still name the file's lines."""
    known = np.isin(associations.gt_ids, corners.ids)
    dropped = [str(i) for i in np.asarray(associations.gt_ids)[~known]]
    if not dropped:
        return associations, []
    rows = np.flatnonzero(known)
    return (
        Associations(
            gt_ids=np.asarray(associations.gt_ids)[rows],
            rec_ids=np.asarray(associations.rec_ids)[rows],
            origin=type(associations.origin)(
                associations.name, lambda row: associations.origin.line_of(int(rows[row]))
            ),
        ),
        dropped,
    )


def _rows_of(
    landmarks: Landmarks, ids: np.ndarray, associations: Associations, what: str
) -> np.ndarray:
    order = np.argsort(landmarks.ids)
    sorted_ids = landmarks.ids[order]
    position = np.clip(np.searchsorted(sorted_ids, ids), 0, max(len(sorted_ids) - 1, 0))
    found = sorted_ids[position] == ids if len(sorted_ids) else np.zeros(len(ids), dtype=bool)
    if not found.all():
        row = int(np.flatnonzero(~found)[0])
        raise MeasureError(
            f"{what} {ids[row]} is not in {landmarks.name}",
            file=associations.name,
            line=associations.origin.line_of(row),
        )
    return order[position]


def fit_corners(
    features: Landmarks,
    corners: Landmarks,
    associations: Associations,
    *,
    scale: ScaleMode = ScaleMode.KNOWN,
) -> Fit:
    """Fit RT of a BS map to the mappingGT through its associations (residual per association)."""
    feature_xy, corner_xy = associated_points(features, corners, associations)
    return fit_points(feature_xy, corner_xy, scale=scale)
