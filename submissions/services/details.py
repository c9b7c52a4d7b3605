"""The details of a BS (items 1–4, 9, 15 and the submitter's choices): their rules, and how
they are written into a Submission."""

from __future__ import annotations

from dataclasses import dataclass, field

from catalog.models import BPInstance, SensorStream
from groundtruth.models import GroundTruthKind, GroundTruthVersion
from groundtruth.selectors import location_has_corners
from scoring.engine.text import text_problem
from submissions.models import GivenMap, RTSource, Submission
from submissions.services.errors import SubmissionError, SubmissionInvalid


@dataclass
class Details:
    """Items 1–4, 9 and the submitter's choices (what the first steps of the form collect)."""

    bp_instance: BPInstance | None  # None only for `details_problems` (not chosen yet)
    title: str
    authors: list[str]
    corresponding_name: str
    corresponding_email: str
    faculty_name: str = ""
    faculty_email: str = ""
    sensor_streams: list[str] = field(default_factory=list)
    scale_known: bool = True
    features_derived: bool = False
    trajectory_interpolated: bool = False
    rt_source: str = RTSource.FIT_TRAJECTORY
    rt_value: tuple[float, float, float] | None = None
    mapping_gt_version: int | None = None
    given_map: str = ""  # GivenMap, for a BP solved in a given map (self-localization)


@dataclass(frozen=True)
class _Catalog:
    """What the details name in the catalog, read once for both the rules and the writing:
    the dataset's sensor streams by key, and the mappingGT version of item 9 (None: none
    named, or the location has no such version)."""

    streams: dict[str, SensorStream]
    version: GroundTruthVersion | None


def _catalog(details: Details) -> _Catalog | None:
    if details.bp_instance is None:
        return None
    streams = {s.key: s for s in details.bp_instance.dataset.sensor_streams.all()}
    version = _mapping_version(details) if details.mapping_gt_version is not None else None
    return _Catalog(streams=streams, version=version)


def details_problems(details: Details) -> list[SubmissionError]:
    """Every rule of items 1–4, 9, 15 and the choices that `details` breaks, in form order.

    Stores nothing. `details.bp_instance` may be None (not chosen yet): the rules that need
    it are then left for later.
    """
    return _problems(details, _catalog(details))


def _problems(details: Details, catalog: _Catalog | None) -> list[SubmissionError]:
    problems: list[SubmissionError] = []

    def problem(message: str, field: str) -> None:
        problems.append(SubmissionError(message, field=field))

    problems += text_problems(details)
    if not details.title.strip():
        problem("item 1: the BS needs a title", "title")
    if not [a for a in details.authors if a.strip()]:
        problem("item 2: name at least one author", "authors")
    if not details.corresponding_name.strip() or not details.corresponding_email.strip():
        problem(
            "item 3: the corresponding author's name and email are required",
            "corresponding_email",
        )
    if bool(details.faculty_name.strip()) != bool(details.faculty_email.strip()):
        problem(
            "item 3: give both the faculty person's name and email, or neither", "faculty_email"
        )
    problems += _rt_problems(details)
    if details.bp_instance is None or catalog is None:
        return problems
    streams = _streams_problem(details.bp_instance, details.sensor_streams, catalog.streams)
    if streams is not None:
        problems.append(streams)
    if details.mapping_gt_version is not None and catalog.version is None:
        dataset = details.bp_instance.dataset
        problem(
            f"item 9: {dataset.location} has no mappingGT version {details.mapping_gt_version}",
            "mapping_gt_version",
        )
    return problems + _given_map_problems(details)


def _given_map_problems(details: Details) -> list[SubmissionError]:
    """The map choice: a known value, for a BP solved in a given map; the mappingGT drawings
    only where the location has them, and then no RT fitted to corners (items 10, 11 are not
    applicable). Left blank it is asked at submit (`missing_items`)."""
    bp = details.bp_instance.bp
    if not details.given_map:
        return []
    if details.given_map not in GivenMap.values:
        known = ", ".join(GivenMap.values)
        message = f"unknown map {details.given_map!r}: it is one of {known}"
        return [SubmissionError(message, field="given_map")]
    if not bp.in_given_map:
        message = f"{bp.name} is not solved in a given map: leave the map choice out"
        return [SubmissionError(message, field="given_map")]
    if details.given_map != GivenMap.MAPPING_GT:
        return []
    problems = []
    location = details.bp_instance.dataset.location
    if not location_has_corners(location):
        message = f"{location} has no mappingGT corner list: the map must be the BS's own"
        problems.append(SubmissionError(message, field="given_map"))
    if details.rt_source == RTSource.FIT_CORNERS:
        message = (
            "an RT fitted to the corners needs items 10 and 11, not applicable when the "
            "mappingGT drawings are the map: give the RT as a value or fit the trajectory"
        )
        problems.append(SubmissionError(message, field="rt_source"))
    return problems


def _rt_problems(details: Details) -> list[SubmissionError]:
    """Item 15: the RT source, and the value it needs when it is given as one."""
    if details.rt_source not in RTSource.values:
        return [SubmissionError(f"unknown RT source {details.rt_source!r}", field="rt_source")]
    problems = []
    if details.rt_source == RTSource.VALUE:
        if details.rt_value is None:
            problems.append(
                SubmissionError(
                    "item 15: an RT given as a value needs x, y and theta", field="rt_value"
                )
            )
        if not details.scale_known:
            problems.append(
                SubmissionError(
                    "a BS without known scale has its scale fitted: choose a fit as RT source",
                    field="rt_source",
                )
            )
    return problems


CORRESPONDING = ("corresponding_name", "corresponding_email")


def text_problems(details: Details | Submission) -> list[SubmissionError]:
    """The text items that hold a control or bidi character (scoring.engine.text)."""
    problems = []
    for text, what, where in _texts(details):
        why = text_problem(text, what=what)
        if why is not None:
            problems.append(SubmissionError(why, field=where))
    return problems


def _texts(details: Details | Submission) -> list[tuple[str, str, str]]:
    """(text, its name in a message, its field) of every text item another person reads."""
    return [
        (details.title, "item 1: the title", "title"),
        *(
            (author, f"item 2: author {number}", "authors")
            for number, author in enumerate(details.authors, start=1)
        ),
        (details.corresponding_name, "item 3: the corresponding author's name", CORRESPONDING[0]),
        (details.corresponding_email, "item 3: the corresponding author's email", CORRESPONDING[1]),
        (details.faculty_name, "item 3: the faculty person's name", "faculty_name"),
        (details.faculty_email, "item 3: the faculty person's email", "faculty_email"),
    ]


def _mapping_version(details: Details) -> GroundTruthVersion | None:
    return GroundTruthVersion.objects.filter(
        series__kind=GroundTruthKind.CORNERS,
        series__location=details.bp_instance.dataset.location_id,
        number=details.mapping_gt_version,
    ).first()


def _streams_problem(
    instance: BPInstance, streams: list[str], of_dataset: dict[str, SensorStream]
) -> SubmissionError | None:
    dataset = instance.dataset
    available = sorted(of_dataset)
    unknown = sorted(set(streams) - set(available))
    if unknown:
        return SubmissionError(
            f"{', '.join(unknown)}: not a sensor stream of {dataset.key} "
            f"(it has {', '.join(available)})",
            field="sensor_streams",
        )
    if not streams:
        return SubmissionError("name the sensor streams the BS used", field="sensor_streams")
    try:
        _check_streams_fit_bp(instance, set(streams))
    except SubmissionError as error:
        return error
    return None


def apply_details(submission: Submission, details: Details) -> list[SensorStream]:
    catalog = _catalog(details)
    problems = _problems(details, catalog)
    if problems:
        raise SubmissionInvalid(problems)
    title = details.title.strip()
    available = catalog.streams
    version = catalog.version
    submission.bp_instance = details.bp_instance
    submission.title = title[:200]
    submission.authors = [a.strip() for a in details.authors if a.strip()]
    submission.corresponding_name = details.corresponding_name.strip()
    submission.corresponding_email = details.corresponding_email.strip()
    submission.faculty_name = details.faculty_name.strip()
    submission.faculty_email = details.faculty_email.strip()
    submission.scale_known = details.scale_known
    submission.features_derived = details.features_derived
    submission.trajectory_interpolated = details.trajectory_interpolated
    submission.rt_source = details.rt_source
    submission.rt_x, submission.rt_y, submission.rt_theta = details.rt_value or (None,) * 3
    submission.mapping_gt_version = version
    submission.given_map = details.given_map if details.bp_instance.bp.in_given_map else ""
    return [available[key] for key in details.sensor_streams]


def _check_streams_fit_bp(instance: BPInstance, used: set[str]) -> None:
    bp = instance.bp
    if bp.any_two_streams:
        sensing = used - {"imu", "odometry"}
        if len(sensing) < 1 or len(used) < 2:
            raise SubmissionError(
                f"{bp.name} uses streams from more than one sensor", field="sensor_streams"
            )
        return
    allowed = set(bp.sensor_streams.values_list("key", flat=True))
    extra = sorted(used - allowed)
    if extra:
        raise SubmissionError(
            f"{bp.name} uses {', '.join(sorted(allowed))} only: {', '.join(extra)} "
            "belongs to another BP (Multisensor SLAM combines streams)",
            field="sensor_streams",
        )
    required = allowed - {"imu", "odometry"}
    if not required & used:
        raise SubmissionError(
            f"{bp.name} is solved from {', '.join(sorted(required))}", field="sensor_streams"
        )
