"""Score records: one per (BS, measure, poseGT source, GT versions, engine version).

The unique constraint is what makes scoring idempotent: a second run of the same BS against
the same ground truth with the same engine finds its rows and stores nothing.
"""

from __future__ import annotations

from django.db import models

from catalog.models import Measure
from groundtruth.models import GroundTruthVersion
from submissions.models import Submission


def gt_key_of(versions: list[GroundTruthVersion]) -> str:
    """A canonical text of the GT versions a score was computed against (sorted ids)."""
    return ",".join(str(pk) for pk in sorted(v.pk for v in versions))


def _arrays_file_name(instance: Score, filename: str) -> str:
    return (
        f"scores/{instance.submission_id}/{instance.measure}-{instance.gt_source or 'none'}-"
        f"{instance.gt_key.replace(',', '_') or 'none'}-{instance.engine_version}.npz"
    )


class Score(models.Model):
    submission = models.ForeignKey(Submission, on_delete=models.CASCADE, related_name="scores")
    measure = models.CharField(max_length=10, choices=Measure.choices)
    gt_source = models.CharField(
        max_length=12, blank=True, help_text="The poseGT source (ATE, SLE, RPE); empty for ME, REC."
    )
    gt_versions = models.ManyToManyField(GroundTruthVersion, related_name="scores", blank=True)
    gt_key = models.CharField(max_length=200, help_text="Sorted ids of gt_versions.")
    engine_version = models.CharField(max_length=20)
    headline = models.BooleanField(
        default=True, help_text="The figure the score table shows for this measure."
    )
    summary = models.JSONField(
        null=True, blank=True, help_text="The engine's summary, as python -m scoring prints it."
    )
    error = models.TextField(blank=True, help_text="Why this measure could not be computed.")
    arrays = models.FileField(upload_to=_arrays_file_name, max_length=255, blank=True)
    created_at = models.DateTimeField(auto_now_add=True)

    class Meta:
        ordering = ["submission", "measure", "-created_at"]
        constraints = [
            models.UniqueConstraint(
                fields=["submission", "measure", "gt_source", "gt_key", "engine_version"],
                name="one_score_per_gt_and_engine",
            )
        ]
        indexes = [models.Index(fields=["submission", "measure", "headline"])]

    def __str__(self) -> str:
        return f"{self.get_measure_display()} of {self.submission_id} ({self.gt_source or '-'})"

    @property
    def ok(self) -> bool:
        return self.summary is not None and not self.error


# The copied catalog sort keys of each sort of the table by the catalog (TableEntry's fields).
SORT_COPIES = {
    "bp": ("bp_order_copy", "bp_key_copy"),
    "dataset": ("dataset_key_copy",),
    "location": ("location_name_copy",),
}


class TableEntry(models.Model):
    """A BS's row of the score table: its headline figures, kept beside the scores so that the
    table sorts, groups and pages in SQL whatever the number of BSs (indexes on every sort and
    group). Refreshed by `scoring.table.table_entry_refresh` whenever the BS's scores change.
    """

    submission = models.OneToOneField(
        Submission, primary_key=True, on_delete=models.CASCADE, related_name="table_entry"
    )
    owner_id_copy = models.BigIntegerField(db_index=True, help_text="For visibility filters.")
    published = models.BooleanField(default=False)
    bp = models.ForeignKey("catalog.BenchmarkProblem", on_delete=models.PROTECT, related_name="+")
    dataset = models.ForeignKey("catalog.Dataset", on_delete=models.PROTECT, related_name="+")
    location = models.ForeignKey("catalog.Location", on_delete=models.PROTECT, related_name="+")
    environment = models.CharField(max_length=10)
    sensors = models.CharField(max_length=200, help_text="Sensor streams used, sorted, '+'-joined.")
    title = models.CharField(max_length=200)
    authors = models.CharField(max_length=500)
    submitted_at = models.DateTimeField(null=True)
    ate_mean = models.FloatField(null=True, help_text="Against the headline poseGT source.")
    ate_source = models.CharField(
        max_length=12, blank=True, help_text="The headline poseGT source behind ate_mean."
    )
    # The ATE mean against each poseGT source the dataset has (ate_mean is one of them), so
    # that the table sorts and picks bests by any source in SQL (`?source=extended`).
    ate_groundtruth = models.FloatField(null=True, help_text="ATE mean against GROUNDTRUTH.")
    ate_gps = models.FloatField(null=True, help_text="ATE mean against RTK-GPS.")
    ate_extended = models.FloatField(null=True, help_text="ATE mean against GT-extended.")
    rpe_translation = models.FloatField(null=True)
    rpe_rotation = models.FloatField(null=True)
    me_mean = models.FloatField(null=True)
    me_abs_mean = models.FloatField(null=True, help_text="|ME mean|: what 'better' sorts on.")
    sle_mean = models.FloatField(null=True)
    rec_realtime_factor = models.FloatField(null=True)
    rec_shape = models.CharField(max_length=20, blank=True)
    admissible = models.BooleanField(default=False)
    figures = models.JSONField(
        default=dict,
        help_text="Every headline figure of every measure (the figures above among them): a "
        "measure without a column of its own is sorted on from here (scoring.measures).",
    )
    vectors = models.JSONField(
        default=dict,
        help_text="The D4.1 vector behind each figure (ATE per source: ate_<source>).",
    )
    gt_versions = models.JSONField(default=list, help_text="Labels of the GT versions used.")
    engine_versions = models.JSONField(
        default=list, help_text="The engine versions of the scores behind the figures."
    )
    rescoring = models.BooleanField(default=False, help_text="A re-scoring is running.")
    updated_at = models.DateTimeField(auto_now=True)
    # The catalog's sort keys of the row's BP, dataset and location, copied so that the table
    # sorted by them is an index walk of a page (ordered through the join, every row was
    # sorted: 60–290 ms of SQL at 100,000 rows; the indexes: migration 0012, PostgreSQL only).
    # Written by the database, whatever wrote the row or renamed the catalog's (triggers:
    # `scoring.sort_copies`); the values given here are overwritten.
    bp_order_copy = models.IntegerField(default=0, help_text="Its BP's order (a copy).")
    bp_key_copy = models.CharField(max_length=40, blank=True, help_text="Its BP's key (a copy).")
    dataset_key_copy = models.CharField(
        max_length=60, blank=True, help_text="Its dataset's key (a copy)."
    )
    location_name_copy = models.CharField(
        max_length=100, blank=True, help_text="Its location's name (a copy)."
    )

    class Meta:
        indexes = [
            models.Index(fields=[field], name=f"table_{field}")
            for field in (
                "ate_mean",
                "rpe_translation",
                "rpe_rotation",
                "me_abs_mean",
                "sle_mean",
                "rec_realtime_factor",
                "ate_groundtruth",
                "ate_gps",
                "ate_extended",
                "submitted_at",
                "title",
                "environment",
                "sensors",
            )
        ] + [
            models.Index(fields=["published", "bp", "dataset"], name="table_published_bp_dataset"),
            models.Index(fields=["location", "dataset"], name="table_location_dataset"),
            # The rows written last first (the public ones: table_public_updated_at, below).
            models.Index(fields=["updated_at"], name="table_updated_at"),
            # The public rows' MAX(updated_at): the public table's version.
            models.Index(
                fields=["updated_at"],
                condition=models.Q(published=True),
                name="table_public_updated_at",
            ),
        ]

    def __str__(self) -> str:
        return f"table row of {self.submission_id}"


# The figures a group's best is the minimum of (`Column.best_by` of every typed figure column).
SUMMARY_FIGURES = (
    "ate_mean",
    "ate_groundtruth",
    "ate_gps",
    "ate_extended",
    "rpe_translation",
    "rpe_rotation",
    "me_abs_mean",
    "sle_mean",
    "rec_realtime_factor",
)


class TableSummary(models.Model):
    """The score table's rows counted by cell (publication, BP, dataset, location,
    environment, sensor streams): how many, and the minimum of each figure, so that a view's
    counts and bests are read from a few hundred cells instead of every row
    (`scoring.score_table.queries`). Kept by PostgreSQL triggers on TableEntry (migration
    0009): every statement that inserts, updates or deletes rows counts their cells again in
    its own transaction, whatever wrote it (a service, a bulk update, a cascade)."""

    published = models.BooleanField()
    bp = models.ForeignKey("catalog.BenchmarkProblem", on_delete=models.CASCADE, related_name="+")
    dataset = models.ForeignKey("catalog.Dataset", on_delete=models.CASCADE, related_name="+")
    location = models.ForeignKey("catalog.Location", on_delete=models.CASCADE, related_name="+")
    environment = models.CharField(max_length=10)
    sensors = models.CharField(max_length=200)
    count = models.BigIntegerField()
    ate_mean = models.FloatField(null=True)
    ate_groundtruth = models.FloatField(null=True)
    ate_gps = models.FloatField(null=True)
    ate_extended = models.FloatField(null=True)
    rpe_translation = models.FloatField(null=True)
    rpe_rotation = models.FloatField(null=True)
    me_abs_mean = models.FloatField(null=True)
    sle_mean = models.FloatField(null=True)
    rec_realtime_factor = models.FloatField(null=True)

    class Meta:
        constraints = [
            models.UniqueConstraint(
                fields=["published", "bp", "dataset", "location", "environment", "sensors"],
                name="table_summary_cell",
            )
        ]

    def __str__(self) -> str:
        return f"{self.count} table rows of a cell"


class TableDeletions(models.Model):
    """How many rows ever left the public score table (one row, id 1): deleted (counted by a
    receiver of TableEntry's post_delete) or hidden (`table_entry_publish`). With the
    published rows' MAX(updated_at) it makes the public table's version in two index
    look-ups, where COUNT(*) read every row (scoring.table.table_version)."""

    deleted = models.BigIntegerField(default=0)


class RescoringStatus(models.TextChoices):
    PENDING = "pending", "pending"
    RUNNING = "running", "running"
    DONE = "done", "done"
    FAILED = "failed", "failed"


class RescoringReason(models.TextChoices):
    AMENDMENT = "amendment", "ground-truth amendment"
    ENGINE = "engine", "engine upgrade"


class Rescoring(models.Model):
    """The re-scoring of every BS affected by one new ground-truth version (`version`), or of
    every BS whose current scores come from an older engine (`engine_version`, the engine the
    BSs are re-scored with: `scoring.outdated`)."""

    reason = models.CharField(
        max_length=10, choices=RescoringReason.choices, default=RescoringReason.AMENDMENT
    )
    version = models.OneToOneField(
        GroundTruthVersion,
        on_delete=models.PROTECT,
        related_name="rescoring",
        null=True,
        blank=True,
    )
    engine_version = models.CharField(
        max_length=20, blank=True, help_text="The engine an engine re-scoring scores with."
    )
    started_by = models.CharField(max_length=150, blank=True)
    created_at = models.DateTimeField(auto_now_add=True)
    total = models.PositiveIntegerField(default=0)

    class Meta:
        ordering = ["-created_at"]
        constraints = [
            # An amendment names its version and no engine; an engine upgrade the reverse.
            models.CheckConstraint(
                condition=(
                    models.Q(
                        reason=RescoringReason.AMENDMENT,
                        version__isnull=False,
                        engine_version="",
                    )
                    | (
                        models.Q(reason=RescoringReason.ENGINE, version__isnull=True)
                        & ~models.Q(engine_version="")
                    )
                ),
                name="rescoring_reason_matches",
            )
        ]

    def __str__(self) -> str:
        if self.reason == RescoringReason.ENGINE:
            return f"re-scoring with engine {self.engine_version}"
        return f"re-scoring after {self.version}"


class RescoringEntry(models.Model):
    """One affected BS: its figures before and after, and the state of its re-scoring."""

    rescoring = models.ForeignKey(Rescoring, on_delete=models.CASCADE, related_name="entries")
    submission = models.ForeignKey(Submission, on_delete=models.CASCADE, related_name="+")
    status = models.CharField(
        max_length=10, choices=RescoringStatus.choices, default=RescoringStatus.PENDING
    )
    attempts = models.PositiveSmallIntegerField(default=0)
    lease_until = models.DateTimeField(null=True, blank=True)
    before = models.JSONField(default=dict, help_text="Headline figures and rank before.")
    after = models.JSONField(default=dict, help_text="Headline figures and rank after.")
    message = models.TextField(blank=True)
    finished_at = models.DateTimeField(null=True, blank=True)

    class Meta:
        ordering = ["rescoring", "submission_id"]
        constraints = [
            models.UniqueConstraint(
                fields=["rescoring", "submission"], name="one_entry_per_bs_and_rescoring"
            )
        ]
        indexes = [models.Index(fields=["status", "lease_until"], name="rescoring_status_lease")]

    def __str__(self) -> str:
        return f"{self.rescoring}: BS {self.submission_id}"


class ScoreCharts(models.Model):
    """A score's charts as the BS page shows them (`scoring.drawn_charts`), drawn once: by the
    worker right after scoring, or by the page when they are missing. A score is immutable,
    so are the files and GT versions it names: its charts change only with the way they are
    drawn (`drawing`) and, for ME's map, with the RT of the BS's headline ATE
    (`ate_rt_key`)."""

    score = models.ForeignKey(Score, on_delete=models.CASCADE, related_name="chart_sets")
    drawing = models.CharField(max_length=20, help_text="The way the charts were drawn.")
    ate_rt_key = models.CharField(
        max_length=64, blank=True, help_text="sha256 of the ATE RT drawn through; empty: none."
    )
    charts = models.JSONField(help_text="[{title, html, note, thinned}], in page order.")
    created_at = models.DateTimeField(auto_now_add=True)

    class Meta:
        constraints = [
            models.UniqueConstraint(
                fields=["score", "drawing", "ate_rt_key"], name="one_chart_set_per_drawing"
            )
        ]

    def __str__(self) -> str:
        return f"charts of score {self.score_id} ({self.drawing})"
