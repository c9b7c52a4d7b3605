"""The score table's rows: a BS's headline figures, refreshed whenever its scores change.

Each measure's headline figures (D4.1 "Introduction": the score table has a column per
measure) are its spec's (`scoring.measures`): ATE mean, RPE translational and rotational mean,
ME mean (sorted by its absolute value: a map can err by shrinking or growing), SLE mean, REC
real-time factor and shape, and those of any measure registered after them.
"""

from __future__ import annotations

from django.db import connection, transaction
from django.db.models import Exists, OuterRef, Subquery
from django.utils import timezone

from catalog.models import Measure, PoseSource, SensorStream
from scoring import measures, truth_cache
from scoring.admissibility import mandatory_measures_of
from scoring.measures.base import stats_vector
from scoring.models import RescoringEntry, RescoringStatus, Score, TableDeletions, TableEntry
from submissions.models import Status, Submission

_MODEL_FIELDS = frozenset(field.name for field in TableEntry._meta.get_fields())


def has_figure_field(name: str) -> bool:
    """Whether `TableEntry` has a typed column of its own for the figure `name` (else the
    figure is only in `TableEntry.figures`)."""
    return name in _MODEL_FIELDS


def table_entry_figure(entry: TableEntry, name: str) -> object:
    """A figure of a table row, from its typed column or else from its `figures`."""
    if has_figure_field(name):
        return getattr(entry, name)
    return (entry.figures or {}).get(name)


_SCORE_FIELDS = (
    "pk",
    "measure",
    "gt_source",
    "headline",
    "created_at",
    "summary",
    "error",
    "engine_version",
)


def table_score_rows(submission_ids: list[int]) -> dict[int, list[tuple]]:
    """Every score of the BSs as `table_entry_values` reads it, by BS id: one query for them
    all (a row per GT version of a score)."""
    rows: dict[int, list[tuple]] = {pk: [] for pk in submission_ids}
    found = (
        Score.objects.filter(submission_id__in=submission_ids)
        .order_by("pk")
        .values_list("submission_id", *_SCORE_FIELDS, "gt_versions")
    )
    for submission_id, *row in found:
        rows[submission_id].append(tuple(row))
    return rows


def _scores_of(
    submission: Submission, rows: list[tuple] | None = None
) -> tuple[list[Score], dict[int, list[object]]]:
    """Every score of the BS, and the GT versions of each by score id: one query, none when
    the caller read the `rows` (`table_score_rows`); the versions, immutable, come from the
    worker's cache by id."""
    if rows is None:
        rows = list(
            Score.objects.filter(submission=submission)
            .order_by("pk")
            .values_list(*_SCORE_FIELDS, "gt_versions")
        )
    versions = truth_cache.versions_by_pk({row[8] for row in rows if row[8] is not None})
    scores: dict[int, Score] = {}
    versions_of: dict[int, list[object]] = {}
    for pk, measure, source, headline, created, summary, error, engine, version_id in rows:
        if pk not in scores:
            scores[pk] = Score(
                pk=pk,
                submission=submission,
                measure=measure,
                gt_source=source,
                headline=headline,
                created_at=created,
                summary=summary,
                error=error,
                engine_version=engine,
            )
            versions_of[pk] = []
        if version_id is not None:
            versions_of[pk].append(versions[version_id])
    return list(scores.values()), versions_of


def _current(scores: list[Score]) -> tuple[dict[str, Score], dict[str, Score]]:
    """The newest headline score of each measure (`scoring.selectors.headline_scores`' rule:
    the last stored on a tie of `created_at`), and the newest ATE score of each source."""
    headline: dict[str, Score] = {}
    ate_by_source: dict[str, Score] = {}
    for score in sorted(scores, key=lambda s: (s.created_at, s.pk), reverse=True):
        if score.headline:
            headline.setdefault(score.measure, score)
        if score.measure == Measure.ATE:
            ate_by_source.setdefault(score.gt_source, score)
    return headline, ate_by_source


def ate_source_figures(scores: dict[str, Score]) -> dict[str, object]:
    """`ate_<source>` (the ATE mean against each poseGT source, None where it could not be
    computed) and their D4.1 vectors, from the newest ATE score of each source."""
    figures: dict[str, object] = {f"ate_{source}": None for source in PoseSource.values}
    vectors: dict[str, object] = {}
    for source, score in scores.items():
        if source in PoseSource.values and score.ok:
            figures[f"ate_{source}"] = score.summary["translation"]["mean"]
            vectors[f"ate_{source}"] = stats_vector(score.summary["translation"])
    figures["vectors"] = vectors
    return figures


def figures_of(scores: dict[str, Score], *, mandatory: tuple[str, ...]) -> dict[str, object]:
    """Headline figures and D4.1 vectors of every registered measure from a BS's current
    headline scores, whether it is admissible (a good headline score of every measure in
    `mandatory`, its BP's rule: `scoring.admissibility`), and the GT versions behind them."""
    figures: dict[str, object] = {}
    vectors: dict[str, object] = {}
    admissible = True
    for spec in measures.registered():
        score = scores.get(spec.key)
        ok = score is not None and score.ok
        figures.update(spec.blank_figures())
        if ok:
            figures.update(spec.figures(score.summary))
            vectors.update(spec.vectors(score.summary))
        admissible = admissible and (ok or spec.key not in mandatory)
    figures["vectors"] = vectors
    figures["admissible"] = admissible
    return figures


@transaction.atomic
def table_entry_refresh(*, submission: Submission) -> TableEntry | None:
    """Write the BS's row from its current scores; a BS that is not scored has no row."""
    submission = (
        Submission.objects.select_related("bp_instance__bp", "bp_instance__dataset__location")
        .prefetch_related("sensor_streams")
        .get(pk=submission.pk)
    )
    if submission.status != Status.SCORED:
        TableEntry.objects.filter(submission=submission).delete()
        return None
    entry, _ = TableEntry.objects.update_or_create(
        submission=submission, defaults=table_entry_values(submission)
    )
    return entry


def table_entry_values(
    submission: Submission,
    *,
    streams: list[SensorStream] | None = None,
    score_rows: list[tuple] | None = None,
) -> dict[str, object]:
    """The row of a scored BS (`bp_instance`, its dataset and location read with it; its
    sensor `streams` and `score_rows` (`table_score_rows`) when the caller read them): every
    field but the re-scoring flag. One query, none when the caller read both."""
    if streams is None:
        streams = list(submission.sensor_streams.all())
    dataset = submission.bp_instance.dataset
    scores, versions_of = _scores_of(submission, score_rows)
    headline, ate_by_source = _current(scores)
    values = figures_of(headline, mandatory=mandatory_measures_of(submission.bp_instance))
    by_source = ate_source_figures(ate_by_source)
    values["vectors"] = {**values["vectors"], **by_source.pop("vectors")}
    values.update(by_source)
    # The row shows the ATE against every source: it names every source's GT version too.
    named = [*headline.values(), *(score for score in ate_by_source.values() if score.ok)]
    values["gt_versions"] = sorted({str(v) for score in named for v in versions_of[score.pk]})
    values["engine_versions"] = sorted({score.engine_version for score in named})
    values["ate_source"] = headline[Measure.ATE].gt_source if Measure.ATE in headline else ""
    return {
        "owner_id_copy": submission.owner_id,
        "published": submission.published,
        "bp": submission.bp_instance.bp,
        "dataset": dataset,
        "location": dataset.location,
        "environment": dataset.environment,
        "sensors": "+".join(sorted(s.key for s in streams)),
        "title": submission.title,
        "authors": ", ".join(submission.authors),
        "submitted_at": submission.submitted_at,
        **_with_figures_field(values),
    }


def table_entry_write(*, submission: Submission, values: dict[str, object]) -> bool:
    """Update the row of a scored BS with `values` in one query (its publication read from the
    BS as it is then, not as it was read before: a BS hidden meanwhile stays hidden), its
    re-scoring flag set while any re-scoring entry of it is still to run. False when the BS
    has no row yet (then `table_entry_refresh` makes it)."""
    still_rescoring = RescoringEntry.objects.filter(
        submission_id=OuterRef("submission_id"),
        status__in=[RescoringStatus.PENDING, RescoringStatus.RUNNING],
    )
    published = Submission.objects.filter(pk=OuterRef("submission_id")).values("published")
    changes = {**values, "published": Subquery(published), "rescoring": Exists(still_rescoring)}
    changed = TableEntry.objects.filter(submission_id=submission.pk).update(
        **changes, updated_at=timezone.now()
    )
    return bool(changed)


def _with_figures_field(values: dict[str, object]) -> dict[str, object]:
    """The row's fields: the figures the table has a typed column for, and every figure of
    the measures in `figures` (those without a column are sorted on from there)."""
    every = {name: values.pop(name) for name in list(values) if _is_figure(name)}
    typed = {name: value for name, value in every.items() if has_figure_field(name)}
    return {**values, **typed, "figures": every}


def _is_figure(name: str) -> bool:
    return any(
        name in (column.key, column.sort_field)
        for spec in measures.registered()
        for column in spec.columns
    )


def table_entry_publish(*, submission: Submission) -> None:
    rows = TableEntry.objects.filter(submission=submission)
    if not submission.published and rows.filter(published=True).exists():
        # It leaves the public table, and no published row's stamp says so (table_version).
        table_deletion_count()
    rows.update(published=submission.published, updated_at=timezone.now())


def table_entry_mark_rescoring(*, submission_ids: list[int], running: bool) -> None:
    TableEntry.objects.filter(submission_id__in=submission_ids).update(
        rescoring=running, updated_at=timezone.now()
    )


def table_version() -> str:
    """A value that changes whenever the public score table does (a published row written,
    a row published, hidden or deleted, a published row marked re-scoring): the part of the
    public pages' cache keys that makes a cached page stale by itself, with no invalidation
    to forget. Every write above stamps `updated_at`; every row leaving the public table (a
    deletion, here or cascading from its BS, or a BS hidden) counts in TableDeletions
    (`table_deletion_count`). A measure registered or unregistered changes the columns.

    A hidden row's writes do not change it: a new BS is hidden until its owner publishes it,
    and scoring one no longer makes every cached view of the public table stale (at 100
    users, most table renders were of views that had not changed). Every cache keyed by it
    holds public rows only (signed-in users with hidden rows get their table afresh). Two
    index look-ups whatever the number of rows (`table_public_updated_at`)."""
    entries = connection.ops.quote_name(TableEntry._meta.db_table)
    deletions = connection.ops.quote_name(TableDeletions._meta.db_table)
    with connection.cursor() as cursor:
        cursor.execute(
            f"SELECT (SELECT MAX(updated_at) FROM {entries} WHERE published), "
            f"(SELECT deleted FROM {deletions} WHERE id = 1)"
        )
        changed, deleted = cursor.fetchone()
    return f"{measures.version()}:{deleted or 0}:{changed if changed is not None else '-'}"


def table_deletion_count(*, rows: int = 1) -> None:
    """Count `rows` deleted table rows (in the deleting transaction: rolled back with it)."""
    table = connection.ops.quote_name(TableDeletions._meta.db_table)
    with connection.cursor() as cursor:
        # One statement on PostgreSQL and SQLite alike: the row is made by the first deletion
        # (a flushed test database has none).
        cursor.execute(
            f"INSERT INTO {table} (id, deleted) VALUES (1, %s) "
            f"ON CONFLICT (id) DO UPDATE SET deleted = {table}.deleted + EXCLUDED.deleted",
            [rows],
        )
