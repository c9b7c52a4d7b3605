"""Seeding the demo's catalog part and its ground truth, idempotently."""

from __future__ import annotations

from dataclasses import dataclass
from typing import TextIO

from django.db import transaction

from catalog import rawseeds
from catalog.models import (
    BenchmarkProblem,
    BPInstance,
    Dataset,
    Location,
    SensorStream,
)
from groundtruth.models import GroundTruthKind, GroundTruthSeries
from groundtruth.selectors import series_current_version
from groundtruth.services import ground_truth_amend, ground_truth_series_get_or_create
from portal.demo.data import demo_corners_bytes, demo_data, demo_dataset_files, sha256_hex
from portal.demo.specs import (
    DATASETS,
    DEMO_AUTHOR,
    GT_RATE_HZ,
    LOCATION_BY_KEY,
    LOCATIONS,
    REGENERATED_JUSTIFICATION,
    SYNTHETIC_NOTE,
    DatasetSpec,
    DemoError,
    LocationSpec,
)

# --------------------------------------------------------------------------------------------
# Seeding the catalog and the ground truth


@dataclass(frozen=True)
class DemoBenchmark:
    """What `demo_benchmark_seed` left in the database.

    created: one line per object or ground-truth version it made; present: one line per one it
    found already there (a second seed has only these).
    """

    locations: tuple[Location, ...]
    datasets: tuple[Dataset, ...]
    created: tuple[str, ...]
    present: tuple[str, ...]


class SeedReport:
    def __init__(self, stdout: TextIO | None) -> None:
        self.stdout = stdout
        self.created: list[str] = []
        self.present: list[str] = []

    def made(self, line: str) -> None:
        self.created.append(line)
        self._write(f"created {line}")

    def found(self, line: str) -> None:
        self.present.append(line)
        self._write(f"present {line}")

    def _write(self, line: str) -> None:
        if self.stdout is not None:
            self.stdout.write(line + "\n")


def demo_benchmark_seed(*, stdout: TextIO | None = None) -> DemoBenchmark:
    """Create the demo benchmark, or find it: safe to run any number of times.

    Two synthetic locations with a corner list each, three synthetic datasets with their
    sensor streams, BP instances for all 7 BPs, and each dataset's poseGT (50 Hz, with gaps),
    relations and kidnap timestamps. Objects are found by key; a ground-truth series whose
    current version is the demo's file is left alone, as is one a curator amended since (the
    demo is where curators try amendments). One transaction: all or nothing in the database
    (a file stored before a later failure stays in storage, unreferenced).
    stdout: where to write a line per object (e.g. a management command's stdout).
    """
    report = SeedReport(stdout)
    # Generate every file first: the transaction (a write lock on SQLite) then only stores.
    for location_spec in LOCATIONS:
        demo_corners_bytes(location_spec.key)
    for dataset_spec in DATASETS:
        demo_dataset_files(dataset_spec.key)
    with transaction.atomic():
        streams = {stream.key: stream for stream in SensorStream.objects.all()}
        bps = list(BenchmarkProblem.objects.filter(multirobot=False))  # sessions only
        missing = {key for key, *_ in rawseeds.SENSOR_STREAMS} - set(streams)
        if missing or len(bps) < len(rawseeds.BENCHMARK_PROBLEMS):
            raise DemoError(
                "the catalog's sensor streams and BPs are missing: run `manage.py migrate` first"
            )
        locations = {spec.key: _location_get_or_create(spec, report=report) for spec in LOCATIONS}
        for spec in LOCATIONS:
            series = ground_truth_series_get_or_create(
                kind=GroundTruthKind.CORNERS, location=locations[spec.key]
            )
            _store(
                series,
                content=demo_corners_bytes(spec.key),
                file_name=f"{spec.key}-corners.txt",
                report=report,
            )
        datasets = []
        for spec in DATASETS:
            dataset = _dataset_get_or_create(
                spec, location=locations[spec.location], streams=streams, report=report
            )
            _instances_get_or_create(dataset, bps=bps, report=report)
            for kind, (source, file_name, content) in demo_dataset_files(spec.key).items():
                series = ground_truth_series_get_or_create(
                    kind=kind, dataset=dataset, source=source
                )
                _store(series, content=content, file_name=file_name, report=report)
            datasets.append(dataset)
    return DemoBenchmark(
        locations=tuple(locations.values()),
        datasets=tuple(datasets),
        created=tuple(report.created),
        present=tuple(report.present),
    )


def _location_get_or_create(spec: LocationSpec, *, report: SeedReport) -> Location:
    location, created = Location.objects.get_or_create(
        key=spec.key,
        defaults={"name": spec.name, "description": spec.description, "synthetic": True},
    )
    if not location.synthetic:
        # Never put generated ground truth into a real location that happens to have the key.
        raise DemoError(f"location {spec.key} exists and is not synthetic: not seeding it")
    (report.made if created else report.found)(f"location {spec.key} ({location.name})")
    return location


def _dataset_get_or_create(
    spec: DatasetSpec,
    *,
    location: Location,
    streams: dict[str, SensorStream],
    report: SeedReport,
) -> Dataset:
    data = demo_data(spec.key)
    description = (
        f"A synthetic {spec.environment} session of {spec.duration_s:.0f} s at "
        f"{location.name}: poseGT at {GT_RATE_HZ:.0f} Hz with {spec.gaps} gaps, RPE relations "
        f"and {len(data.kidnaps)} kidnap timestamps. " + SYNTHETIC_NOTE
    )
    dataset, created = Dataset.objects.get_or_create(
        key=spec.key,
        defaults={
            "location": location,
            "environment": spec.environment,
            "duration_s": spec.duration_s,
            "description": description,
            "pose_sources": [spec.source],
            "synthetic": True,
        },
    )
    if not dataset.synthetic or dataset.location_id != location.pk:
        raise DemoError(
            f"dataset {spec.key} exists and is not a synthetic dataset of {location.key}: "
            "not seeding it"
        )
    if created:
        like = LOCATION_BY_KEY[spec.location].like
        dataset.sensor_streams.set([streams[key] for key in rawseeds.dataset_streams(like)])
        report.made(f"dataset {spec.key} ({spec.environment}, {spec.duration_s:.0f} s)")
    else:
        report.found(f"dataset {spec.key}")
    return dataset


def _instances_get_or_create(
    dataset: Dataset, *, bps: list[BenchmarkProblem], report: SeedReport
) -> None:
    made = [BPInstance.objects.get_or_create(bp=bp, dataset=dataset)[1] for bp in bps]
    if any(made):
        report.made(f"{sum(made)} BP instances of {dataset.key}")
    if not all(made):
        report.found(f"{len(made) - sum(made)} BP instances of {dataset.key}")


def _store(
    series: GroundTruthSeries, *, content: bytes, file_name: str, report: SeedReport
) -> None:
    current = series_current_version(series)
    if current is not None and current.sha256 == sha256_hex(content):
        report.found(f"{series} v{current.number}")
        return
    if current is not None and (
        current.author_id is not None or current.author_name != DEMO_AUTHOR
    ):
        # A curator amended the demo ground truth: theirs stands, the demo does not undo it.
        report.found(f"{series} v{current.number} (amended by {current.author_name}: kept)")
        return
    amendment = ground_truth_amend(
        series=series,
        content=content,
        file_name=file_name,
        author=None,
        author_name=DEMO_AUTHOR,
        justification="" if current is None else REGENERATED_JUSTIFICATION,
    )
    version = amendment.version
    report.made(f"{series} v{version.number}: {version.rows} records")
