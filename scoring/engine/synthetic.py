"""Synthetic RAWSEEDS-like data: a building, its poseGT, Benchmark Solutions, and their files.

Everything here is deterministic: each generator takes a `seed` and draws from
`np.random.default_rng(seed)` only, so a test, `benchmarks/scoring.py` and the portal's demo
benchmark all get the same data from the same seed, on any machine.

The pieces, in the order a dataset is built:

- `FloorPlan` and `floor_plan_corners`: a building of parallel corridors with rectangular rooms
  on both sides, joined at both ends by a hall; its corners are the mappingGT.
- `ground_truth_path`: a smooth robot path through the plan's corridors (laps of a closed loop,
  each a little different), sampled like a poseGT; optionally with gaps (`cut_gaps`) like the
  indoor GROUNDTRUTH files have.
- `simulated_estimate`: a BS trajectory in its own frame (first pose at 0, 0, 0), sampled at its
  own rate, with the true RT, for three kinds of algorithm (`EstimateKind`).
- `features_for`: a BS map (features and associations) for a corner list and an RT.
- `rec_log`: a REC running-time log with a known growth exponent.
- Writers for every file format the readers accept, fast enough for a one-hour dataset, and
  `generate_dataset`, which writes a whole dataset into a folder.

The true answers (RT, scale, noise levels) are returned beside the data so that tests can check
the measures against them. Lengths are metres, angles radians, times seconds.
"""

from __future__ import annotations

import enum
import math
import os
from collections.abc import Sequence
from dataclasses import dataclass, fields
from pathlib import Path

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.ndimage import gaussian_filter1d

from scoring.engine.align import RT
from scoring.engine.data import Associations, Landmarks, Origin, RecLog, Relations, Trajectory
from scoring.engine.interpolate import GAP_S, interpolate
from scoring.engine.rpe import relations_from_ground_truth
from scoring.engine.se2 import relative, rotate, wrap

PathLike = str | os.PathLike[str]

# RAWSEEDS sessions took place in February 2009: Unix seconds of that time.
DEFAULT_START_TIME = 1.2356e9

# The robot's speed: cruising between these (m/s), slowing in turns down to the floor.
CRUISE_SPEED_MS = (0.6, 0.95)
MIN_SPEED_MS = 0.3
MAX_SPEED_MS = 1.0
# In a turn of curvature k (1/m) the speed is divided by 1 + TURN_SLOWDOWN_M·k.
TURN_SLOWDOWN_M = 1.0
# Corners of the lane polyline are rounded with a Gaussian of this standard deviation of arc
# length, so heading and curvature change smoothly (a robot cannot turn on the spot at speed).
CORNER_SMOOTHING_M = 0.8
# U-turns between the two lanes of a corridor loop through the hall on a circle this wide.
U_TURN_RADIUS_M = 1.0
# Arc-length step of the dense path the spline goes through: fine enough that the spline's
# curvature is that of the smoothing, not of the sampling.
PATH_STEP_M = 0.05
# Sample times jitter by up to this share of the sampling period, as logged timestamps do.
TIMESTAMP_JITTER = 0.1
# Gaps drawn by `cut_gaps`: durations between these shares of the trajectory's duration.
GAP_SHARE = (0.02, 0.08)

# Dead reckoning: wheel odometry reads this much long, and its heading drifts by this much per
# metre travelled (a small wheel-radius mismatch), on top of the random walk.
DR_SCALE_ERROR = 0.01
DR_HEADING_BIAS_RAD_PER_M = 3e-4
# SLAM noise is smooth (correlated over this long), bounded at NOISE_BOUND standard deviations,
# and grows from zero over the first NOISE_TAPER_S so that the first pose is exactly 0, 0, 0.
NOISE_CORRELATION_S = 2.0
NOISE_BOUND = 3.0
NOISE_TAPER_S = 5.0
# A monocular BS's scale factor (BS units per metre), log-uniform in this range when not given.
MONOCULAR_SCALE_RANGE = (0.2, 5.0)

# Reconstructed features get ids from here on, so they never look like corner ids.
FEATURE_ID_BASE = 10_001

# Writers format this many rows per string operation: one C-level `%` per chunk, bounded memory.
_WRITE_CHUNK_ROWS = 50_000
# The poseGT covariance written when a trajectory gives none: 3 mm in x and y, 4 mrad in theta.
DEFAULT_GT_STD = (0.003, 0.003, 0.004)


# --------------------------------------------------------------------------------------------
# The building


@dataclass(frozen=True)
class FloorPlan:
    """A building of `corridors` parallel corridors, each with `rooms_per_side` rectangular
    rooms on both sides, joined at both ends by a hall. All lengths in metres.

    Corridor k runs along x over [0, length] with its floor at y in [k·pitch, k·pitch +
    corridor_width]; the halls lie beyond x = 0 and x = length, across all corridors. Rooms
    are `room_width` along the corridor and `room_depth` deep, walls `wall` thick; each room
    has a door of `door_width` in the middle of its corridor wall.
    """

    corridors: int = 1
    rooms_per_side: int = 6
    room_width: float = 5.0
    room_depth: float = 6.0
    corridor_width: float = 2.4
    wall: float = 0.2
    door_width: float = 1.0
    hall_width: float = 4.0

    def __post_init__(self) -> None:
        if self.corridors < 1 or self.rooms_per_side < 1:
            raise ValueError("a floor plan needs at least one corridor and one room per side")
        lengths = (self.room_width, self.room_depth, self.corridor_width, self.wall)
        if min(*lengths, self.door_width, self.hall_width) <= 0:
            raise ValueError("floor plan lengths must be positive")
        if self.door_width >= self.room_width - self.wall:
            raise ValueError("the door must be narrower than the room")

    @property
    def length(self) -> float:
        """Length of each corridor (m)."""
        return self.rooms_per_side * self.room_width

    @property
    def pitch(self) -> float:
        """Distance between the floors of two neighbouring corridors (m): a corridor, two rows of
        rooms back to back, and their three walls."""
        return self.corridor_width + 2.0 * self.room_depth + 3.0 * self.wall

    @property
    def corner_count(self) -> int:
        """Corners of the plan: 8 per room (4 room corners, 4 door jambs), 2·corridors per hall."""
        return 16 * self.corridors * self.rooms_per_side + 4 * self.corridors

    @classmethod
    def sized_for(cls, corners: int) -> FloorPlan:
        """The smallest plan (no smaller than the default one, about twice as long as wide)
        with at least `corners` corners."""
        corridors = 1
        while True:
            rooms = max(math.ceil((corners - 4 * corridors) / (16 * corridors)), 1)
            if rooms <= 6 * corridors:
                break
            corridors += 1
        return cls(corridors=corridors, rooms_per_side=max(rooms, cls.rooms_per_side))


DEFAULT_PLAN = FloorPlan()


def floor_plan_corners(plan: FloorPlan = DEFAULT_PLAN) -> Landmarks:
    """The mappingGT of `plan`: (K,) ids 1..K and (K, 2) corner positions, metres.

    Per room: its 4 inner corners and the 4 jambs of its door (on the corridor face and the room
    face of the wall); per hall: its 2 outer corners and the ends of the walls between
    corridors. Corners come corridor by corridor, south rooms then north rooms, west to east.
    """
    n, rooms = plan.corridors, plan.rooms_per_side
    half_wall, half_door = plan.wall / 2.0, plan.door_width / 2.0
    floor = np.arange(n)[:, None, None] * plan.pitch  # (n, 1, 1): y of each corridor's floor
    north = np.array([False, True])[None, :, None]  # (1, 2, 1): south rooms, north rooms
    i = np.arange(rooms)[None, None, :]  # (1, 1, R)
    sign = np.where(north, 1.0, -1.0)
    y_face = floor + np.where(north, plan.corridor_width, 0.0)  # the wall's corridor face
    y_in = y_face + sign * plan.wall  # the wall's room face
    y_far = y_in + sign * plan.room_depth  # the room's back wall
    x0 = i * plan.room_width + half_wall
    x1 = (i + 1) * plan.room_width - half_wall
    centre = (i + 0.5) * plan.room_width
    jamb0, jamb1 = centre - half_door, centre + half_door
    shape = (n, 2, rooms)
    xs = [x0, x1, x1, x0, jamb0, jamb1, jamb0, jamb1]
    ys = [y_in, y_in, y_far, y_far, y_face, y_face, y_in, y_in]
    room_xy = np.stack(
        [
            np.stack([np.broadcast_to(x, shape) for x in xs], axis=-1),
            np.stack([np.broadcast_to(y, shape) for y in ys], axis=-1),
        ],
        axis=-1,
    ).reshape(-1, 2)

    top = (n - 1) * plan.pitch + plan.corridor_width
    west, east = -half_wall, plan.length + half_wall
    outer = np.array(
        [
            [west - plan.hall_width, 0.0],
            [west - plan.hall_width, top],
            [east + plan.hall_width, 0.0],
            [east + plan.hall_width, top],
        ]
    )
    k = np.arange(n - 1) * plan.pitch
    # Between corridors k and k+1 the room block's end wall faces the hall: 2 corners per end.
    wall_ends_y = np.column_stack([k + plan.corridor_width, k + plan.pitch]).ravel()
    junctions = np.concatenate(
        [
            np.column_stack([np.full_like(wall_ends_y, west), wall_ends_y]),
            np.column_stack([np.full_like(wall_ends_y, east), wall_ends_y]),
        ]
    )
    xy = np.concatenate([room_xy, outer, junctions])
    return Landmarks(
        ids=np.arange(1, len(xy) + 1),
        xy=xy,
        origin=Origin(name=f"synthetic mappingGT ({n}x{rooms} rooms per side)"),
    )


# --------------------------------------------------------------------------------------------
# The poseGT


def _lap(plan: FloorPlan, rng: np.random.Generator) -> np.ndarray:
    """(M, 2) waypoints of one closed lap through every corridor, ending where it starts.

    Eastward through corridor 0, up a hall to corridor 1, westward, and so on; with an odd
    number of corridors the last one is driven both ways (one lane each way); then down the
    west hall. Each lap's lanes are offset a little, so laps are not copies of each other.
    """
    n, width = plan.corridors, plan.corridor_width
    offsets = rng.uniform(-0.08, 0.08, size=(n, 2)) * width

    def lane(k: int, which: int) -> float:
        return k * plan.pitch + width * (0.5 + (0.22 if which else -0.22)) + offsets[k, which]

    west = -plan.wall / 2.0 - plan.hall_width / 2.0
    east = plan.length + plan.wall / 2.0 + plan.hall_width / 2.0

    def u_turn(x: float, outward: float, y_from: float, y_to: float) -> list[tuple[float, float]]:
        # Lanes are a metre apart: turning from one to the other directly would be on the spot,
        # so the robot loops through the hall on a circle (a keyhole turn).
        radius = min(U_TURN_RADIUS_M, plan.hall_width / 4.0, plan.corridor_width * 0.45)
        centre = (x + outward * plan.hall_width / 8.0, (y_from + y_to) / 2.0)
        side = math.copysign(1.0, y_to - y_from)
        angle = np.deg2rad(np.arange(-120.0, 121.0, 15.0)) * side
        return list(
            zip(
                (centre[0] + outward * radius * np.cos(angle)).tolist(),
                (centre[1] + radius * np.sin(angle)).tolist(),
                strict=True,
            )
        )

    points = [(west, lane(0, 0))]
    at_east = False
    for k in range(n):
        x = west if at_east else east
        points.append((x, lane(k, 0)))
        at_east = not at_east
        if k < n - 1:
            points.append((x, lane(k + 1, 0)))
    if at_east:  # back along the last corridor in its other lane, then down the west hall
        points += u_turn(east, 1.0, lane(n - 1, 0), lane(n - 1, 1))
        points += [(east, lane(n - 1, 1)), (west, lane(n - 1, 1))]
        if n == 1:  # the lap ends where the next begins: in the other lane
            points += u_turn(west, -1.0, lane(0, 1), lane(0, 0))
    return np.array(points)


def _polyline_length(points: np.ndarray) -> float:
    return float(np.sum(np.hypot(*np.diff(points, axis=0).T)))


def _resample_by_arc_length(points: np.ndarray, step: float) -> tuple[np.ndarray, np.ndarray]:
    """(M, 2) polyline → arc lengths (K,) and points (K, 2) every `step` metres along it."""
    segment = np.hypot(*np.diff(points, axis=0).T)
    keep = np.concatenate([[True], segment > 1e-9])  # repeated points make zero-length steps
    points = points[keep]
    s = np.concatenate([[0.0], np.cumsum(segment[keep[1:]])])
    grid = np.arange(0.0, s[-1], step)
    return grid, np.column_stack([np.interp(grid, s, column) for column in points.T])


def _unit_noise(rng: np.random.Generator, n: int, dims: int, sigma_samples: float) -> np.ndarray:
    """(n, dims) smooth Gaussian noise, each column of sample mean 0 and sample std 1."""
    white = rng.standard_normal((n, dims))
    smooth = white
    if sigma_samples > 0:
        smooth = gaussian_filter1d(white, sigma_samples, axis=0, mode="reflect")
    smooth = smooth - smooth.mean(axis=0)
    return smooth / smooth.std(axis=0)


def _timestamps_us(
    rng: np.random.Generator, start_us: int, phase_s: float, duration_s: float, rate_hz: float
) -> np.ndarray:
    """Integer microseconds of the samples at rate_hz over [phase, duration) from start_us,
    jittered, increasing: an hour at 50 Hz is 180,000 samples."""
    count = max(math.ceil((duration_s - phase_s) * rate_hz - 1e-9), 1)
    nominal = phase_s + np.arange(count) / rate_hz
    jitter = rng.uniform(-TIMESTAMP_JITTER, TIMESTAMP_JITTER, size=count) / rate_hz
    jitter[0] = 0.0
    return start_us + np.round((nominal + jitter) * 1e6).astype(np.int64)


def _seconds(microseconds: np.ndarray) -> np.ndarray:
    # An integer count of microseconds divided by 1e6 is the double nearest to the decimal
    # `%.6f` text of it, so timestamps survive a write and a read bit for bit.
    return microseconds / 1e6


def ground_truth_path(
    *,
    duration_s: float,
    rate_hz: float = 50.0,
    start_time: float = DEFAULT_START_TIME,
    seed: int,
    gaps: int | Sequence[tuple[float, float]] = 0,
    plan: FloorPlan = DEFAULT_PLAN,
) -> Trajectory:
    """A poseGT: a robot driving laps through `plan`'s corridors for `duration_s` seconds.

    The path is smooth (rounded corners, continuous heading and curvature), the speed between
    MIN_SPEED_MS and MAX_SPEED_MS (cruising at 0.6-0.95 m/s, slower in turns), theta the
    direction of motion. Samples at `rate_hz` over [start_time, start_time + duration_s) (Unix
    seconds; an hour at 50 Hz is 180,000 poses) with logged-timestamp jitter, on whole
    microseconds. Returns t (N,), xy (N, 2) and theta (N,) in the plan's frame (the GT frame),
    starting at a random point of the first lap. `gaps` as in `cut_gaps`; build estimates from
    the gapless path (see `simulated_estimate`).
    """
    if duration_s <= 0 or rate_hz <= 0:
        raise ValueError("duration_s and rate_hz must be positive")
    rng = np.random.default_rng(seed)
    lap_length = _polyline_length(_lap(plan, np.random.default_rng(seed)))
    # The speed never exceeds MAX_SPEED_MS, so these laps outlast the duration: one spare lap
    # for the random start along the first, one for what the smoothing cuts from the corners.
    laps = math.ceil(duration_s * MAX_SPEED_MS / lap_length) + 2
    waypoints = np.concatenate([_lap(plan, rng) for _ in range(laps)])
    _, dense = _resample_by_arc_length(waypoints, PATH_STEP_M)
    sigma = CORNER_SMOOTHING_M / PATH_STEP_M
    smooth = gaussian_filter1d(dense, sigma, axis=0, mode="nearest")
    step = np.hypot(*np.diff(smooth, axis=0).T)
    keep = np.concatenate([[True], step > 1e-9])
    smooth = smooth[keep]
    s = np.concatenate([[0.0], np.cumsum(step[keep[1:]])])
    spline = CubicSpline(s, smooth, axis=0)

    d1, d2 = spline(s, 1), spline(s, 2)
    curvature = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.hypot(*d1.T) ** 3
    low, high = CRUISE_SPEED_MS
    # The cruising speed wanders over some 20 m of path, as an operator's joystick does.
    wander = _unit_noise(rng, len(s), 1, 20.0 / PATH_STEP_M)[:, 0]
    cruise = np.clip((low + high) / 2.0 + wander * (high - low) / 4.0, low, high)
    speed = gaussian_filter1d(cruise / (1.0 + TURN_SLOWDOWN_M * curvature), sigma, mode="nearest")
    speed = np.clip(speed, MIN_SPEED_MS, MAX_SPEED_MS)
    elapsed_at_s = np.concatenate([[0.0], np.cumsum(np.diff(s) * 2.0 / (speed[:-1] + speed[1:]))])
    # Start anywhere along the first lap, so that the first pose (and with it a BS's true RT)
    # is not the same corner of the plan for every seed.
    start_elapsed = float(np.interp(rng.uniform(0.0, lap_length), s, elapsed_at_s))
    if elapsed_at_s[-1] < start_elapsed + duration_s:
        raise RuntimeError("internal: the laps are shorter than the duration")

    start_us = round(start_time * 1e6)
    stamps = _timestamps_us(rng, start_us, 0.0, duration_s, rate_hz)
    elapsed = (stamps - start_us) / 1e6
    along = np.interp(start_elapsed + elapsed, elapsed_at_s, s)
    xy = spline(along)
    tangent = spline(along, 1)
    path = Trajectory(
        t=_seconds(stamps),
        xy=xy,
        theta=wrap(np.arctan2(tangent[:, 1], tangent[:, 0])),
        origin=Origin(name=f"synthetic poseGT (seed {seed})"),
        kind="synthetic",
    )
    if isinstance(gaps, int) and gaps == 0:
        return path
    return cut_gaps(path, gaps=gaps, seed=seed)


def cut_gaps(
    trajectory: Trajectory, *, gaps: int | Sequence[tuple[float, float]], seed: int = 0
) -> Trajectory:
    """`trajectory` without the poses inside some stretches, like indoor GROUNDTRUTH files.

    gaps: a number of stretches to draw (each GAP_SHARE of the duration long, in the middle 80%
    of the trajectory, never overlapping), or explicit (start, length) pairs in seconds from
    the first timestamp. Returns a new Trajectory; the input is unchanged.
    """
    t = trajectory.t
    span = float(t[-1] - t[0])
    if isinstance(gaps, int):
        if gaps < 0:
            raise ValueError("the number of gaps cannot be negative")
        rng = np.random.default_rng(seed)
        # One gap per equal slot of the middle 80%: gaps never overlap nor touch the ends.
        slot = 0.8 * span / max(gaps, 1)
        length = np.minimum(rng.uniform(*GAP_SHARE, size=gaps) * span, 0.6 * slot)
        start = 0.1 * span + np.arange(gaps) * slot + rng.uniform(0.0, 1.0, gaps) * (slot - length)
        stretches = np.column_stack([start, length])
    else:
        stretches = np.asarray(gaps, dtype=np.float64).reshape(-1, 2)
        if np.any(stretches[:, 1] <= 0):
            raise ValueError("gap lengths must be positive")
    offset = t - t[0]
    inside = (offset[:, None] > stretches[:, 0]) & (offset[:, None] < stretches.sum(axis=1))
    keep = ~inside.any(axis=1)
    return Trajectory(
        t=t[keep],
        xy=trajectory.xy[keep],
        theta=None if trajectory.theta is None else trajectory.theta[keep],
        xy_std=None if trajectory.xy_std is None else trajectory.xy_std[keep],
        origin=Origin(name=f"{trajectory.name} with {len(stretches)} gaps"),
        kind=trajectory.kind,
    )


# --------------------------------------------------------------------------------------------
# Benchmark Solutions


class EstimateKind(enum.Enum):
    """The algorithm a simulated BS stands for."""

    DEAD_RECKONING = "dead-reckoning"  # odometry alone: drift without bound
    LASER_SLAM = "laser-slam"  # small bounded noise
    MONOCULAR_SLAM = "monocular-slam"  # bounded noise, and an unknown scale factor


@dataclass(frozen=True)
class NoiseModel:
    """Noise of a simulated BS.

    For SLAM kinds: position_m is the standard deviation of each of x and y (metres of the GT,
    before any scale factor), heading_rad that of theta; both smooth and bounded. For dead
    reckoning: position_m is the translation noise per sqrt(metre) travelled, heading_rad the
    heading random walk per sqrt(metre), on top of DR_SCALE_ERROR and DR_HEADING_BIAS_RAD_PER_M.
    """

    position_m: float
    heading_rad: float


ESTIMATE_NOISE = {
    EstimateKind.DEAD_RECKONING: NoiseModel(position_m=0.01, heading_rad=0.002),
    EstimateKind.LASER_SLAM: NoiseModel(position_m=0.03, heading_rad=0.01),
    EstimateKind.MONOCULAR_SLAM: NoiseModel(position_m=0.10, heading_rad=0.02),
}


@dataclass(frozen=True, eq=False)
class SimulatedEstimate:
    """A simulated BS trajectory and the truth about it.

    trajectory: the BS item 13, in the BS frame (first pose exactly 0, 0, 0).
    rt: the true RT(first pose → GT frame): GT ≈ rt(trajectory), with rt.scale the inverse of
    the BS's scale factor (1 unless monocular).
    """

    trajectory: Trajectory
    rt: RT
    kind: EstimateKind
    noise: NoiseModel


def simulated_estimate(
    ground_truth: Trajectory,
    *,
    rate_hz: float = 75.0,
    kind: EstimateKind,
    seed: int,
    noise: NoiseModel | None = None,
    scale: float | None = None,
    times: np.ndarray | None = None,
) -> SimulatedEstimate:
    """A BS trajectory of `kind` for the gapless path `ground_truth`.

    The clean pose at each of the BS's timestamps is interpolated from the path, expressed
    relative to the first one (the BS frame) and corrupted by `noise` (ESTIMATE_NOISE[kind] when
    None). Timestamps: at rate_hz from a random phase after the path's start, jittered, on whole
    microseconds, so they interleave with the poseGT's; or exactly `times` ((M,) s, increasing,
    inside the path's span), e.g. the poseGT's own for comparisons without interpolation.
    scale: BS units per metre for MONOCULAR_SLAM (drawn log-uniformly from
    MONOCULAR_SCALE_RANGE when None); refused for the other kinds.
    """
    if ground_truth.theta is None:
        raise ValueError("a simulated estimate needs a ground truth with orientation")
    if len(ground_truth) > 1 and np.max(np.diff(ground_truth.t)) > GAP_S:
        raise ValueError(
            "the ground truth has gaps, which a BS would not have: simulate the estimate from "
            "the gapless path, then cut the gaps from the ground truth (cut_gaps)"
        )
    if scale is not None and kind is not EstimateKind.MONOCULAR_SLAM:
        raise ValueError("only a monocular BS has a scale factor")
    rng = np.random.default_rng(seed)
    noise = noise or ESTIMATE_NOISE[kind]
    t0, t1 = float(ground_truth.t[0]), float(ground_truth.t[-1])
    if times is None:
        start_us = round(t0 * 1e6)
        phase = rng.uniform(0.2, 0.8) / rate_hz
        stamps = _timestamps_us(rng, start_us, phase, t1 - t0, rate_hz)
        times = _seconds(stamps[stamps <= round(t1 * 1e6)])
    else:
        times = np.array(times, dtype=np.float64)
        if times[0] < t0 or times[-1] > t1 or np.any(np.diff(times) <= 0):
            raise ValueError("times must increase strictly inside the ground truth's span")
    clean = interpolate(ground_truth, times).poses  # (M, 3) in the GT frame
    first = clean[0]
    n = len(times)

    if kind is EstimateKind.DEAD_RECKONING:
        poses = _dead_reckoning(rng, clean, noise)
        factor = 1.0
    else:
        local = relative(first, clean)  # the clean path in the BS frame
        local[0] = 0.0  # exactly, not up to the rounding of first⁻¹ ⊕ first
        period = float(np.median(np.diff(times))) if n > 1 else 1.0
        unit = _unit_noise(rng, n, 3, NOISE_CORRELATION_S / period)
        bounded = np.clip(unit, -NOISE_BOUND, NOISE_BOUND)
        taper = np.clip((times - times[0]) / NOISE_TAPER_S, 0.0, 1.0)[:, None]
        error = bounded * taper * np.array([noise.position_m, noise.position_m, noise.heading_rad])
        factor = 1.0
        if kind is EstimateKind.MONOCULAR_SLAM:
            if scale is None:
                low, high = np.log(MONOCULAR_SCALE_RANGE)
                scale = float(np.exp(rng.uniform(low, high)))
            if scale <= 0:
                raise ValueError("the scale factor must be positive")
            factor = scale
        poses = np.column_stack(
            [factor * (local[:, :2] + error[:, :2]), wrap(local[:, 2] + error[:, 2])]
        )
    trajectory = Trajectory(
        t=times,
        xy=poses[:, :2],
        theta=poses[:, 2],
        origin=Origin(name=f"synthetic {kind.value} BS (seed {seed})"),
        kind="synthetic",
    )
    rt = RT(x=float(first[0]), y=float(first[1]), theta=float(first[2]), scale=1.0 / factor)
    return SimulatedEstimate(trajectory=trajectory, rt=rt, kind=kind, noise=noise)


def _dead_reckoning(rng: np.random.Generator, clean: np.ndarray, noise: NoiseModel) -> np.ndarray:
    """(M, 3) odometry poses from the clean (M, 3) path: noisy increments integrated from 0, 0, 0.

    Each increment's noise has a variance proportional to the distance it covers, so the drift
    does not depend on the sampling rate.
    """
    step = relative(clean[:-1], clean[1:])  # (M-1, 3) in the robot's frame
    distance = np.hypot(step[:, 0], step[:, 1])
    spread = np.sqrt(distance)[:, None] * np.array(
        [noise.position_m, noise.position_m, noise.heading_rad]
    )
    noisy = step * np.array([1.0 + DR_SCALE_ERROR, 1.0, 1.0]) + spread * rng.standard_normal(
        step.shape
    )
    noisy[:, 2] += DR_HEADING_BIAS_RAD_PER_M * distance
    heading = np.concatenate([[0.0], np.cumsum(noisy[:, 2])])
    # pose_i = pose_{i-1} ⊕ step_i, unrolled: the position sums the steps rotated by the
    # heading before each.
    xy = np.concatenate([[[0.0, 0.0]], np.cumsum(rotate(noisy[:, :2], heading[:-1]), axis=0)])
    return np.column_stack([xy, wrap(heading)])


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


def rec_log(
    duration_s: float,
    *,
    exponent: float = 1.0,
    realtime_factor: float = 0.5,
    seed: int | None = None,
    jitter: float = 0.2,
) -> RecLog:
    """A REC log: one line per second t = 1..floor(duration_s) of running_time = a·t^exponent,
    with `a` such that the last running time is realtime_factor·t_last.

    seed: None gives the exact curve; a seed jitters each second's increment by up to ±jitter
    of itself (the total stays as set, the log non-decreasing).
    """
    if duration_s < 2 or exponent <= 0 or realtime_factor <= 0:
        raise ValueError("need duration_s >= 2 and a positive exponent and realtime_factor")
    t = np.arange(1.0, math.floor(duration_s) + 1.0)
    total = realtime_factor * t[-1]
    running = total * (t / t[-1]) ** exponent
    if seed is not None:
        rng = np.random.default_rng(seed)
        increments = np.diff(running, prepend=0.0) * rng.uniform(1 - jitter, 1 + jitter, len(t))
        running = np.cumsum(increments) * total / increments.sum()
    return RecLog(t=t, running_time=running, origin=Origin(name=f"synthetic REC (b={exponent})"))


# --------------------------------------------------------------------------------------------
# Writers: the formats of DESIGN.md, read back by scoring.engine.readers


def _write_table(
    path: PathLike, columns: Sequence[np.ndarray], formats: Sequence[str], delimiter: str
) -> Path:
    """Write columns (each (N,): numbers, ints exact below 2**53, or id text) as text, one `%`
    format per chunk.

    A whole chunk is one format string applied to one tuple: the formatting runs in C, with no
    Python loop over lines, and memory stays bounded for files of any length.
    """
    arrays = [np.asarray(column) for column in columns]
    if any(array.dtype.kind in "UO" for array in arrays):
        table = np.empty((len(arrays[0]), len(arrays)), dtype=object)
        for index, array in enumerate(arrays):
            table[:, index] = array if array.dtype.kind in "UO" else array.astype(np.float64)
    else:
        table = np.column_stack([array.astype(np.float64) for array in arrays])
    line = delimiter.join(formats) + "\n"
    path = Path(path)
    with path.open("w", encoding="utf-8", newline="\n") as out:
        for start in range(0, len(table), _WRITE_CHUNK_ROWS):
            chunk = table[start : start + _WRITE_CHUNK_ROWS]
            out.write((line * len(chunk)) % tuple(chunk.ravel().tolist()))
    return path


def _poses_of(trajectory: Trajectory) -> np.ndarray:
    if trajectory.theta is None:
        raise ValueError(f"{trajectory.name} has positions only: this format needs theta")
    return trajectory.poses


def write_trajectory(path: PathLike, trajectory: Trajectory) -> Path:
    """`t, x, y, theta`, comma separated, 6 decimals, like RAWSEEDS GT-extended and BS files."""
    poses = _poses_of(trajectory)
    return _write_table(path, [trajectory.t, *poses.T], ["%.6f"] * 4, ", ")


def write_groundtruth_csv(
    path: PathLike, trajectory: Trajectory, *, covariance: np.ndarray | None = None
) -> Path:
    """RAWSEEDS `SESSION-GROUNDTRUTH.csv`: `t,x,y,theta` then the 3×3 covariance of (x, y,
    theta), row-major: 13 comma-separated columns.

    covariance: (N, 3, 3) or (3, 3) (m², m·rad, rad²); when None, diagonal from the
    trajectory's xy_std (or DEFAULT_GT_STD) and DEFAULT_GT_STD's theta.
    """
    poses = _poses_of(trajectory)
    n = len(trajectory)
    if covariance is None:
        std = np.tile(np.asarray(DEFAULT_GT_STD), (n, 1))
        if trajectory.xy_std is not None:
            std[:, :2] = trajectory.xy_std
        covariance = np.einsum("ni,ij->nij", std**2, np.eye(3))
    covariance = np.broadcast_to(np.asarray(covariance, dtype=np.float64), (n, 3, 3))
    formats = ["%.6f"] * 4 + ["%.9f"] * 9  # variances of mm² need more than 6 decimals
    return _write_table(path, [trajectory.t, *poses.T, *covariance.reshape(n, 9).T], formats, ",")


def write_tum(path: PathLike, trajectory: Trajectory) -> Path:
    """TUM `t x y z qx qy qz qw`, single spaces (as evo requires): z = 0, the yaw quaternion."""
    poses = _poses_of(trajectory)
    half = poses[:, 2] / 2.0
    zero = np.zeros(len(trajectory))
    columns = [trajectory.t, poses[:, 0], poses[:, 1], zero, zero, zero, np.sin(half), np.cos(half)]
    return _write_table(path, columns, ["%.6f"] * 4 + ["%.9f"] * 4, " ")


def write_landmarks(path: PathLike, landmarks: Landmarks) -> Path:
    """`id x y`: mappingGT corners or BS features (item 10)."""
    return _write_table(path, [landmarks.ids, *landmarks.xy.T], ["%s", "%.6f", "%.6f"], " ")


def write_associations(path: PathLike, associations: Associations) -> Path:
    """`gt_id rec_id` (item 11)."""
    return _write_table(path, [associations.gt_ids, associations.rec_ids], ["%s", "%s"], " ")


def write_relations(path: PathLike, relations: Relations) -> Path:
    """RAWSEEDS `SESSION.relations`: `t1 t2 x y z roll pitch yaw`, 8 space-separated columns."""
    zero = np.zeros(len(relations))
    columns = [relations.t1, relations.t2, *relations.delta[:, :2].T, zero, zero, zero]
    columns.append(relations.delta[:, 2])
    return _write_table(path, columns, ["%.6f"] * 8, " ")


def write_rec(path: PathLike, log: RecLog) -> Path:
    """REC `timestamp running_time`, seconds from the dataset's start."""
    return _write_table(path, [log.t, log.running_time], ["%.6f", "%.6f"], " ")


# --------------------------------------------------------------------------------------------
# A whole dataset


@dataclass(frozen=True)
class DatasetFiles:
    """The files `generate_dataset` wrote, and the true RT of its estimate."""

    gt_csv: Path  # poseGT `t, x, y, theta` (like GT-extended)
    gt_groundtruth_csv: Path  # the same poses as a 13-column GROUNDTRUTH file
    gt_tum: Path
    estimate_csv: Path  # BS trajectory `t, x, y, theta` (item 13)
    estimate_tum: Path
    corners: Path  # mappingGT `id x y`
    features: Path  # BS map `id x y` (item 10)
    associations: Path  # `gt_id rec_id` (item 11)
    rec: Path
    relations: Path  # consecutive poseGT pairs, `t1 t2 x y z roll pitch yaw`
    rt: RT

    def paths(self) -> dict[str, Path]:
        """Every file by field name."""
        return {f.name: getattr(self, f.name) for f in fields(self) if f.name != "rt"}


def generate_dataset(
    folder: PathLike,
    *,
    duration_s: float = 600.0,
    gt_rate_hz: float = 50.0,
    estimate_rate_hz: float = 75.0,
    n_associations: int = 200,
    seed: int = 0,
    kind: EstimateKind = EstimateKind.LASER_SLAM,
    gaps: int = 0,
) -> DatasetFiles:
    """Write a complete synthetic dataset and BS into `folder` (created if missing).

    The plan is the smallest with enough corners for `n_associations` (features_for's default
    10% missing included). Files: gt.csv, gt-groundtruth.csv, gt.tum, estimate.csv,
    estimate.tum, corners.txt, features.txt, associations.txt, rec.csv, gt.relations.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    plan = FloorPlan.sized_for(math.ceil(n_associations / 0.9) + 1)
    corners = floor_plan_corners(plan)
    path = ground_truth_path(duration_s=duration_s, rate_hz=gt_rate_hz, seed=seed, plan=plan)
    estimate = simulated_estimate(path, rate_hz=estimate_rate_hz, kind=kind, seed=seed + 1)
    gt = cut_gaps(path, gaps=gaps, seed=seed + 2) if gaps else path
    features, associations = features_for(
        corners, rt=estimate.rt, seed=seed + 3, n_associations=n_associations
    )
    log = rec_log(duration_s, exponent=1.05, realtime_factor=0.4, seed=seed + 4)
    return DatasetFiles(
        gt_csv=write_trajectory(folder / "gt.csv", gt),
        gt_groundtruth_csv=write_groundtruth_csv(folder / "gt-groundtruth.csv", gt),
        gt_tum=write_tum(folder / "gt.tum", gt),
        estimate_csv=write_trajectory(folder / "estimate.csv", estimate.trajectory),
        estimate_tum=write_tum(folder / "estimate.tum", estimate.trajectory),
        corners=write_landmarks(folder / "corners.txt", corners),
        features=write_landmarks(folder / "features.txt", features),
        associations=write_associations(folder / "associations.txt", associations),
        rec=write_rec(folder / "rec.csv", log),
        relations=write_relations(folder / "gt.relations", relations_from_ground_truth(gt)),
        rt=estimate.rt,
    )
