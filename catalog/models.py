"""What is benchmarked: locations, datasets, the 7 BPs of D4.1, and BP instances.

The session name is a dataset's key everywhere (URLs, API, manifests): `Bicocca_2009-02-25b`.
"""

from __future__ import annotations

from django.core.exceptions import ValidationError
from django.db import models
from django.urls import reverse


class EnvironmentType(models.TextChoices):
    INDOOR = "indoor", "indoor"
    MIXED = "mixed", "mixed"
    OUTDOOR = "outdoor", "outdoor"


class PoseSource(models.TextChoices):
    """The poseGT sources a dataset can have. The independent one is the headline."""

    GROUNDTRUTH = "groundtruth", "external laser and camera systems (GROUNDTRUTH)"
    GPS = "gps", "RTK-GPS"
    EXTENDED = "extended", "extended GT from onboard laser scan matching (not independent)"


# The headline source is the first independent one the dataset has; GT-extended comes from
# the robot's own laser, so it is the headline only where nothing independent exists.
POSE_SOURCE_PRIORITY = (PoseSource.GROUNDTRUTH, PoseSource.GPS, PoseSource.EXTENDED)
# What a column header, a chart or the client calls each source: the RAWSEEDS file's name,
# which is how researchers quote the figure ("ATE against GT-extended").
POSE_SOURCE_NAMES = {
    PoseSource.GROUNDTRUTH.value: "GROUNDTRUTH",
    PoseSource.GPS.value: "RTK-GPS",
    PoseSource.EXTENDED.value: "GT-extended",
}


def pose_source_name(source: str) -> str:
    """`GT-extended` for `extended`; any other source (RPE's `relations`) as it is."""
    return POSE_SOURCE_NAMES.get(source, source)


class Measure(models.TextChoices):
    """D4.1's five measures, the built-in ones. What each is, and which are mandatory for
    publication (ATE and REC), is its module in scoring's registry (`scoring.measures`),
    which may hold more: a stored score's measure is any registered key."""

    ATE = "ate", "ATE"
    RPE = "rpe", "RPE"
    ME = "me", "ME"
    SLE = "sle", "SLE"
    REC = "rec", "REC"


class SensorStream(models.Model):
    """A sensor stream of the RAWSEEDS robot (laser, monocular camera, odometry, ...)."""

    key = models.SlugField(max_length=40, unique=True)
    name = models.CharField(max_length=100)
    always_available = models.BooleanField(
        default=False, help_text="IMU and odometry are available to every BP (D4.1)."
    )

    class Meta:
        ordering = ["key"]

    def __str__(self) -> str:
        return self.name


class Location(models.Model):
    """A place where datasets were collected; owns the mappingGT corner lists."""

    key = models.SlugField(max_length=40, unique=True)
    name = models.CharField(max_length=100)
    description = models.TextField(blank=True)
    synthetic = models.BooleanField(
        default=False, help_text="Demo data made by the engine's generator, not RAWSEEDS."
    )

    class Meta:
        ordering = ["name"]

    def __str__(self) -> str:
        return self.name

    def get_absolute_url(self) -> str:
        return reverse("catalog:location", args=[self.key])


class Dataset(models.Model):
    """One data-collection session at a location."""

    key = models.CharField(
        max_length=60, unique=True, help_text="The session name, e.g. Bicocca_2009-02-25b."
    )
    location = models.ForeignKey(Location, on_delete=models.PROTECT, related_name="datasets")
    environment = models.CharField(max_length=10, choices=EnvironmentType.choices)
    duration_s = models.FloatField(null=True, blank=True, help_text="Seconds; empty if unknown.")
    description = models.TextField(blank=True)
    sensor_streams = models.ManyToManyField(SensorStream, related_name="datasets")
    pose_sources = models.JSONField(
        default=list, help_text="The poseGT sources this dataset has (PoseSource values)."
    )
    synthetic = models.BooleanField(default=False)

    class Meta:
        ordering = ["key"]
        indexes = [models.Index(fields=["location", "environment"])]

    def __str__(self) -> str:
        return self.key

    def get_absolute_url(self) -> str:
        return reverse("catalog:dataset", args=[self.key])

    def clean(self) -> None:
        unknown = set(self.pose_sources) - set(PoseSource.values)
        if unknown:
            raise ValidationError({"pose_sources": f"unknown sources: {sorted(unknown)}"})

    @property
    def headline_source(self) -> str | None:
        for source in POSE_SOURCE_PRIORITY:
            if source.value in self.pose_sources:
                return source.value
        return None


class BenchmarkProblem(models.Model):
    """One of the 7 SLAM BPs of D4.1, with its sensor streams and measures."""

    key = models.SlugField(max_length=40, unique=True)
    name = models.CharField(max_length=100)
    description = models.TextField(blank=True)
    sensor_streams = models.ManyToManyField(SensorStream, related_name="benchmark_problems")
    any_two_streams = models.BooleanField(
        default=False, help_text="Multisensor: streams from more than one sensor."
    )
    mandatory_measures = models.JSONField(default=list)
    recommended_measures = models.JSONField(default=list)
    order = models.PositiveSmallIntegerField(default=0)

    class Meta:
        ordering = ["order", "key"]

    def __str__(self) -> str:
        return self.name

    def get_absolute_url(self) -> str:
        return reverse("catalog:bp", args=[self.key])


class BPInstance(models.Model):
    """A BP applied to one dataset: what a BS solves."""

    bp = models.ForeignKey(BenchmarkProblem, on_delete=models.PROTECT, related_name="instances")
    dataset = models.ForeignKey(Dataset, on_delete=models.PROTECT, related_name="bp_instances")

    class Meta:
        ordering = ["bp__order", "dataset__key"]
        constraints = [
            models.UniqueConstraint(fields=["bp", "dataset"], name="one_instance_per_bp_dataset")
        ]

    def __str__(self) -> str:
        return f"{self.bp.name} on {self.dataset.key}"

    @property
    def key(self) -> str:
        return f"{self.bp.key}/{self.dataset.key}"

    def get_absolute_url(self) -> str:
        return reverse("catalog:instance", args=[self.bp.key, self.dataset.key])
