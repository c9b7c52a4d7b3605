"""Scored BSs with their score-table rows, made directly through the ORM (read-side tests).

The submissions are stored in status "scored" without files or scores: the score table reads
`TableEntry` only, so a row with the figures a test wants is all it needs.
"""

from __future__ import annotations

from datetime import UTC, datetime, timedelta
from itertools import count

from catalog.models import BPInstance, SensorStream
from scoring import measures
from scoring.models import TableEntry
from submissions.models import Status, Submission
from tests.factories import UserFactory

_numbers = count(1)
# The ATE mean against each poseGT source (the table's `?source=`), beside the headline's.
ATE_BY_SOURCE = ("ate_groundtruth", "ate_gps", "ate_extended")
_VECTOR_KEYS = {
    "ate_mean": "ate",
    **{key: key for key in ATE_BY_SOURCE},
    "rpe_translation": "rpe_translation",
    "rpe_rotation": "rpe_rotation",
    "me_mean": "me",
    "sle_mean": "sle",
}


def _instance(bp: str, dataset: str) -> BPInstance:
    return BPInstance.objects.select_related("bp", "dataset__location").get(
        bp__key=bp, dataset__key=dataset
    )


def vectors_of(figures: dict[str, float | None], shape: str = "") -> dict[str, list[object]]:
    """A D4.1 vector [mean, std, mean − 3σ, mean + 3σ] per given figure (std = mean / 2)."""
    vectors: dict[str, list[object]] = {}
    for key, vector_key in _VECTOR_KEYS.items():
        mean = figures.get(key)
        if mean is not None:
            std = abs(mean) / 2
            vectors[vector_key] = [mean, std, mean - 3 * std, mean + 3 * std]
    if figures.get("rec_realtime_factor") is not None:
        factor = figures["rec_realtime_factor"]
        vectors["rec"] = [factor * 100.0, factor, 1.0, shape or "linear"]
    return vectors


def entry_values(
    *,
    submission: Submission,
    instance: BPInstance,
    title: str,
    authors: str,
    sensors: tuple[str, ...],
    published: bool,
    rescoring: bool,
    submitted_at: datetime,
    figures: dict[str, float | None],
    rec_shape: str,
    admissible: bool,
    gt_versions: list[str] | None,
) -> dict[str, object]:
    dataset = instance.dataset
    me = figures.get("me_mean")
    # The headline ATE is the one against the dataset's headline source, unless told apart.
    headline = dataset.headline_source or ""
    if headline and f"ate_{headline}" not in figures:
        figures = {**figures, f"ate_{headline}": figures.get("ate_mean")}
    shape = rec_shape if figures.get("rec_realtime_factor") is not None else ""
    every_figure = {key: figures.get(key) for key in measures.figure_keys()}
    every_figure.update(me_abs_mean=abs(me) if me is not None else None, rec_shape=shape)
    return {
        "submission": submission,
        "owner_id_copy": submission.owner_id,
        "published": published,
        "bp": instance.bp,
        "dataset": dataset,
        "location": dataset.location,
        "environment": dataset.environment,
        "sensors": "+".join(sorted(sensors)),
        "title": title,
        "authors": authors,
        "submitted_at": submitted_at,
        **{key: figures.get(key) for key in measures.figure_keys()},
        **{key: figures.get(key) for key in ATE_BY_SOURCE},
        "ate_source": headline if figures.get("ate_mean") is not None else "",
        "me_abs_mean": every_figure["me_abs_mean"],
        "rec_shape": shape,
        "figures": every_figure,
        "admissible": admissible,
        "vectors": vectors_of(figures, rec_shape),
        "gt_versions": gt_versions
        if gt_versions is not None
        else [f"poseGT (groundtruth) of {dataset.key} v1"],
        "rescoring": rescoring,
    }


def scored_bs(
    *,
    owner=None,
    bp: str = "laser",
    dataset: str = "Bicocca_2009-02-25a",
    title: str | None = None,
    authors: str = "A. Author, B. Author",
    sensors: tuple[str, ...] = ("laser", "odometry"),
    published: bool = True,
    rescoring: bool = False,
    submitted_at: datetime | None = None,
    rec_shape: str = "linear",
    admissible: bool = True,
    gt_versions: list[str] | None = None,
    **figures: float | None,
) -> TableEntry:
    """A scored BS and its table row. Figures not given default to ATE 1.0 and REC 0.5
    (the mandatory ones); pass `sle_mean=None` etc. for a missing one, `ate_extended=…` for
    the ATE against another poseGT source (the headline source's is `ate_mean`)."""
    unknown = set(figures) - set(measures.figure_keys()) - set(ATE_BY_SOURCE)
    if unknown:
        raise TypeError(f"unknown figures {sorted(unknown)}")
    figures = {"ate_mean": 1.0, "rec_realtime_factor": 0.5, **figures}
    number = next(_numbers)
    owner = owner or UserFactory()
    instance = _instance(bp, dataset)
    title = title or f"BS {number}"
    submitted_at = submitted_at or datetime(2026, 1, 1, tzinfo=UTC) + timedelta(hours=number)
    submission = Submission.objects.create(
        owner=owner,
        bp_instance=instance,
        title=title,
        authors=[a.strip() for a in authors.split(",") if a.strip()],
        corresponding_name="A. Author",
        corresponding_email="author@example.org",
        status=Status.SCORED,
        published=published,
        submitted_at=submitted_at,
        scored_at=submitted_at,
    )
    streams = list(SensorStream.objects.filter(key__in=sensors))
    submission.sensor_streams.set(streams)
    return TableEntry.objects.create(
        **entry_values(
            submission=submission,
            instance=instance,
            title=title,
            authors=authors,
            sensors=sensors,
            published=published,
            rescoring=rescoring,
            submitted_at=submitted_at,
            figures=figures,
            rec_shape=rec_shape,
            admissible=admissible,
            gt_versions=gt_versions,
        )
    )


def _streams_of(bp: str, i: int) -> tuple[str, ...]:
    if bp == "multisensor":
        return ("laser", "monocular", "odometry")
    return (bp, "odometry") if i % 3 else (bp,)


def many_scored(n: int, *, owner=None, published: bool = True) -> list[TableEntry]:
    """n scored BSs spread over instances and datasets, with bulk_create (a few queries)."""
    owner = owner or UserFactory()
    instances = list(BPInstance.objects.select_related("bp", "dataset__location").order_by("pk"))
    start = datetime(2025, 6, 1, tzinfo=UTC)
    submissions = Submission.objects.bulk_create(
        [
            Submission(
                owner=owner,
                bp_instance=instances[i % len(instances)],
                title=f"Bulk BS {i:05d}",
                authors=["Bulk Author"],
                corresponding_name="Bulk Author",
                corresponding_email="bulk@example.org",
                status=Status.SCORED,
                published=published,
                submitted_at=start + timedelta(minutes=i),
            )
            for i in range(n)
        ]
    )
    entries = []
    for i, submission in enumerate(submissions):
        instance = instances[i % len(instances)]
        figures = {
            "ate_mean": 0.05 + (i * 37 % 101) / 100.0,
            "rpe_translation": None if i % 5 == 0 else 0.01 + (i % 13) / 1000.0,
            "rpe_rotation": 0.001 + (i % 7) / 1000.0,
            "me_mean": None if i % 4 == 0 else ((i % 9) - 4) / 100.0,
            "sle_mean": None if i % 3 == 0 else 0.1 + (i % 11) / 10.0,
            "rec_realtime_factor": 0.1 + (i % 17) / 10.0,
        }
        entries.append(
            TableEntry(
                **entry_values(
                    submission=submission,
                    instance=instance,
                    title=submission.title,
                    authors="Bulk Author",
                    sensors=_streams_of(instance.bp.key, i),
                    published=published,
                    rescoring=i % 50 == 0,
                    submitted_at=submission.submitted_at,
                    figures=figures,
                    rec_shape="linear",
                    admissible=True,
                    gt_versions=None,
                )
            )
        )
    return TableEntry.objects.bulk_create(entries)
