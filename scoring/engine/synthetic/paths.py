"""The poseGT: a smooth robot path through a floor plan's corridors, sampled like a poseGT,
and the gaps indoor GROUNDTRUTH files have."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy.interpolate import CubicSpline
from scipy.ndimage import gaussian_filter1d

from scoring.engine.data import Origin, Trajectory
from scoring.engine.se2 import wrap
from scoring.engine.synthetic.plan import DEFAULT_PLAN, FloorPlan
from scoring.engine.synthetic.sampling import seconds, timestamps_us, unit_noise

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
_SMOOTHING_SAMPLES = CORNER_SMOOTHING_M / PATH_STEP_M
# Gaps drawn by `cut_gaps`: durations between these shares of the trajectory's duration.
GAP_SHARE = (0.02, 0.08)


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
    s, spline = _smooth_laps(plan, rng, laps)
    elapsed_at_s = _elapsed_at(s, spline, rng)
    # Start anywhere along the first lap, so that the first pose (and with it a BS's true RT)
    # is not the same corner of the plan for every seed.
    start_elapsed = float(np.interp(rng.uniform(0.0, lap_length), s, elapsed_at_s))
    if elapsed_at_s[-1] < start_elapsed + duration_s:
        raise RuntimeError("internal: the laps are shorter than the duration")

    start_us = round(start_time * 1e6)
    stamps = timestamps_us(rng, start_us, 0.0, duration_s, rate_hz)
    elapsed = (stamps - start_us) / 1e6
    along = np.interp(start_elapsed + elapsed, elapsed_at_s, s)
    xy = spline(along)
    tangent = spline(along, 1)
    path = Trajectory(
        t=seconds(stamps),
        xy=xy,
        theta=wrap(np.arctan2(tangent[:, 1], tangent[:, 0])),
        origin=Origin(name=f"synthetic poseGT (seed {seed})"),
        kind="synthetic",
    )
    if isinstance(gaps, int) and gaps == 0:
        return path
    return cut_gaps(path, gaps=gaps, seed=seed)


def _smooth_laps(
    plan: FloorPlan, rng: np.random.Generator, laps: int
) -> tuple[np.ndarray, CubicSpline]:
    """Arc lengths (K,) m and the spline of xy over them of `laps` laps with rounded corners."""
    waypoints = np.concatenate([_lap(plan, rng) for _ in range(laps)])
    _, dense = _resample_by_arc_length(waypoints, PATH_STEP_M)
    smooth = gaussian_filter1d(dense, _SMOOTHING_SAMPLES, axis=0, mode="nearest")
    step = np.hypot(*np.diff(smooth, axis=0).T)
    keep = np.concatenate([[True], step > 1e-9])
    smooth = smooth[keep]
    s = np.concatenate([[0.0], np.cumsum(step[keep[1:]])])
    return s, CubicSpline(s, smooth, axis=0)


def _elapsed_at(s: np.ndarray, spline: CubicSpline, rng: np.random.Generator) -> np.ndarray:
    """(K,) seconds from the path's start at each arc length `s`: the speed wanders around
    the cruising range and drops in turns, between MIN_SPEED_MS and MAX_SPEED_MS."""
    d1, d2 = spline(s, 1), spline(s, 2)
    curvature = np.abs(d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0]) / np.hypot(*d1.T) ** 3
    low, high = CRUISE_SPEED_MS
    # The cruising speed wanders over some 20 m of path, as an operator's joystick does.
    wander = unit_noise(rng, len(s), 1, 20.0 / PATH_STEP_M)[:, 0]
    cruise = np.clip((low + high) / 2.0 + wander * (high - low) / 4.0, low, high)
    speed = gaussian_filter1d(
        cruise / (1.0 + TURN_SLOWDOWN_M * curvature), _SMOOTHING_SAMPLES, mode="nearest"
    )
    speed = np.clip(speed, MIN_SPEED_MS, MAX_SPEED_MS)
    return np.concatenate([[0.0], np.cumsum(np.diff(s) * 2.0 / (speed[:-1] + speed[1:]))])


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
