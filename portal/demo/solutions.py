"""The demo Benchmark Solutions: their files as bytes, and seeding them as scored BSs."""

from __future__ import annotations

import enum
import functools
from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType
from typing import TextIO

import numpy as np
from django.contrib.auth.models import AbstractBaseUser

from catalog.models import (
    BPInstance,
    Location,
)
from groundtruth.models import GroundTruthKind, GroundTruthSeries, GroundTruthVersion
from portal.demo.benchmark import SeedReport
from portal.demo.data import (
    demo_corners,
    demo_corners_bytes,
    demo_data,
    demo_dataset_files,
    demo_dataset_spec,
    engine_file_bytes,
    sha256_hex,
)
from portal.demo.specs import (
    ALGORITHMS,
    DATASETS,
    DEMO_ASSOCIATIONS,
    DEMO_AUTHORS,
    DEMO_DATASET_KEYS,
    LOCALIZATION_RUN_S,
    MONOCULAR_SCALE,
    SYNTHETIC_NOTE,
    AlgorithmSpec,
    DatasetSpec,
)
from scoring.engine.align import RT, RTSource
from scoring.engine.data import Landmarks, Trajectory
from scoring.engine.se2 import rotate, wrap
from scoring.engine.synthetic import (
    ESTIMATE_NOISE,
    EstimateKind,
    features_for,
    rec_log,
    simulated_estimate,
    write_associations,
    write_landmarks,
    write_rec,
    write_trajectory,
)
from scoring.services import submission_score
from submissions.models import Status, Submission
from submissions.services import (
    Details,
    RunUpload,
    Upload,
    submission_create_complete,
    submission_publish,
)

# --------------------------------------------------------------------------------------------
# The demo Benchmark Solutions


class DemoDocument(enum.IntEnum):
    """The D4.1 items of a BS that are documents, by item number."""

    ALGORITHM = 5
    OUTPUT_FORMAT = 8
    FEATURE_PROCEDURE = 12
    INTERPOLATION = 14
    RT = 15


@dataclass(frozen=True)
class DemoLocalizationRun:
    """One SLE run: the localization trajectory from a kidnap timestamp of another dataset of
    the same location, `t, x, y, theta` in the map frame (the SLAM dataset's BS frame)."""

    dataset_key: str
    kidnap_timestamp: float
    trajectory: bytes


@dataclass(frozen=True)
class DemoSolution:
    """The files and facts of one demo BS, ready to be submitted (not stored anywhere).

    key: unique among the BSs of a dataset ("demo-laser-slam"); bp_key: the BP it fits.
    trajectory (item 13): `t, x, y, theta`, BS frame (first pose 0, 0, 0), at the algorithm's
    own rate. features (item 10) `id x y` in the BS frame, ids unlike the corner ids;
    associations (item 11) `gt_id rec_id`; rec: `timestamp running_time`, seconds from the
    dataset's start, one line a second. documents: D4.1 item number → Markdown.
    rt: the true RT(first pose → GT frame), GT ≈ rt(BS), scale included; scale_known: whether
    the algorithm observes the scale (a monocular one does not: fit it); rt_source: how item 15
    says the RT is determined. corners_sha256: the corner list the features were made for.
    localization_runs: for SLE, one per kidnap timestamp of localization_dataset_key (another
    demo dataset of the location; none when the location has no other).
    """

    key: str
    title: str
    authors: str
    kind: EstimateKind
    dataset_key: str
    bp_key: str
    sensor_streams: tuple[str, ...]
    trajectory: bytes
    features: bytes
    associations: bytes
    rec: bytes
    documents: Mapping[int, bytes]
    rt: RT
    scale_known: bool
    rt_source: RTSource
    corners_sha256: str
    localization_algorithm: str
    localization_dataset_key: str | None
    localization_runs: tuple[DemoLocalizationRun, ...]

    def uploads(self) -> dict[str, tuple[str, bytes]]:
        """Every item of the BS as submissions expect it: item → (file name, bytes).

        Item 7 (the full output) is a small tar.gz of the trajectory, built deterministically.
        """
        items = {
            "trajectory": ("trajectory.csv", self.trajectory),
            "features": ("features.txt", self.features),
            "associations": ("associations.txt", self.associations),
            "rec": ("rec.txt", self.rec),
            "full_output": ("full-output.tar.gz", _full_output(self.trajectory)),
        }
        for number, content in self.documents.items():
            item = _DOCUMENT_ITEM[DemoDocument(number)]
            items[item] = (f"item{number:02d}-{item.replace('_', '-')}.md", content)
        if self.localization_runs:
            items["sle_algorithm"] = ("localization.md", _localization_document(self))
        return items

    def files(self) -> dict[str, bytes]:
        """Every file by a name fit for an upload."""
        named = {
            "trajectory.csv": self.trajectory,
            "features.txt": self.features,
            "associations.txt": self.associations,
            "rec.txt": self.rec,
        }
        for item, content in sorted(self.documents.items()):
            named[f"item{item:02d}-{DemoDocument(item).name.lower().replace('_', '-')}.md"] = (
                content
            )
        for number, run in enumerate(self.localization_runs, start=1):
            named[f"sle-{run.dataset_key}-run{number:02d}.csv"] = run.trajectory
        return named


_DOCUMENT_ITEM = {
    DemoDocument.ALGORITHM: "algorithm",
    DemoDocument.OUTPUT_FORMAT: "output_format",
    DemoDocument.FEATURE_PROCEDURE: "feature_procedure",
    DemoDocument.INTERPOLATION: "interpolation",
    DemoDocument.RT: "rt_explanation",
}


def _full_output(trajectory: bytes) -> bytes:
    """A tar.gz holding the trajectory: the same bytes on every call (no time stamps)."""
    import gzip
    import io
    import tarfile

    raw = io.BytesIO()
    with tarfile.open(fileobj=raw, mode="w", format=tarfile.USTAR_FORMAT) as archive:
        info = tarfile.TarInfo("output/trajectory.csv")
        info.size, info.mtime = len(trajectory), 0
        archive.addfile(info, io.BytesIO(trajectory))
    return gzip.compress(raw.getvalue(), mtime=0)


def _localization_document(solution: DemoSolution) -> bytes:
    return (
        f"# Localization algorithm (synthetic)\n\n{solution.localization_algorithm}\n\n"
        f"{SYNTHETIC_NOTE}\n"
    ).encode()


def demo_solutions(*, dataset_key: str) -> list[DemoSolution]:
    """The demo BSs of a demo dataset: dead reckoning, a laser SLAM and a monocular SLAM.

    Built from the same generated path as the dataset's poseGT (before its gaps were cut), so
    they score as their simulated algorithms are good: the laser SLAM within centimetres, dead
    reckoning drifting by metres, the monocular SLAM well once its scale is fitted.
    Deterministic: the same bytes on every call and machine.
    """
    return list(_solutions(dataset_key))


@functools.cache
def _solutions(dataset_key: str) -> tuple[DemoSolution, ...]:
    spec = demo_dataset_spec(dataset_key)
    data = demo_data(dataset_key)
    corners = demo_corners(spec.location)
    others = [
        other.key
        for other in DATASETS
        if other.location == spec.location and other.key != dataset_key
    ]
    localization_key = others[0] if others else None
    return tuple(
        _solution(algorithm, spec, data.path, corners, localization_key) for algorithm in ALGORITHMS
    )


def _solution(
    algorithm: AlgorithmSpec,
    spec: DatasetSpec,
    path: Trajectory,
    corners: Landmarks,
    localization_key: str | None,
) -> DemoSolution:
    """One demo BS: `algorithm` simulated along `path` (the dataset's gapless generated path),
    with a map of the location's `corners` and runs in the localization dataset if any."""
    dataset_key = spec.key
    seed = spec.seed + algorithm.seed_offset
    scale = MONOCULAR_SCALE if algorithm.kind is EstimateKind.MONOCULAR_SLAM else None
    estimate = simulated_estimate(
        path, rate_hz=algorithm.rate_hz, kind=algorithm.kind, seed=seed, scale=scale
    )
    features, associations = features_for(
        corners,
        rt=estimate.rt,
        noise_m=algorithm.feature_noise_m,
        seed=seed + 1,
        n_associations=DEMO_ASSOCIATIONS,
    )
    log = rec_log(
        spec.duration_s,
        exponent=algorithm.rec_exponent,
        realtime_factor=algorithm.realtime_factor,
        seed=seed + 2,
    )
    runs = ()
    if localization_key is not None:
        runs = _localization_runs(
            algorithm, map_rt=estimate.rt, dataset_key=localization_key, seed=seed + 3
        )
    scale_known = algorithm.kind is not EstimateKind.MONOCULAR_SLAM
    return DemoSolution(
        key=f"demo-{algorithm.kind.value}",
        title=f"Demo {algorithm.name} on {dataset_key} (synthetic)",
        authors=DEMO_AUTHORS,
        kind=algorithm.kind,
        dataset_key=dataset_key,
        bp_key=algorithm.bp,
        sensor_streams=algorithm.streams,
        trajectory=engine_file_bytes(write_trajectory, estimate.trajectory),
        features=engine_file_bytes(write_landmarks, features),
        associations=engine_file_bytes(write_associations, associations),
        rec=engine_file_bytes(write_rec, log),
        documents=_documents(
            algorithm, spec=spec, rt=estimate.rt, seed=seed, scale_known=scale_known
        ),
        rt=estimate.rt,
        scale_known=scale_known,
        rt_source=RTSource.VALUE if scale_known else RTSource.FIT_TRAJECTORY,
        corners_sha256=sha256_hex(demo_corners_bytes(spec.location)),
        localization_algorithm=algorithm.localization,
        localization_dataset_key=localization_key,
        localization_runs=runs,
    )


def _localization_runs(
    algorithm: AlgorithmSpec, *, map_rt: RT, dataset_key: str, seed: int
) -> tuple[DemoLocalizationRun, ...]:
    """One run per kidnap timestamp of `dataset_key`, in the frame of the map (map_rt: the
    SLAM BS's RT, GT ≈ map_rt(map))."""
    data = demo_data(dataset_key)
    path = data.path
    runs = []
    for number, kidnap in enumerate(data.kidnaps.tolist()):
        inside = (path.t >= kidnap) & (path.t <= kidnap + LOCALIZATION_RUN_S)
        stretch = Trajectory(
            t=path.t[inside], xy=path.xy[inside], theta=path.theta[inside], kind="synthetic"
        )
        scale = MONOCULAR_SCALE if algorithm.kind is EstimateKind.MONOCULAR_SLAM else None
        run = simulated_estimate(
            stretch,
            rate_hz=algorithm.rate_hz,
            kind=algorithm.kind,
            seed=seed + number,
            scale=scale,
        )
        trajectory = run.trajectory
        if algorithm.kind is not EstimateKind.DEAD_RECKONING:
            # The run's own frame → GT frame (its true RT) → map frame (inverse of map_rt):
            # a SLAM algorithm relocalized in its map, with its own noise.
            gt_xy = run.rt.apply_points(trajectory.xy)
            gt_theta = run.rt.apply_headings(trajectory.theta)
            map_xy = rotate(gt_xy - np.array([map_rt.x, map_rt.y]), -map_rt.theta) / map_rt.scale
            trajectory = Trajectory(
                t=trajectory.t, xy=map_xy, theta=wrap(gt_theta - map_rt.theta), kind="synthetic"
            )
        runs.append(
            DemoLocalizationRun(
                dataset_key=dataset_key,
                kidnap_timestamp=kidnap,
                trajectory=engine_file_bytes(write_trajectory, trajectory),
            )
        )
    return tuple(runs)


def _documents(
    algorithm: AlgorithmSpec, *, spec: DatasetSpec, rt: RT, seed: int, scale_known: bool
) -> Mapping[int, bytes]:
    banner = (
        "> **Synthetic demo.** This Benchmark Solution was made by the portal's demo generator "
        "from a simulated algorithm of the scoring engine (`scoring/engine/synthetic/`); it "
        "is not the output of a real algorithm, and the dataset is not RAWSEEDS data.\n"
    )
    title = f"Demo {algorithm.name} on {spec.key} (synthetic)"
    units = "metres" if scale_known else "BS units of unknown scale"
    method = _method_text(algorithm, scale_known=scale_known)
    rt_text = _rt_text(rt, scale_known=scale_known)
    texts = {
        DemoDocument.ALGORITHM: (
            f"# {title}: algorithm (item 5)\n\n{banner}\n{method}\n\n"
            f"Settings: output at {algorithm.rate_hz:g} Hz; sensor streams "
            f"{', '.join(algorithm.streams)}; generator seed {seed}. Running the portal's "
            "`demo_solutions` again replicates it exactly.\n"
        ),
        DemoDocument.OUTPUT_FORMAT: (
            f"# {title}: output format (item 8)\n\n{banner}\n"
            f"- `trajectory.csv`: `timestamp, x, y, theta` (Unix seconds, {units} in the BS "
            "frame, radians), first pose at 0, 0, 0.\n"
            f"- `features.txt`: `id x y`, the reconstructed corners in the BS frame ({units}).\n"
            "- `associations.txt`: `gt_id rec_id`, mappingGT corner to feature.\n"
            "- `rec.txt`: `timestamp running_time`, seconds from the dataset's start.\n"
            "- `sle-*.csv`: localization runs, `timestamp, x, y, theta` in the map frame.\n"
        ),
        DemoDocument.FEATURE_PROCEDURE: (
            f"# {title}: features (item 12)\n\n{banner}\n"
            "The map is corner-based: each feature is a mappingGT corner moved into the BS "
            f"frame, with noise of {algorithm.feature_noise_m} m in x and y; 10% of the corners "
            "are missing and 5% of the features are spurious. "
            f"{DEMO_ASSOCIATIONS} reconstructed corners are associated.\n"
        ),
        DemoDocument.INTERPOLATION: (
            f"# {title}: interpolation (item 14)\n\n{banner}\n"
            f"Poses are given at the algorithm's own {algorithm.rate_hz:g} Hz timestamps, not "
            "at the poseGT's: interpolate x and y linearly and theta along the shorter arc, "
            "as the portal does.\n"
        ),
        DemoDocument.RT: f"# {title}: RT (item 15)\n\n{banner}\n{rt_text}",
    }
    # Read-only: demo_solutions hands out the same (cached) solutions to every caller.
    return MappingProxyType({int(item): text.encode() for item, text in texts.items()})


def _method_text(algorithm: AlgorithmSpec, *, scale_known: bool) -> str:
    """How the simulated algorithm works (item 5)."""
    noise = ESTIMATE_NOISE[algorithm.kind]
    if algorithm.kind is EstimateKind.DEAD_RECKONING:
        return (
            "Wheel odometry integrated from the first pose, nothing else: the odometry reads "
            "1% long and its heading drifts a little per metre, on top of a random walk of "
            f"{noise.position_m} m and {noise.heading_rad} rad per square-root metre travelled. "
            "Its map: the corners the laser sees, placed with the odometry's uncertainty (item 12)."
        )
    method = (
        f"A simulated {algorithm.name}: the true path in the BS frame with smooth bounded "
        f"noise of {noise.position_m} m in x and y and {noise.heading_rad} rad in theta "
        "(correlated over 2 s, growing from zero over the first 5 s)."
    )
    if not scale_known:
        method += (
            " A single camera cannot observe scale: the output is in BS units, "
            f"{MONOCULAR_SCALE} of them per metre, a factor the algorithm does not know."
        )
    return method


def _rt_text(rt: RT, *, scale_known: bool) -> str:
    """The RT and how it is known (item 15)."""
    if scale_known:
        rt_text = (
            "The RT is known exactly: the generator knows the true first pose. Its value "
            "(x, y in metres, theta in radians, scale):\n\n"
        )
    else:
        rt_text = (
            "The scale is not known (monocular): the RT, scale included, is to be fitted to "
            "the poseGT (least squares over the whole trajectory). For checking, the "
            "generator's true value (x, y in metres, theta in radians, scale):\n\n"
        )
    rt_text += (
        f"    x = {rt.x:.6f}\n    y = {rt.y:.6f}\n    theta = {rt.theta:.6f}\n"
        f"    scale = {rt.scale:.6f}\n"
    )
    return rt_text


DEMO_SUBMITTER = "demo-author"


def demo_solutions_seed(*, stdout: TextIO | None = None) -> list[int]:
    """Submit, score and publish the demo BSs of every demo dataset; returns their ids.

    They belong to a `demo-author` account without a usable password. A BS already there
    (same owner and title) is left alone, so the seed can run again. Scored in this process
    rather than by a worker, so that the first look at the portal already shows numbers.
    """
    from django.contrib.auth import get_user_model

    report = SeedReport(stdout)
    user_model = get_user_model()
    owner, created = user_model.objects.get_or_create(
        username=DEMO_SUBMITTER, defaults={"email": "demo-author@rawseeds.invalid"}
    )
    if created:
        owner.set_unusable_password()
        owner.save(update_fields=["password"])
    ids = []
    for dataset_key in DEMO_DATASET_KEYS:
        location = Location.objects.get(key=demo_dataset_spec(dataset_key).location)
        corners = (
            GroundTruthSeries.objects.get(kind=GroundTruthKind.CORNERS, location=location)
            .versions.order_by("number")
            .first()
        )
        for solution in demo_solutions(dataset_key=dataset_key):
            existing = Submission.objects.filter(owner=owner, title=solution.title).first()
            if existing is not None:
                report.found(f"demo BS {solution.title}")
                ids.append(existing.pk)
                continue
            submission = _submit_demo_solution(solution, owner=owner, corners=corners)
            submission_score(submission_id=submission.pk)
            submission.refresh_from_db()
            if submission.status == Status.SCORED:
                submission_publish(submission=submission, user=owner)
            report.made(f"demo BS {solution.title}: {submission.status}")
            ids.append(submission.pk)
    return ids


def _submit_demo_solution(
    solution: DemoSolution, *, owner: AbstractBaseUser, corners: GroundTruthVersion | None
) -> Submission:
    """The demo BS submitted as `owner`'s, its associations against the `corners` version."""
    uploads = solution.uploads()
    instance = BPInstance.objects.get(bp__key=solution.bp_key, dataset__key=solution.dataset_key)
    details = Details(
        bp_instance=instance,
        title=solution.title,
        authors=[solution.authors],
        corresponding_name="Demo author (synthetic)",
        corresponding_email="demo-author@rawseeds.invalid",
        sensor_streams=list(solution.sensor_streams),
        scale_known=solution.scale_known,
        features_derived="feature_procedure" in uploads,
        trajectory_interpolated="interpolation" in uploads,
        rt_source=solution.rt_source.value,
        rt_value=(solution.rt.x, solution.rt.y, solution.rt.theta)
        if solution.rt_source is RTSource.VALUE
        else None,
        mapping_gt_version=corners.number if corners is not None else None,
    )
    runs = [
        RunUpload(
            dataset=run.dataset_key,
            kidnap=run.kidnap_timestamp,
            upload=Upload(f"sle-{run.dataset_key}-{number:02d}.csv", run.trajectory),
        )
        for number, run in enumerate(solution.localization_runs, start=1)
    ]
    return submission_create_complete(
        owner=owner,
        details=details,
        files={item: Upload(name, content) for item, (name, content) in uploads.items()},
        runs=runs,
    )


def demo_cache_clear() -> None:
    """Forget the generated demo data kept in memory, so that the next call builds it again
    (for tests of determinism, and a long-lived process after the generator changed)."""
    for cached in (demo_corners, demo_corners_bytes, demo_data, demo_dataset_files, _solutions):
        cached.cache_clear()
