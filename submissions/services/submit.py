"""Submitting a draft: the daily quota, the items D4.1 requires, and the state `queued`."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from types import MappingProxyType

from django.contrib.auth import get_user_model
from django.contrib.auth.models import AbstractBaseUser
from django.db import transaction
from django.db.models import prefetch_related_objects
from django.utils import timezone

from catalog.models import Measure
from groundtruth.selectors import location_has_corners, version_parse
from portal.stored import stored_bytes
from scoring.engine import readers
from scoring.engine.align import associated_points
from scoring.engine.errors import ScoringError
from submissions.models import (
    DATA_ITEMS,
    GivenMap,
    Item,
    RTSource,
    Status,
    Submission,
    SubmissionFile,
)
from submissions.scoreability import submission_scoring_problems
from submissions.selectors import Quota, quota_of
from submissions.services.details import text_problems
from submissions.services.errors import SubmissionError, SubmissionInvalid
from submissions.services.ownership import locked_own
from submissions.services.robots import missing_robots, robots_fit_corners
from submissions.signals import submission_queued


class SubmissionQuotaExceeded(SubmissionError):
    """The user's daily submission quota is used up; `retry_after` is in seconds (from now
    to the next UTC midnight, when it resets)."""

    def __init__(self, quota: Quota):
        super().__init__(
            f"daily submission quota reached: {quota.used} of {quota.limit} BSs submitted "
            "today (UTC); it resets at 00:00 UTC, and BSs whose scoring failed do not count.",
            code="quota_exceeded",
        )
        self.quota = quota
        self.retry_after = max(1.0, (quota.resets_at - timezone.now()).total_seconds())


def submission_quota_check(*, user: AbstractBaseUser) -> None:
    """Refuse at once if the user's quota is used up (no lock: a cheap early answer before
    a request's files are read; `submission_submit` decides under its lock)."""
    quota = quota_of(user)
    if quota.remaining <= 0:
        raise SubmissionQuotaExceeded(quota)


def _lock_user(user: AbstractBaseUser) -> None:
    """Serialise the submissions of one user until the transaction ends, so that two
    concurrent ones cannot both see the last place of the quota free."""
    get_user_model().objects.select_for_update().only("pk").get(pk=user.pk)


def _mandatory_measures(submission: Submission) -> frozenset[str]:
    """The measures the BS's BP instance makes mandatory (`scoring.admissibility` decides the
    same); a BP that lists none has D4.1's ATE and REC, the measure registry's default."""
    instance = submission.bp_instance
    has_corners = instance.bp.mandatory_depends_on_corners and location_has_corners(
        instance.dataset.location
    )
    keys = instance.bp.mandatory_on(has_corners=has_corners)
    return frozenset((Measure.ATE, Measure.REC)) if keys is None else keys


def missing_items(submission: Submission) -> list[tuple[str, str]]:
    """(item, why) for every item D4.1 requires that the draft lacks, in item order.

    What is mandatory follows the BP's rule, as `submissions.requirements` shows it on the
    form: the trajectory where ATE is mandatory, REC where REC is, the map where ME is, the
    map choice (and item 9 for the mappingGT) for a BP solved in a given map."""
    # Read through .all(): a list of drafts prefetches them (submissions_listed_of).
    present = {file.item for file in submission.files.all()}
    mandatory = _mandatory_measures(submission)
    required: list[tuple[str, str]] = [
        (Item.ALGORITHM, "item 5 is required"),
        (Item.FULL_OUTPUT, "item 7 is required"),
        (Item.OUTPUT_FORMAT, "item 8 is required"),
    ]
    multirobot = submission.bp_instance.dataset.multirobot
    given_map = _given_map_missing(submission)
    if given_map is not None:
        required.append(given_map)
    if Measure.ATE in mandatory and not multirobot:
        required.append((Item.TRAJECTORY, "item 13 is required: ATE is mandatory"))
    required.append((Item.RT_EXPLANATION, "item 15 is required"))
    if Measure.REC in mandatory:
        required.append((Item.REC, "the REC file is required: REC is mandatory"))
    required += _map_required(submission, mandatory, present)
    if submission.trajectory_interpolated:
        required.append(
            (Item.INTERPOLATION, "item 14 is required: the trajectory was interpolated")
        )
    if submission.localization_runs.all():
        required.append((Item.SLE_ALGORITHM, "SLE runs need the localization algorithm's document"))
    if multirobot:
        required += missing_robots(submission, needed=Measure.ATE in mandatory)
    return _missing(required, present)


def _map_required(
    submission: Submission, mandatory: frozenset[str], present: set[str]
) -> list[tuple[str, str]]:
    """Items 10-12 where they apply: for ME when mandatory, as a pair, for a corner RT."""
    if not _map_applicable(submission):
        return []
    required = []
    if Measure.ME in mandatory:
        required.append((Item.FEATURES, "item 10 is required: ME is mandatory"))
        required.append((Item.ASSOCIATIONS, "item 11 is required: ME is mandatory"))
    if Item.FEATURES in present or Item.ASSOCIATIONS in present:
        required.append((Item.FEATURES, "item 10 goes with the associations (item 11)"))
        required.append((Item.ASSOCIATIONS, "item 11 goes with the features (item 10)"))
    if submission.features_derived:
        required.append((Item.FEATURE_PROCEDURE, "item 12 is required: the features were derived"))
    multirobot = submission.bp_instance.dataset.multirobot
    if submission.rt_source == RTSource.FIT_CORNERS or (
        multirobot and robots_fit_corners(submission)
    ):
        required.append((Item.FEATURES, "an RT fitted to the corners needs the features"))
        required.append((Item.ASSOCIATIONS, "an RT fitted to the corners needs the associations"))
    return required


def _missing(required: list[tuple[str, str]], present: set[str]) -> list[tuple[str, str]]:
    seen: set[str] = set()
    missing = []
    for item, why in required:
        if item not in present and item not in seen:
            seen.add(item)
            missing.append((item, why))
    return missing


def _given_map_missing(submission: Submission) -> tuple[str, str] | None:
    """A BS of a BP solved in a given map must name it; the mappingGT as the map, its version."""
    if not submission.bp_instance.bp.in_given_map:
        return None
    if not submission.given_map:
        return (
            "given_map",
            "the map the robot localized in is required: the mappingGT drawings of the "
            "location, or a map the BS supplies",
        )
    if submission.given_map == GivenMap.MAPPING_GT and submission.mapping_gt_version_id is None:
        return (
            "mapping_gt_version",
            "item 9 is required: name the mappingGT version that was the map",
        )
    return None


def _map_applicable(submission: Submission) -> bool:
    """Items 10 and 11 apply, unless the mappingGT drawings are the map (self-localization)."""
    return submission.given_map != GivenMap.MAPPING_GT


def _check_map_material(submission: Submission, tables: Mapping[str, object]) -> None:
    """Associations must name known corners and features (D4.1: "each id known"). The
    features and associations are `tables`' where given (read by this transaction's upload
    checks), else read back from storage."""
    files = {f.item: f for f in submission.files.all() if f.item in DATA_ITEMS}
    if Item.ASSOCIATIONS not in files or not _map_applicable(submission):
        return
    if submission.mapping_gt_version is None:
        raise SubmissionError(
            "item 9: name the mappingGT version the associations refer to",
            field="mapping_gt_version",
        )
    features = _table(tables, files[Item.FEATURES], readers.read_landmarks)
    associations = _table(tables, files[Item.ASSOCIATIONS], readers.read_associations)
    corners = version_parse(submission.mapping_gt_version)
    associated_points(features, corners, associations)  # the engine's own id check


def _table(tables: Mapping[str, object], record: SubmissionFile, read: Callable) -> object:
    if record.item in tables:
        return tables[record.item]
    return read(stored_bytes(record.file), name=record.original_name)


NO_TABLES: Mapping[str, object] = MappingProxyType({})


def submission_submit(
    *, submission: Submission, user: AbstractBaseUser, tables: Mapping[str, object] = NO_TABLES
) -> Submission:
    """Commit the BS and its state `queued` in one transaction; scoring is enqueued on commit.

    `tables`: what the upload checks of this same transaction read of the draft's small
    tables (`Attached.tables`: features, associations, REC), which the checks here then take
    instead of reading the stored files back (only for files attached in this transaction:
    a stored file's table is read from storage).

    Every path that submits (the form, the API's create and submit, the client) comes here,
    so the daily quota is checked here, under a lock of the user's row that is held until
    the commit: concurrent submissions of one user pass one at a time and each counts the
    ones committed before it (SubmissionQuotaExceeded past the quota).
    """
    with transaction.atomic():
        _lock_user(user)  # before the BS's row: always the same order, no deadlock
        locked = locked_own(submission, user, draft=True)
        # The draft's files, read once for the checks below (missing items, map, scoring).
        prefetch_related_objects([locked], "files")
        quota = quota_of(user)
        if quota.remaining <= 0:
            raise SubmissionQuotaExceeded(quota)
        # A draft copied from a BS stored before text items were checked still holds its text.
        unsafe = text_problems(locked)
        if unsafe:
            raise SubmissionInvalid(unsafe)
        missing = missing_items(locked)
        if missing:
            item, why = missing[0]
            raise SubmissionError(why, field=item, code="incomplete")
        try:
            _check_map_material(locked, tables)
        except ScoringError as error:  # a bad file, or an association naming an unknown id
            raise SubmissionError(str(error), field=Item.ASSOCIATIONS) from error
        # What would only fail on the worker, frozen: refused here, as the review page shows.
        unscoreable = submission_scoring_problems(locked, rec_read=Item.REC in tables)
        if unscoreable:
            first = unscoreable[0]
            raise SubmissionError(first.message, field=first.field, code="not_scoreable")
        now = timezone.now()
        locked.status = Status.QUEUED
        locked.submitted_at = now
        locked.attempts = 0
        locked.failure = ""
        locked.save()
        submission_queued.send(sender=Submission, submission=locked)  # scoring enqueues it
    return locked
