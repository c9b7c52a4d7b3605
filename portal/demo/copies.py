"""Copies of a scored demo BS, rows only: the many BSs that benchmarks and query-count tests
need without scoring each (`benchmarks/rescore.py`, `tests/scoring/test_rescoring_queries.py`)."""

from __future__ import annotations

from django.db import transaction

from scoring.models import Score, TableEntry
from submissions.models import Submission, SubmissionFile


@transaction.atomic
def demo_solution_copies(*, title: str, count: int) -> list[int]:
    """`count` copies of the scored demo BS whose title starts with `title`, with its files,
    scores and table row: rows only, sharing its stored files. Their ids."""
    template = Submission.objects.get(title__startswith=title)
    clones = []
    for number in range(count):
        clone = Submission.objects.get(pk=template.pk)
        clone.pk = None
        clone.title = f"{template.title} #{number}"
        clones.append(clone)
    Submission.objects.bulk_create(clones, batch_size=500)
    ids = [c.pk for c in clones]
    _clone_streams_and_files(template, ids)
    _clone_scores(template, ids)
    _clone_table_rows(template, clones)
    return ids


def _clone_streams_and_files(template: Submission, ids: list[int]) -> None:
    through = Submission.sensor_streams.through
    streams = list(template.sensor_streams.all())
    through.objects.bulk_create(
        [through(submission_id=pk, sensorstream_id=s.pk) for pk in ids for s in streams]
    )
    copied = ("item", "original_name", "content_type", "sha256", "size")
    files = list(template.files.all())
    SubmissionFile.objects.bulk_create(
        [
            SubmissionFile(
                submission_id=pk, file=f.file.name, **{name: getattr(f, name) for name in copied}
            )
            for pk in ids
            for f in files
        ],
        batch_size=2000,
    )


def _clone_scores(template: Submission, ids: list[int]) -> None:
    scores = list(template.scores.prefetch_related("gt_versions"))
    copied = ("measure", "gt_source", "gt_key", "engine_version", "headline", "summary", "error")
    new_scores = [
        Score(submission_id=pk, arrays=s.arrays.name, **{name: getattr(s, name) for name in copied})
        for pk in ids
        for s in scores
    ]
    Score.objects.bulk_create(new_scores, batch_size=2000)
    links = Score.gt_versions.through
    versions = {s.measure + s.gt_source: [v.pk for v in s.gt_versions.all()] for s in scores}
    links.objects.bulk_create(
        [
            links(score_id=n.pk, groundtruthversion_id=v)
            for n in new_scores
            for v in versions[n.measure + n.gt_source]
        ],
        batch_size=5000,
    )


def _clone_table_rows(template: Submission, clones: list[Submission]) -> None:
    entries = []
    for clone in clones:
        row = TableEntry.objects.get(pk=template.pk)
        row.submission_id, row.title = clone.pk, clone.title
        entries.append(row)
    TableEntry.objects.bulk_create(entries, batch_size=1000)
