"""A Benchmark Solution (BS): the 15 items of D4.1 plus what the measures need.

Items 1–4 and the choices (RT source, scale, conditional items) are fields of `Submission`;
every uploaded item is a `SubmissionFile` (one per item), the SLE runs are `LocalizationRun`s.
PostgreSQL is the source of truth for the state, `draft → queued → scoring → scored | failed`,
and every change of state goes through `submissions.services`.
"""

from __future__ import annotations

from django.conf import settings
from django.db import models
from django.db.models import Q
from django.urls import reverse

from catalog.models import BPInstance, Dataset, DatasetComponent, GivenMap, SensorStream
from groundtruth.models import GroundTruthVersion


class Status(models.TextChoices):
    DRAFT = "draft", "draft"
    QUEUED = "queued", "queued"
    SCORING = "scoring", "scoring"
    SCORED = "scored", "scored"
    FAILED = "failed", "failed"


FAILED_NEXT_STEP = (
    "It will not be retried; copy it into a new draft, fix the files and submit again."
)


class RTSource(models.TextChoices):
    """Item 15: how RT(1st pose → GT frame) was determined (values of scoring.engine.RTSource)."""

    VALUE = "value", "submitted value"
    FIT_TRAJECTORY = "fit-trajectory", "least-squares fit of the trajectory to the poseGT"
    FIT_CORNERS = "fit-corners", "fit of the features to the mappingGT corners"


class Item(models.TextChoices):
    """The uploaded items, named by their number in D4.1's list."""

    ALGORITHM = "algorithm", "5 · algorithm and its settings"
    SOURCE_CODE = "source_code", "6 · source code (optional)"
    FULL_OUTPUT = "full_output", "7 · full output of the algorithm"
    OUTPUT_FORMAT = "output_format", "8 · format of the full output"
    FEATURES = "features", "10 · map features (id x y)"
    ASSOCIATIONS = "associations", "11 · associations (gt_id rec_id)"
    FEATURE_PROCEDURE = "feature_procedure", "12 · how the features were derived"
    TRAJECTORY = "trajectory", "13 · trajectory (timestamp x y theta)"
    INTERPOLATION = "interpolation", "14 · how poses were interpolated"
    RT_EXPLANATION = "rt_explanation", "15 · how RT was determined"
    REC = "rec", "REC running times (timestamp running_time)"
    SLE_ALGORITHM = "sle_algorithm", "SLE · the localization algorithm"


DOCUMENT_ITEMS = frozenset(
    {
        Item.ALGORITHM,
        Item.OUTPUT_FORMAT,
        Item.FEATURE_PROCEDURE,
        Item.INTERPOLATION,
        Item.RT_EXPLANATION,
        Item.SLE_ALGORITHM,
    }
)
ARCHIVE_ITEMS = frozenset({Item.SOURCE_CODE, Item.FULL_OUTPUT})
DATA_ITEMS = frozenset({Item.FEATURES, Item.ASSOCIATIONS, Item.TRAJECTORY, Item.REC})


class Submission(models.Model):
    owner = models.ForeignKey(
        settings.AUTH_USER_MODEL, on_delete=models.PROTECT, related_name="submissions"
    )
    bp_instance = models.ForeignKey(
        BPInstance, on_delete=models.PROTECT, related_name="submissions"
    )
    # Items 1–3.
    title = models.CharField(max_length=200)
    authors = models.JSONField(default=list, help_text="Item 2: the authors, in order.")
    corresponding_name = models.CharField(max_length=150)
    corresponding_email = models.EmailField()
    faculty_name = models.CharField(max_length=150, blank=True)
    faculty_email = models.EmailField(blank=True)
    # Item 9: the corner list the features were associated with.
    mapping_gt_version = models.ForeignKey(
        GroundTruthVersion, null=True, blank=True, on_delete=models.PROTECT, related_name="+"
    )
    sensor_streams = models.ManyToManyField(SensorStream, related_name="submissions")
    scale_known = models.BooleanField(default=True)
    features_derived = models.BooleanField(
        default=False, help_text="The output is not corner-based: item 12 applies."
    )
    trajectory_interpolated = models.BooleanField(
        default=False, help_text="Poses were interpolated to the poseGT rate: item 14 applies."
    )
    rt_source = models.CharField(
        max_length=20, choices=RTSource.choices, default=RTSource.FIT_TRAJECTORY
    )
    given_map = models.CharField(
        max_length=12,
        choices=GivenMap.choices,
        blank=True,
        default="",
        help_text="Self-localization: the map the robot localized in (blank for other BPs).",
    )
    rt_x = models.FloatField(null=True, blank=True)
    rt_y = models.FloatField(null=True, blank=True)
    rt_theta = models.FloatField(null=True, blank=True)

    status = models.CharField(max_length=10, choices=Status.choices, default=Status.DRAFT)
    published = models.BooleanField(default=False)
    published_at = models.DateTimeField(null=True, blank=True)
    # Scoring bookkeeping: a worker holds a lease while it scores; the sweep re-enqueues a BS
    # whose lease ran out (its worker died) and ends it as failed after MAX_ATTEMPTS.
    attempts = models.PositiveSmallIntegerField(default=0)
    lease_until = models.DateTimeField(null=True, blank=True)
    current_measure = models.CharField(max_length=10, blank=True)
    failure = models.TextField(blank=True, help_text="Why scoring failed, in words.")
    # A failed BS is never retried: its author copies it into a new draft, fixes it and
    # submits again. SET_NULL: removing the original (an admin's act) leaves the copy whole.
    copied_from = models.ForeignKey(
        "self",
        null=True,
        blank=True,
        on_delete=models.SET_NULL,
        related_name="copies",
        help_text="The BS this draft was copied from.",
    )

    created_at = models.DateTimeField(auto_now_add=True)
    updated_at = models.DateTimeField(auto_now=True)
    submitted_at = models.DateTimeField(null=True, blank=True)
    scored_at = models.DateTimeField(null=True, blank=True)

    class Meta:
        ordering = ["-created_at"]
        indexes = [
            models.Index(fields=["status", "lease_until"], name="bs_status_lease"),
            models.Index(fields=["published", "bp_instance"], name="bs_published_instance"),
            models.Index(fields=["owner", "-created_at"], name="bs_owner_created"),
        ]
        constraints = [
            models.CheckConstraint(
                condition=~Q(published=True) | Q(status="scored"),
                name="only_scored_bs_published",
            ),
            models.CheckConstraint(
                condition=~Q(rt_source="value")
                | Q(rt_x__isnull=False, rt_y__isnull=False, rt_theta__isnull=False),
                name="rt_value_given",
            ),
        ]

    def __str__(self) -> str:
        return self.title

    def get_absolute_url(self) -> str:
        return reverse("submissions:detail", args=[self.pk])

    @property
    def is_draft(self) -> bool:
        return self.status == Status.DRAFT

    @property
    def in_progress(self) -> bool:
        return self.status in (Status.QUEUED, Status.SCORING)

    @property
    def failure_notice(self) -> str:
        """What a failed BS says on its page, in the API and in the client: the reason, and
        that no retry is coming (the attempts count suggested one); empty unless failed."""
        if self.status != Status.FAILED:
            return ""
        reasons = [line.strip().rstrip(".") for line in self.failure.splitlines() if line.strip()]
        reason = "; ".join(reasons) or "no reason was recorded"
        return f"Scoring failed: {reason}. {FAILED_NEXT_STEP}"


def _item_file_name(instance: SubmissionFile, filename: str) -> str:
    # Generated names only; the submitter's file name lives in original_name.
    return f"submissions/{instance.submission_id}/{instance.item}-{instance.sha256[:16]}"


class SubmissionFile(models.Model):
    submission = models.ForeignKey(Submission, on_delete=models.CASCADE, related_name="files")
    item = models.CharField(max_length=20, choices=Item.choices)
    file = models.FileField(upload_to=_item_file_name, max_length=255)
    original_name = models.CharField(max_length=255)
    content_type = models.CharField(max_length=100, help_text="As detected from the content.")
    sha256 = models.CharField(max_length=64)
    size = models.PositiveBigIntegerField()
    # What the content check found (`records`; a trajectory's `time_span`, Unix s), so that
    # the review page and submit need not read a file of up to 256 MB again.
    summary = models.JSONField(default=dict, blank=True)
    uploaded_at = models.DateTimeField(auto_now_add=True)

    class Meta:
        ordering = ["submission", "item"]
        constraints = [
            models.UniqueConstraint(fields=["submission", "item"], name="one_file_per_item")
        ]

    def __str__(self) -> str:
        return f"{self.get_item_display()} of {self.submission}"


def _run_file_name(instance: LocalizationRun, filename: str) -> str:
    return f"submissions/{instance.submission_id}/sle-{instance.sha256[:16]}"


class LocalizationRun(models.Model):
    """An SLE run: the localization trajectory from one kidnap timestamp of one dataset."""

    submission = models.ForeignKey(
        Submission, on_delete=models.CASCADE, related_name="localization_runs"
    )
    dataset = models.ForeignKey(Dataset, on_delete=models.PROTECT, related_name="+")
    kidnap = models.FloatField(help_text="Unix seconds: the kidnap timestamp the run starts at.")
    file = models.FileField(upload_to=_run_file_name, max_length=255)
    original_name = models.CharField(max_length=255)
    sha256 = models.CharField(max_length=64)
    size = models.PositiveBigIntegerField()

    class Meta:
        ordering = ["dataset__key", "kidnap"]
        constraints = [
            models.UniqueConstraint(
                fields=["submission", "dataset", "kidnap"], name="one_run_per_kidnap"
            )
        ]

    def __str__(self) -> str:
        return f"SLE run {self.dataset.key}@{self.kidnap}"


def _robot_file_name(instance: RobotTrajectory, filename: str) -> str:
    return f"submissions/{instance.submission_id}/robot-{instance.sha256[:16]}"


class RobotTrajectory(models.Model):
    """Item 13 of one robot of a multi-robot BS: the trajectory of one component dataset, on
    the multi-robot dataset's common timeline, with its own item 15 (how its RT to the GT
    frame was found, and its value)."""

    submission = models.ForeignKey(
        Submission, on_delete=models.CASCADE, related_name="robot_trajectories"
    )
    component = models.ForeignKey(DatasetComponent, on_delete=models.PROTECT, related_name="+")
    file = models.FileField(upload_to=_robot_file_name, max_length=255)
    original_name = models.CharField(max_length=255)
    sha256 = models.CharField(max_length=64)
    size = models.PositiveBigIntegerField()
    summary = models.JSONField(default=dict, blank=True)
    rt_source = models.CharField(
        max_length=20, choices=RTSource.choices, default=RTSource.FIT_TRAJECTORY
    )
    rt_x = models.FloatField(null=True, blank=True)
    rt_y = models.FloatField(null=True, blank=True)
    rt_theta = models.FloatField(null=True, blank=True)

    class Meta:
        ordering = ["submission", "component__order"]
        constraints = [
            models.UniqueConstraint(
                fields=["submission", "component"], name="one_trajectory_per_robot"
            ),
            models.CheckConstraint(
                condition=~Q(rt_source="value")
                | Q(rt_x__isnull=False, rt_y__isnull=False, rt_theta__isnull=False),
                name="robot_rt_value_given",
            ),
        ]

    def __str__(self) -> str:
        return f"trajectory of {self.component.name}"


class RequestKey(models.Model):
    """An `Idempotency-Key` of the API request that created `submission`, with a fingerprint
    of that request, so that its retries get the same BS instead of a second one.

    Written in the transaction that creates the BS: a COMMIT lost on the way loses both, and
    a concurrent duplicate waits on the unique constraint until the first request ends.
    """

    owner = models.ForeignKey(settings.AUTH_USER_MODEL, on_delete=models.CASCADE, related_name="+")
    key = models.CharField(max_length=255)
    fingerprint = models.CharField(
        max_length=64, help_text="sha256 of the request's details, SLE runs and files' sha256s."
    )
    submission = models.ForeignKey(Submission, on_delete=models.CASCADE, related_name="+")
    created_at = models.DateTimeField(auto_now_add=True, db_index=True)

    class Meta:
        constraints = [models.UniqueConstraint(fields=["owner", "key"], name="one_request_per_key")]

    def __str__(self) -> str:
        return f"request key {self.key!r} of {self.submission}"
