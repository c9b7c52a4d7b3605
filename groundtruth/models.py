"""Versioned ground truth: immutable once stored.

A series is one thing that is versioned: the mappingGT corner list of a location, or the
poseGT (per source), the relations set, or the kidnap timestamps of a dataset. Each version
keeps its source file (through Django's storage), its sha256, who stored it, when, and why:
every version after the first needs a written justification (D4.1: "to change the list of GT
features will require an adequate explanation"). Nothing edits a version in place.
"""

from __future__ import annotations

from django.conf import settings
from django.db import models
from django.db.models import Q
from django.urls import reverse

from catalog.models import Dataset, Location, PoseSource


class GroundTruthKind(models.TextChoices):
    CORNERS = "corners", "mappingGT corner list"
    POSE = "pose", "poseGT"
    RELATIONS = "relations", "RPE relations"
    KIDNAPS = "kidnaps", "SLE kidnap timestamps"


class ImmutableVersionError(Exception):
    """A stored ground-truth version was about to be changed or deleted."""


class GroundTruthSeries(models.Model):
    kind = models.CharField(max_length=12, choices=GroundTruthKind.choices)
    location = models.ForeignKey(
        Location, null=True, blank=True, on_delete=models.PROTECT, related_name="gt_series"
    )
    dataset = models.ForeignKey(
        Dataset, null=True, blank=True, on_delete=models.PROTECT, related_name="gt_series"
    )
    source = models.CharField(
        max_length=12, choices=PoseSource.choices, blank=True, help_text="poseGT only."
    )

    class Meta:
        verbose_name_plural = "ground-truth series"
        ordering = ["kind", "location__key", "dataset__key", "source"]
        constraints = [
            models.CheckConstraint(
                condition=(
                    Q(kind="corners", location__isnull=False, dataset__isnull=True, source="")
                    | Q(kind="pose", dataset__isnull=False, location__isnull=True) & ~Q(source="")
                    | Q(
                        kind__in=["relations", "kidnaps"],
                        dataset__isnull=False,
                        location__isnull=True,
                        source="",
                    )
                ),
                name="gt_series_subject_matches_kind",
            ),
            models.UniqueConstraint(
                fields=["location"], condition=Q(kind="corners"), name="one_corner_series"
            ),
            models.UniqueConstraint(
                fields=["kind", "dataset", "source"],
                condition=~Q(kind="corners"),
                name="one_dataset_series",
            ),
        ]

    def __str__(self) -> str:
        if self.kind == GroundTruthKind.CORNERS:
            return f"mappingGT corners of {self.location}"
        if self.kind == GroundTruthKind.POSE:
            return f"poseGT ({self.source}) of {self.dataset}"
        return f"{self.get_kind_display()} of {self.dataset}"

    @property
    def subject(self) -> Location | Dataset:
        return self.location if self.kind == GroundTruthKind.CORNERS else self.dataset

    def get_absolute_url(self) -> str:
        return reverse("groundtruth:series", args=[self.pk])


def _version_file_name(instance: GroundTruthVersion, filename: str) -> str:
    # Generated names only: the curator's file name is kept in original_name, never used
    # as a path.
    return (
        f"ground-truth/{instance.series.kind}/{instance.series_id}/"
        f"v{instance.number}-{instance.sha256[:12]}.txt"
    )


class GroundTruthVersion(models.Model):
    series = models.ForeignKey(GroundTruthSeries, on_delete=models.PROTECT, related_name="versions")
    number = models.PositiveIntegerField()
    file = models.FileField(upload_to=_version_file_name, max_length=255)
    original_name = models.CharField(max_length=255)
    sha256 = models.CharField(max_length=64)
    size = models.PositiveBigIntegerField()
    rows = models.PositiveIntegerField(help_text="Records the engine read from the file.")
    author = models.ForeignKey(
        settings.AUTH_USER_MODEL,
        null=True,
        blank=True,
        on_delete=models.PROTECT,
        related_name="gt_versions",
    )
    author_name = models.CharField(max_length=150, help_text="Kept if the account goes away.")
    created_at = models.DateTimeField(auto_now_add=True)
    justification = models.TextField(blank=True)
    summary = models.JSONField(default=dict, help_text="What the file holds (counts, spans).")
    diff = models.JSONField(null=True, blank=True, help_text="Against the previous version.")

    class Meta:
        ordering = ["series", "-number"]
        get_latest_by = "number"
        constraints = [
            models.UniqueConstraint(fields=["series", "number"], name="one_version_number"),
            models.CheckConstraint(
                condition=Q(number=1) | ~Q(justification=""),
                name="amendment_needs_justification",
            ),
        ]

    def __str__(self) -> str:
        return f"{self.series} v{self.number}"

    def save(self, *args: object, **kwargs: object) -> None:
        if self.pk is not None:
            raise ImmutableVersionError(f"{self} is stored: make a new version instead")
        super().save(*args, **kwargs)

    def delete(self, *args: object, **kwargs: object) -> tuple[int, dict[str, int]]:
        raise ImmutableVersionError(f"{self} is part of the history and cannot be deleted")

    def get_absolute_url(self) -> str:
        return reverse("groundtruth:version", args=[self.series_id, self.number])

    def get_download_url(self) -> str:
        return reverse("groundtruth:download", args=[self.series_id, self.number])
