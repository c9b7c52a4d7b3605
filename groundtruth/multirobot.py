"""Multi-robot datasets (D4.1, "Further BPs"): D4.1's consistency check on the components'
current poseGT, and the services that create a multi-robot dataset and keep its verdict.

The catalog holds the rows (`catalog.Dataset` marked `multirobot`, `catalog.DatasetComponent`);
this module is in groundtruth because the check reads the components' poseGT, and the catalog
may not import groundtruth. The check itself is the engine's (`scoring.engine.consistency`,
docs/consistency.md); here are its inputs, its bounds and what is stored of it.

Bounds (docs/reliability.md, "Multi-robot consistency check"): the check runs in the curator's
request and in the transaction that stores a component's amendment, so its input is capped at
MAX_COMPONENTS components of at most MAX_POSES poses each and MAX_TOTAL_POSES in all (two
one-hour components at 50 Hz, the largest real input, are 180,000 poses each: about 2.9 s to
read their files, 0.12 s for the check, 0.3 s for the shift search; `benchmarks/multirobot.py`).
The sizes are read from the versions' stored summaries, before any file is read.
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass

from django.contrib.auth.models import AbstractBaseUser
from django.db import transaction
from django.utils import timezone

from catalog.models import (
    BenchmarkProblem,
    BPInstance,
    ConsistencyVerdict,
    Dataset,
    DatasetComponent,
    EnvironmentType,
    Location,
)
from groundtruth.models import GroundTruthVersion
from groundtruth.selectors import headline_pose_version, multirobot_components, version_parse
from portal.errors import DomainError
from portal.roles import is_curator
from scoring.engine.consistency import (
    DEFAULT_CELL_M,
    DEFAULT_RANGE_M,
    DEFAULT_WINDOW_S,
    Component,
    ConsistencyResult,
    check_consistency,
)
from scoring.engine.consistency_shifts import suggest_shifts
from scoring.engine.errors import MeasureError

MIN_COMPONENTS = 2
MAX_COMPONENTS = 8
MAX_POSES = 200_000
# All components together: two one-hour components at 50 Hz, whatever their number.
MAX_TOTAL_POSES = 400_000
# The largest window and the smallest cell a curator may ask for: beyond them the grid and
# the time join grow without telling anything more (a window of 10 minutes is a session's
# third; a cell of 10 cm is below the poseGT's own accuracy).
MAX_WINDOW_S = 600.0
MIN_CELL_M = 0.1
MAX_CELL_M = 10.0
MAX_RANGE_M = 100.0
KEY_PATTERN = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]{0,59}$")


class MultiRobotError(DomainError):
    """A multi-robot dataset that cannot be checked or saved (the reason is the curator's)."""

    code = "multirobot_refused"


class MultiRobotInconsistent(MultiRobotError):
    """D4.1's condition holds: the dataset cannot come from a real multi-robot system."""

    code = "multirobot_inconsistent"

    def __init__(self, check: MultiRobotCheck):
        count = len(check.result.conflicts)
        super().__init__(
            f"the components are inconsistent (D4.1): {count} conflict(s), a robot passes "
            "where another observes at an overlapping time; change the shifts (Check suggests "
            "the smallest changes) and save again"
        )
        self.check = check


@dataclass(frozen=True)
class ComponentSpec:
    """A component as the curator gives it: a single-robot dataset, its shift (seconds: where
    its first pose falls on the common timeline) and its sensing range (m)."""

    dataset: Dataset
    shift_s: float = 0.0
    range_m: float = DEFAULT_RANGE_M


@dataclass(frozen=True)
class MultiRobotCheck:
    """The check of some components: the engine's inputs (named `R1 key`, `R2 key`, ... as
    `DatasetComponent.name`), the poseGT versions read, and the result."""

    specs: tuple[ComponentSpec, ...]
    components: tuple[Component, ...]
    versions: tuple[GroundTruthVersion, ...]
    result: ConsistencyResult
    location: Location


def component_name(order: int, dataset: Dataset) -> str:
    return f"R{order} {dataset.key}"


def _check_parameters(*, window_s: float, cell_m: float, specs: Sequence[ComponentSpec]) -> None:
    if not 0 < window_s <= MAX_WINDOW_S:
        raise MultiRobotError(
            f"the window must be above 0 and at most {MAX_WINDOW_S:g} s, got {window_s:g}"
        )
    if not MIN_CELL_M <= cell_m <= MAX_CELL_M:
        raise MultiRobotError(
            f"the cell must be {MIN_CELL_M:g} to {MAX_CELL_M:g} m, got {cell_m:g}"
        )
    for order, spec in enumerate(specs, start=1):
        if not 0 < spec.range_m <= MAX_RANGE_M:
            raise MultiRobotError(
                f"component {order}: the range must be above 0 and at most {MAX_RANGE_M:g} m, "
                f"got {spec.range_m:g}"
            )


def _components_location(specs: Sequence[ComponentSpec]) -> Location:
    """The one location of the components; refuses too few or too many components, a
    multi-robot dataset as a component and components of several locations."""
    if not MIN_COMPONENTS <= len(specs) <= MAX_COMPONENTS:
        raise MultiRobotError(
            f"a multi-robot dataset has {MIN_COMPONENTS} to {MAX_COMPONENTS} components, "
            f"got {len(specs)}"
        )
    for order, spec in enumerate(specs, start=1):
        if spec.dataset.multirobot:
            raise MultiRobotError(
                f"component {order}: {spec.dataset.key} is a multi-robot dataset; the "
                "components are single-robot datasets"
            )
    locations = {spec.dataset.location_id: spec.dataset.location for spec in specs}
    if len(locations) > 1:
        keys = ", ".join(f"{spec.dataset.key} ({spec.dataset.location.name})" for spec in specs)
        raise MultiRobotError(f"the components must be of one location, got {keys}")
    return next(iter(locations.values()))


def _poses(version: GroundTruthVersion) -> int:
    return int((version.summary or {}).get("poses", version.rows))


def _component_version(order: int, dataset: Dataset) -> GroundTruthVersion:
    version = headline_pose_version(dataset)
    if version is None:
        raise MultiRobotError(
            f"component {order}: {dataset.key} has no poseGT yet, which the check reads"
        )
    poses = _poses(version)
    if poses > MAX_POSES:
        raise MultiRobotError(
            f"component {order}: the poseGT of {dataset.key} holds {poses} poses, above the "
            f"check's limit of {MAX_POSES}"
        )
    return version


def multirobot_check(
    *,
    components: Sequence[ComponentSpec],
    window_s: float = DEFAULT_WINDOW_S,
    cell_m: float = DEFAULT_CELL_M,
) -> MultiRobotCheck:
    """D4.1's check of `components` on their current headline poseGT (bounded: module
    docstring). Raises MultiRobotError for input it refuses; the verdict is in `result`."""
    specs = tuple(components)
    location = _components_location(specs)
    _check_parameters(window_s=window_s, cell_m=cell_m, specs=specs)
    versions = tuple(
        _component_version(order, spec.dataset) for order, spec in enumerate(specs, start=1)
    )
    total = sum(_poses(version) for version in versions)
    if total > MAX_TOTAL_POSES:
        raise MultiRobotError(
            f"the components' poseGTs hold {total} poses in all, above the check's limit of "
            f"{MAX_TOTAL_POSES}"
        )
    engine_components = tuple(
        Component(
            name=component_name(order, spec.dataset),
            ground_truth=version_parse(version),
            shift_s=float(spec.shift_s),
            range_m=float(spec.range_m),
        )
        for order, (spec, version) in enumerate(zip(specs, versions, strict=True), start=1)
    )
    try:
        result = check_consistency(
            engine_components, range_m=DEFAULT_RANGE_M, window_s=window_s, cell_m=cell_m
        )
    except MeasureError as error:
        raise MultiRobotError(str(error)) from error
    return MultiRobotCheck(
        specs=specs,
        components=engine_components,
        versions=versions,
        result=result,
        location=location,
    )


def multirobot_suggest_shifts(check: MultiRobotCheck) -> list[float | None]:
    """Per component, in order, the shift closest to its own that clears every conflict
    (the engine's search, ±1 h in 1 s steps); None where no shift of the search clears it."""
    suggested = suggest_shifts(
        check.components,
        range_m=check.result.range_m,
        window_s=check.result.window_s,
        cell_m=check.result.cell_m,
    )
    return [suggested[component.name] for component in check.components]


def _check_key(key: str) -> str:
    key = key.strip()
    if not KEY_PATTERN.match(key):
        raise MultiRobotError(
            "the key is 1 to 60 letters, digits, '_', '.' or '-', starting with a letter or "
            f"digit, got {key!r}"
        )
    if Dataset.objects.filter(key=key).exists():
        raise MultiRobotError(f"a dataset {key} exists already: choose another key")
    return key


def _duration_s(check: MultiRobotCheck) -> float:
    """From the earliest shifted start to the last pose of any component (s)."""
    offsets = check.result.offsets_s
    return max(
        float(component.ground_truth.t.max()) + offsets[component.name]
        for component in check.components
    )


def multirobot_dataset_create(
    *,
    curator: AbstractBaseUser,
    key: str,
    description: str = "",
    components: Sequence[ComponentSpec],
    window_s: float = DEFAULT_WINDOW_S,
    cell_m: float = DEFAULT_CELL_M,
) -> Dataset:
    """Create a consistent multi-robot dataset with its components and its `multirobot-slam`
    and `multirobot-mapping` instances, in one transaction.

    Refused (MultiRobotError, nothing stored) unless the curator is a curator, the key is new,
    and the components pass `multirobot_check`'s rules; MultiRobotInconsistent when D4.1's
    condition holds. The dataset's environment is the components' (mixed where they differ),
    its sensor streams those every component has, its duration the common timeline's; it
    stores no poseGT (`groundtruth.selectors.multirobot_ground_truth` builds it).
    """
    if not is_curator(curator):
        raise MultiRobotError("only curators create multi-robot datasets")
    key = _check_key(key)
    check = multirobot_check(components=components, window_s=window_s, cell_m=cell_m)
    if not check.result.consistent:
        raise MultiRobotInconsistent(check)
    datasets = [spec.dataset for spec in check.specs]
    environments = {dataset.environment for dataset in datasets}
    with transaction.atomic():
        dataset = Dataset.objects.create(
            key=key,
            location=check.location,
            environment=environments.pop() if len(environments) == 1 else EnvironmentType.MIXED,
            duration_s=_duration_s(check),
            description=description.strip(),
            pose_sources=[],
            synthetic=any(d.synthetic for d in datasets),
            multirobot=True,
            consistency_window_s=check.result.window_s,
            consistency_cell_m=check.result.cell_m,
        )
        streams = set.intersection(*(set(d.sensor_streams.all()) for d in datasets))
        dataset.sensor_streams.set(streams)
        DatasetComponent.objects.bulk_create(
            DatasetComponent(
                multirobot=dataset,
                dataset=spec.dataset,
                order=order,
                shift_s=float(spec.shift_s),
                range_m=float(spec.range_m),
            )
            for order, spec in enumerate(check.specs, start=1)
        )
        for bp in BenchmarkProblem.objects.filter(multirobot=True):
            BPInstance.objects.create(bp=bp, dataset=dataset)
        _verdict_store(dataset, check=check)
    return dataset


def _verdict_store(dataset: Dataset, *, check: MultiRobotCheck | None, note: str = "") -> None:
    if check is None:
        dataset.consistency_verdict = ConsistencyVerdict.UNCHECKED
        dataset.consistency_conflicts = None
    else:
        consistent = check.result.consistent
        dataset.consistency_verdict = (
            ConsistencyVerdict.CONSISTENT if consistent else ConsistencyVerdict.INCONSISTENT
        )
        dataset.consistency_conflicts = len(check.result.conflicts)
    dataset.consistency_checked_at = timezone.now()
    dataset.consistency_note = note[:500]
    dataset.save(
        update_fields=[
            "consistency_verdict",
            "consistency_conflicts",
            "consistency_checked_at",
            "consistency_note",
        ]
    )


def multirobot_specs(dataset: Dataset) -> list[ComponentSpec]:
    return [
        ComponentSpec(dataset=c.dataset, shift_s=c.shift_s, range_m=c.range_m)
        for c in multirobot_components(dataset)
    ]


def multirobot_verdict_refresh(*, dataset: Dataset) -> Dataset:
    """Run the check again on the components' current poseGT and store its verdict (when,
    how many conflicts). Nothing else changes: an inconsistent dataset keeps its instances
    and BSs; the verdict tells. A check that cannot run stores "not checked" and why."""
    try:
        check = multirobot_check(
            components=multirobot_specs(dataset),
            window_s=dataset.consistency_window_s or DEFAULT_WINDOW_S,
            cell_m=dataset.consistency_cell_m or DEFAULT_CELL_M,
        )
    except MultiRobotError as error:
        _verdict_store(dataset, check=None, note=str(error))
    else:
        _verdict_store(dataset, check=check)
    return dataset


def multirobot_datasets_of_component(dataset: Dataset) -> list[Dataset]:
    """The multi-robot datasets `dataset` is a component of."""
    return list(Dataset.objects.filter(multirobot=True, components__dataset=dataset).distinct())
