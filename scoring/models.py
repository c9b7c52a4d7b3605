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
