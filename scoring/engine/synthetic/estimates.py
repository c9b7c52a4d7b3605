"""Simulated Benchmark Solutions: a BS trajectory in its own frame, for three kinds of
algorithm, with the truth about it (its RT, scale and noise)."""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from scoring.engine.align import RT
from scoring.engine.data import Origin, Trajectory
from scoring.engine.interpolate import GAP_S, interpolate
from scoring.engine.se2 import relative, rotate, wrap
from scoring.engine.synthetic.sampling import seconds, timestamps_us, unit_noise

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
    _check_truth(ground_truth, kind, scale)
    rng = np.random.default_rng(seed)
    noise = noise or ESTIMATE_NOISE[kind]
    times = _estimate_times(rng, ground_truth, rate_hz, times)
    clean = interpolate(ground_truth, times).poses  # (M, 3) in the GT frame
    first = clean[0]
    if kind is EstimateKind.DEAD_RECKONING:
        poses = _dead_reckoning(rng, clean, noise)
        factor = 1.0
    else:
        poses, factor = _slam_poses(rng, clean, times, noise, kind, scale)
    trajectory = Trajectory(
        t=times,
        xy=poses[:, :2],
        theta=poses[:, 2],
        origin=Origin(name=f"synthetic {kind.value} BS (seed {seed})"),
        kind="synthetic",
    )
    rt = RT(x=float(first[0]), y=float(first[1]), theta=float(first[2]), scale=1.0 / factor)
    return SimulatedEstimate(trajectory=trajectory, rt=rt, kind=kind, noise=noise)


def _check_truth(ground_truth: Trajectory, kind: EstimateKind, scale: float | None) -> None:
    if ground_truth.theta is None:
        raise ValueError("a simulated estimate needs a ground truth with orientation")
    if len(ground_truth) > 1 and np.max(np.diff(ground_truth.t)) > GAP_S:
        raise ValueError(
            "the ground truth has gaps, which a BS would not have: simulate the estimate from "
            "the gapless path, then cut the gaps from the ground truth (cut_gaps)"
        )
    if scale is not None and kind is not EstimateKind.MONOCULAR_SLAM:
        raise ValueError("only a monocular BS has a scale factor")


def _estimate_times(
    rng: np.random.Generator, ground_truth: Trajectory, rate_hz: float, times: np.ndarray | None
) -> np.ndarray:
    """(M,) s: the BS's timestamps, drawn at rate_hz inside the path's span, or `times`."""
    t0, t1 = float(ground_truth.t[0]), float(ground_truth.t[-1])
    if times is None:
        start_us = round(t0 * 1e6)
        phase = rng.uniform(0.2, 0.8) / rate_hz
        stamps = timestamps_us(rng, start_us, phase, t1 - t0, rate_hz)
        return seconds(stamps[stamps <= round(t1 * 1e6)])
    times = np.array(times, dtype=np.float64)
    if times[0] < t0 or times[-1] > t1 or np.any(np.diff(times) <= 0):
        raise ValueError("times must increase strictly inside the ground truth's span")
    return times


def _slam_poses(
    rng: np.random.Generator,
    clean: np.ndarray,
    times: np.ndarray,
    noise: NoiseModel,
    kind: EstimateKind,
    scale: float | None,
) -> tuple[np.ndarray, float]:
    """(M, 3) poses of a SLAM BS in its frame from the clean (M, 3) path, with smooth bounded
    noise, and its scale factor (BS units per metre: 1 unless monocular)."""
    local = relative(clean[0], clean)  # the clean path in the BS frame
    local[0] = 0.0  # exactly, not up to the rounding of first⁻¹ ⊕ first
    n = len(times)
    period = float(np.median(np.diff(times))) if n > 1 else 1.0
    unit = unit_noise(rng, n, 3, NOISE_CORRELATION_S / period)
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
    return poses, factor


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
