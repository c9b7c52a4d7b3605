"""The demo's generated data (ground truth, relations, kidnaps), as engine objects and as bytes."""

from __future__ import annotations

import functools
import hashlib
import tempfile
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from catalog.models import (
    PoseSource,
)
from groundtruth.models import GroundTruthKind
from portal.demo.specs import (
    DATASET_BY_KEY,
    GT_RATE_HZ,
    KIDNAPS_PER_DATASET,
    LOCATION_BY_KEY,
    LOOP_MAX_DISTANCE_M,
    LOOP_MIN_DT_S,
    LOOP_RELATIONS,
    RELATION_STEP,
    DatasetSpec,
    DemoError,
)
from scoring.engine.data import Landmarks, Origin, Relations, Trajectory
from scoring.engine.se2 import relative
from scoring.engine.synthetic import (
    cut_gaps,
    floor_plan_corners,
    ground_truth_path,
    write_groundtruth_csv,
    write_landmarks,
    write_relations,
    write_trajectory,
)

# --------------------------------------------------------------------------------------------
# Files as bytes


def engine_file_bytes(writer: Callable[[Path, object], Path], value: object) -> bytes:
    """The bytes an engine writer produces for `value`.

    The engine's writers write to paths only; a private temporary folder keeps the demo's
    files byte-identical to what the generator writes elsewhere (benchmarks, tests).
    """
    with tempfile.TemporaryDirectory(prefix="rawseeds-demo-") as folder:
        return writer(Path(folder) / "file.txt", value).read_bytes()


def _kidnaps_bytes(timestamps: np.ndarray) -> bytes:
    # The engine has no writer for kidnap files (they are portal ground truth, not an engine
    # input): one Unix timestamp per line, microseconds as the poseGT has them.
    return "".join(f"{t:.6f}\n" for t in timestamps.tolist()).encode()


def sha256_hex(content: bytes) -> str:
    return hashlib.sha256(content).hexdigest()


# --------------------------------------------------------------------------------------------
# The generated data


@dataclass(frozen=True, eq=False)
class DemoData:
    """One demo dataset's truth: the gapless path (for BSs), the stored poseGT (with gaps),
    relations and kidnap timestamps."""

    path: Trajectory
    ground_truth: Trajectory
    relations: Relations
    kidnaps: np.ndarray


@functools.cache
def demo_corners(location_key: str) -> Landmarks:
    return floor_plan_corners(LOCATION_BY_KEY[location_key].plan)


@functools.cache
def demo_corners_bytes(location_key: str) -> bytes:
    return engine_file_bytes(write_landmarks, demo_corners(location_key))


@functools.cache
def demo_data(dataset_key: str) -> DemoData:
    spec = demo_dataset_spec(dataset_key)
    plan = LOCATION_BY_KEY[spec.location].plan
    path = ground_truth_path(
        duration_s=spec.duration_s,
        rate_hz=GT_RATE_HZ,
        start_time=spec.start.timestamp(),
        seed=spec.seed,
        plan=plan,
    )
    ground_truth = cut_gaps(path, gaps=spec.gaps, seed=spec.seed + 1)
    rng = np.random.default_rng(spec.seed + 2)
    return DemoData(
        path=path,
        ground_truth=ground_truth,
        relations=_relations(path, rng),
        kidnaps=_kidnaps(ground_truth, rng),
    )


def _relations(path: Trajectory, rng: np.random.Generator) -> Relations:
    """Relations like a RAWSEEDS .relations file: a chain of poses 0.2 s apart over the whole
    path (also across the poseGT's gaps, as the real ones come from the gapless GT-extended),
    and loop-closing pairs from different laps, some with t2 before t1."""
    poses = path.poses
    chain = np.arange(0, len(path), RELATION_STEP)
    first, second = chain[:-1], chain[1:]
    # Loop closures: places the robot came back to at least a minute later. One sample a
    # second is plenty to find them and keeps the distance matrix small.
    step = round(GT_RATE_HZ)
    sample = np.arange(0, len(path), step)
    xy, t = path.xy[sample], path.t[sample]
    distance = np.hypot(*(xy[:, None, :] - xy[None, :, :]).transpose(2, 0, 1))
    close = (distance < LOOP_MAX_DISTANCE_M) & (t[None, :] - t[:, None] > LOOP_MIN_DT_S)
    a, b = np.nonzero(close)
    if a.size:
        pick = np.unique(np.linspace(0, a.size - 1, min(LOOP_RELATIONS, a.size)).astype(int))
        loop_a, loop_b = sample[a[pick]], sample[b[pick]]
        # Half of them point back in time, as some real loop-closing relations do.
        backwards = rng.random(loop_a.size) < 0.5
        loop_a, loop_b = np.where(backwards, loop_b, loop_a), np.where(backwards, loop_a, loop_b)
        first, second = np.concatenate([first, loop_a]), np.concatenate([second, loop_b])
    return Relations(
        t1=path.t[first],
        t2=path.t[second],
        delta=relative(poses[first], poses[second]),
        origin=Origin(name="synthetic demo relations"),
    )


def _kidnaps(ground_truth: Trajectory, rng: np.random.Generator) -> np.ndarray:
    """KIDNAPS_PER_DATASET poseGT timestamps spread over the first three quarters of the
    poseGT, so that every localization run has poseGT after it."""
    n = len(ground_truth)
    nominal = np.linspace(0.05, 0.75, KIDNAPS_PER_DATASET) * (n - 1)
    jitter = rng.integers(-25, 26, size=KIDNAPS_PER_DATASET)
    rows = np.clip(np.round(nominal).astype(int) + jitter, 0, n - 1)
    return ground_truth.t[rows].copy()


def demo_dataset_spec(dataset_key: str) -> DatasetSpec:
    try:
        return DATASET_BY_KEY[dataset_key]
    except KeyError:
        known = ", ".join(DATASET_BY_KEY)
        raise DemoError(f"{dataset_key} is not a demo dataset ({known})") from None


@functools.cache
def demo_dataset_files(dataset_key: str) -> dict[str, tuple[str, str, bytes]]:
    """Ground-truth kind → (poseGT source, file name, content) for a demo dataset."""
    spec = demo_dataset_spec(dataset_key)
    data = demo_data(dataset_key)
    if spec.source == PoseSource.GROUNDTRUTH:
        pose = engine_file_bytes(write_groundtruth_csv, data.ground_truth)
    else:
        pose = engine_file_bytes(write_trajectory, data.ground_truth)
    return {
        GroundTruthKind.POSE: (spec.source, spec.pose_file_name, pose),
        GroundTruthKind.RELATIONS: (
            "",
            f"{spec.key}.relations",
            engine_file_bytes(write_relations, data.relations),
        ),
        GroundTruthKind.KIDNAPS: ("", f"{spec.key}.kidnaps", _kidnaps_bytes(data.kidnaps)),
    }
