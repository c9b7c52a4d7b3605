"""What is benchmarked: locations, datasets, the BPs of D4.1, and BP instances.

The session name is a dataset's key everywhere (URLs, API, manifests): `Bicocca_2009-02-25b`.

A multi-robot dataset (D4.1, "Further BPs") is a `Dataset` row too, marked `multirobot`, so
that BP instances, the table's grouping by dataset and location, the catalog pages and the API
treat it as any dataset. Its components are `DatasetComponent` rows: single-robot datasets of
its location, each with its time shift on the common timeline and its sensing range; the
parameters and the latest verdict of D4.1's consistency check are on the dataset itself
(docs/consistency.md). It holds no ground truth of its own: its poseGT is the components'
current poseGT shifted onto the common timeline, built when read
(`groundtruth.selectors.multirobot_ground_truth`), so an amended component is seen at once.
"""

from __future__ import annotations

from django.core.exceptions import ValidationError
from django.db import models
from django.urls import reverse

from catalog import rawseeds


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


class ConsistencyVerdict(models.TextChoices):
    CONSISTENT = "consistent", "consistent"
    INCONSISTENT = "inconsistent", "inconsistent"
    # The latest check could not run (a component's poseGT is missing or too large): the
    # reason is in `consistency_note`.
    UNCHECKED = "unchecked", "not checked"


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
    multirobot = models.BooleanField(
        default=False, help_text="Made of time-shifted component datasets (D4.1, multi-robot)."
    )
    # D4.1's consistency check of a multi-robot dataset: its parameters, and the verdict of
    # the latest check (at creation, then whenever a component's poseGT is amended).
    consistency_window_s = models.FloatField(null=True, blank=True)
    consistency_cell_m = models.FloatField(null=True, blank=True)
    consistency_verdict = models.CharField(
        max_length=12, choices=ConsistencyVerdict.choices, blank=True
    )
    consistency_checked_at = models.DateTimeField(null=True, blank=True)
    consistency_conflicts = models.PositiveIntegerField(null=True, blank=True)
    consistency_note = models.CharField(
        max_length=500, blank=True, help_text="Why the latest check could not run, if it could not."
    )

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


class DatasetComponent(models.Model):
    """One component dataset of a multi-robot dataset, in its place on the common timeline.

    `shift_s`: where its first pose falls on the common timeline (0 for all: the components
    start together, as D4.1 takes them; scoring.engine.consistency). `range_m`: how far its
    sensors would show another robot. The same dataset may be a component twice (shifted).
    """

    multirobot = models.ForeignKey(Dataset, on_delete=models.CASCADE, related_name="components")
    dataset = models.ForeignKey(Dataset, on_delete=models.PROTECT, related_name="memberships")
    order = models.PositiveSmallIntegerField(help_text="1, 2, ...: the robot's number.")
    shift_s = models.FloatField(default=0.0)
    range_m = models.FloatField()

    class Meta:
        ordering = ["multirobot", "order"]
        constraints = [
            models.UniqueConstraint(fields=["multirobot", "order"], name="one_component_order"),
            models.CheckConstraint(
                condition=~models.Q(multirobot=models.F("dataset")),
                name="component_is_another_dataset",
            ),
        ]

    def __str__(self) -> str:
        return f"{self.name} of {self.multirobot.key}"

    @property
    def name(self) -> str:
        """What the check, its chart and its conflicts call this component."""
        return f"R{self.order} {self.dataset.key}"


# A mandatory measure that holds only on some datasets: `"me?corners"` where the dataset's
# location has a mappingGT corner list, `"ate?no-corners"` where it has none (D4.1's mapping
# BPs: the map is the product where it can be scored, else the trajectory).
WITH_CORNERS = "corners"
WITHOUT_CORNERS = "no-corners"
_CONDITION_NOTES = {
    WITH_CORNERS: "where the location has a corner list",
    WITHOUT_CORNERS: "where it has none",
}


def mandatory_rule_applies(entry: str, *, has_corners: bool) -> str | None:
    """The measure key of a `mandatory_measures` entry if it holds for a dataset whose
    location has (or has not) a corner list, else None."""
    key, _, condition = entry.partition("?")
    if condition == WITH_CORNERS:
        return key if has_corners else None
    if condition == WITHOUT_CORNERS:
        return None if has_corners else key
    if condition:
        raise ValueError(f"unknown condition of a mandatory measure: {entry!r}")
    return key


def mandatory_rule_label(entry: str) -> str:
    """How a page shows an entry: `ME (where the location has a corner list)`."""
    key, _, condition = entry.partition("?")
    return f"{key.upper()} ({_CONDITION_NOTES[condition]})" if condition else key.upper()


class GivenMap(models.TextChoices):
    """The map a BS of a BP solved in a given map (self-localization, `in_given_map`)
    localized the robot in (`Submission.given_map`). Blank for every other BP."""

    MAPPING_GT = "mapping-gt", "the mappingGT drawings of the location (item 9)"
    OWN = "own", "a map the BS supplies (item 10)"


class BenchmarkProblem(models.Model):
    """A BP of D4.1 (the 7 SLAM BPs, mapping, self-localization, multi-robot SLAM and
    mapping), with its sensor streams and measures. A multi-robot BP has instances on
    multi-robot datasets only.

    `mandatory_measures` is the BP's admissibility rule: a BS is admissible (publishable, in
    the table as admissible, scored rather than failed) with a good headline score of each.
    An entry is a measure key (`"ate"`) or a key with a condition on the dataset's location
    (`"me?corners"`: where it has a mappingGT corner list; `"ate?no-corners"`: where it has
    none; `mandatory_rule_applies`). An empty list means the registry's default, the
    measures whose spec is `mandatory` (D4.1: ATE and REC; `scoring.admissibility`).
    `recommended_measures` are plain keys, shown on the BP page.
    """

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
    multirobot = models.BooleanField(default=False, help_text="Solved on multi-robot datasets.")

    class Meta:
        ordering = ["order", "key"]

    def __str__(self) -> str:
        return self.name

    def get_absolute_url(self) -> str:
        return reverse("catalog:bp", args=[self.key])

    @property
    def mandatory_labels(self) -> list[str]:
        return [mandatory_rule_label(entry) for entry in self.mandatory_measures]

    @property
    def in_given_map(self) -> bool:
        """Solved in a given map (self-localization): a BS names it (`Submission.given_map`)."""
        return self.key in rawseeds.GIVEN_MAP_BPS

    @property
    def mandatory_depends_on_corners(self) -> bool:
        return any("?" in entry for entry in self.mandatory_measures)

    def mandatory_on(self, *, has_corners: bool) -> frozenset[str] | None:
        """The measure keys mandatory on a dataset whose location has (or has not) a corner
        list; None where the BP lists none (the registry's default holds)."""
        if not self.mandatory_measures:
            return None
        keys = (mandatory_rule_applies(e, has_corners=has_corners) for e in self.mandatory_measures)
        return frozenset(key for key in keys if key is not None)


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
