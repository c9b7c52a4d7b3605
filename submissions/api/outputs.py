"""What the solutions API answers: a BS, its files, runs, scores and history, its status and
the quota, as serializers and JSON."""

from __future__ import annotations

import dataclasses
from collections.abc import Iterable

from django.urls import reverse
from drf_spectacular.utils import (
    extend_schema_field,
)
from rest_framework import serializers
from rest_framework.request import Request

from catalog.models import PoseSource, pose_source_name
from groundtruth.models import GroundTruthKind
from portal.links import absolute_url
from scoring import measures
from scoring.models import Score
from scoring.selectors import current_scores, headline_of, source_rank, submission_scores
from submissions.api.inputs import SolutionDetailsSerializer, details_json
from submissions.models import (
    Item,
    LocalizationRun,
    Status,
    Submission,
    SubmissionFile,
)
from submissions.presenters.citation import citation_of
from submissions.services import (
    missing_items,
)

# --------------------------------------------------------------------------------------------
# Output


class ItemFileSerializer(serializers.Serializer):
    name = serializers.CharField(help_text="The file name the submitter gave.")
    size = serializers.IntegerField()
    sha256 = serializers.CharField()
    content_type = serializers.CharField(help_text="As detected from the content.")
    uploaded_at = serializers.DateTimeField()
    download_url = serializers.URLField()


class RunSerializer(serializers.Serializer):
    id = serializers.IntegerField()
    dataset = serializers.CharField()
    kidnap = serializers.FloatField()
    name = serializers.CharField()
    size = serializers.IntegerField()
    sha256 = serializers.CharField()
    download_url = serializers.URLField()


class RobotSerializer(serializers.Serializer):
    """A multi-robot BS's trajectory of one component, with its item 15."""

    component = serializers.CharField(help_text="The robot: R1 <dataset>, R2 <dataset>, ...")
    name = serializers.CharField()
    size = serializers.IntegerField()
    sha256 = serializers.CharField()
    download_url = serializers.URLField(help_text="The trajectory file.")
    rt = serializers.DictField(help_text="Item 15: source, and x, y, theta for a value.")


class MissingSerializer(serializers.Serializer):
    item = serializers.CharField()
    reason = serializers.CharField()


class GTVersionRefSerializer(serializers.Serializer):
    series = serializers.IntegerField()
    number = serializers.IntegerField()
    id = serializers.IntegerField()
    kind = serializers.CharField(help_text="corners, pose, relations or kidnaps.")
    source = serializers.CharField(help_text="The poseGT source (pose only, else empty).")
    subject = serializers.CharField(help_text="The dataset (or, for corners, the location).")
    label = serializers.CharField(
        help_text="The version named for people: `Bicocca_2009-02-25b GT-extended poseGT v1`."
    )


SCORE_SCHEMA = {
    "type": "object",
    "description": "The engine's summary exactly as `python -m scoring` prints it, with "
    "what the score was computed against. `error` says why a measure could not be computed "
    "(its summary keys are then absent).",
    "properties": {
        "gt_source": {"type": "string", "nullable": True},
        "gt_source_name": {
            "type": "string",
            "nullable": True,
            "description": "The source as RAWSEEDS names it: GROUNDTRUTH, GT-extended, RTK-GPS.",
        },
        "gt_versions": {
            "type": "array",
            "items": {
                "type": "object",
                "properties": {
                    "series": {"type": "integer"},
                    "number": {"type": "integer"},
                    "id": {"type": "integer"},
                    "kind": {"type": "string"},
                    "source": {"type": "string"},
                    "subject": {"type": "string"},
                    "label": {"type": "string"},
                },
                "required": ["series", "number", "id", "kind", "source", "subject", "label"],
            },
        },
        "engine_version": {"type": "string"},
        "score_id": {"type": "integer"},
        "error": {"type": "string", "nullable": True},
        "arrays_url": {"type": "string", "format": "uri"},
    },
    "required": ["gt_versions", "engine_version", "score_id", "error", "arrays_url"],
    "additionalProperties": True,
}


class ScoreHistorySerializer(serializers.Serializer):
    score_id = serializers.IntegerField()
    measure = serializers.CharField()
    gt_source = serializers.CharField(allow_blank=True)
    gt_versions = GTVersionRefSerializer(many=True)
    engine_version = serializers.CharField()
    headline = serializers.BooleanField()
    current = serializers.BooleanField(
        help_text="Against the current version of every GT series it used: the score "
        "`scores_by_source` shows for its measure and poseGT source (any source)."
    )
    ok = serializers.BooleanField()
    created_at = serializers.DateTimeField()
    arrays_url = serializers.URLField()


def _absolute(request: Request | None, url: str) -> str:
    return request.build_absolute_uri(url) if request is not None else url


# How people name a poseGT source (the RAWSEEDS file it comes from).
_SOURCE_NAMES = {
    PoseSource.GROUNDTRUTH: "GROUNDTRUTH",
    PoseSource.GPS: "RTK-GPS",
    PoseSource.EXTENDED: "GT-extended",
}
_KIND_NAMES = {
    GroundTruthKind.CORNERS: "mappingGT corners",
    GroundTruthKind.POSE: "poseGT",
    GroundTruthKind.RELATIONS: "RPE relations",
    GroundTruthKind.KIDNAPS: "SLE kidnap timestamps",
}


def _versions(score: object) -> list[dict[str, object]]:
    """The GT versions a score was computed against: ids, and what each is in words."""
    refs = []
    for version in sorted(score.gt_versions.all(), key=lambda v: (v.series.kind, v.pk)):
        series = version.series
        subject = series.subject.key if series.subject is not None else ""
        what = " ".join(
            part for part in (subject, _SOURCE_NAMES.get(series.source, series.source)) if part
        )
        refs.append(
            {
                "series": version.series_id,
                "number": version.number,
                "id": version.pk,
                "kind": series.kind,
                "source": series.source,
                "subject": subject,
                "label": f"{what} {_KIND_NAMES.get(series.kind, series.kind)} v{version.number}",
            }
        )
    return refs


def _arrays_url(request: Request | None, score: object) -> str:
    url = reverse("api:score-arrays", args=[score.submission_id, score.pk])
    return _absolute(request, url)


class SolutionSummarySerializer(serializers.Serializer):
    id = serializers.IntegerField()
    title = serializers.CharField()
    authors = serializers.ListField(child=serializers.CharField())
    status = serializers.ChoiceField(choices=Status.values)
    published = serializers.BooleanField()
    bp = serializers.CharField(source="bp_instance.bp.key")
    dataset = serializers.CharField(source="bp_instance.dataset.key")
    location = serializers.CharField(source="bp_instance.dataset.location.key")
    created_at = serializers.DateTimeField()
    updated_at = serializers.DateTimeField()
    submitted_at = serializers.DateTimeField(allow_null=True)
    scored_at = serializers.DateTimeField(allow_null=True)
    is_owner = serializers.SerializerMethodField()
    url = serializers.SerializerMethodField(help_text="This BS in the API.")
    page_url = serializers.SerializerMethodField(help_text="Its page in the portal.")

    def get_is_owner(self, submission: Submission) -> bool:
        request = self.context.get("request")
        user = getattr(request, "user", None)
        return bool(user is not None and user.is_authenticated and submission.owner_id == user.pk)

    def get_url(self, submission: Submission) -> str:
        url = reverse("api:solution", args=[submission.pk])
        return _absolute(self.context.get("request"), url)

    def get_page_url(self, submission: Submission) -> str:
        return _absolute(self.context.get("request"), submission.get_absolute_url())


class CitationSerializer(serializers.Serializer):
    url = serializers.URLField(help_text="The BS page: its permanent address.")
    key = serializers.CharField(help_text="The BibTeX key.")
    bibtex = serializers.CharField()
    text = serializers.CharField(help_text="The same as one line of plain text.")
    gt_versions = serializers.ListField(
        child=serializers.CharField(), help_text="The GT versions of its current scores."
    )
    engine_versions = serializers.ListField(
        child=serializers.CharField(), help_text="The engine versions of its current scores."
    )


class SolutionSerializer(SolutionSummarySerializer):
    failure = serializers.CharField(allow_blank=True, help_text="Why scoring failed.")
    failure_notice = serializers.CharField(
        allow_blank=True,
        help_text="A failed BS: the reason, and that it will not be retried (copy it).",
    )
    copied_from = serializers.IntegerField(
        source="copied_from_id", allow_null=True, help_text="The BS this one was copied from."
    )
    current_measure = serializers.CharField(allow_blank=True)
    attempts = serializers.IntegerField()
    details = serializers.SerializerMethodField()
    items = serializers.SerializerMethodField()
    runs = serializers.SerializerMethodField()
    robots = serializers.SerializerMethodField()
    missing = serializers.SerializerMethodField()
    scores = serializers.SerializerMethodField()
    scores_by_source = serializers.SerializerMethodField()
    score_history = serializers.SerializerMethodField()
    citation = serializers.SerializerMethodField()

    # The BS's scores and which of them are current, read once for the fields that show
    # them (citation, scores by source, history): three reads of every score with its GT
    # versions were most of a scored BS's 41 queries.
    def _scores(self, submission: Submission) -> list[Score]:
        cache = self.__dict__.setdefault("_scores_of", {})
        if submission.pk not in cache:
            cache[submission.pk] = submission_scores(submission)
        return cache[submission.pk]

    def _current(self, submission: Submission) -> dict[tuple[str, str], Score]:
        cache = self.__dict__.setdefault("_current_of", {})
        if submission.pk not in cache:
            cache[submission.pk] = current_scores(self._scores(submission))
        return cache[submission.pk]

    @extend_schema_field(CitationSerializer(allow_null=True))
    def get_citation(self, submission: Submission) -> dict[str, object] | None:
        """How to cite the BS (as its page's "cite this" block); null until it is published."""
        if not submission.published:
            return None
        request = self.context.get("request")
        path = submission.get_absolute_url()
        url = absolute_url(request, path) if request is not None else path
        citation = citation_of(submission=submission, scores=self._scores(submission), url=url)
        return CitationSerializer(dataclasses.asdict(citation)).data

    @extend_schema_field(SolutionDetailsSerializer)
    def get_details(self, submission: Submission) -> dict[str, object]:
        return details_json(submission)

    @extend_schema_field(serializers.DictField(child=ItemFileSerializer()))
    def get_items(self, submission: Submission) -> dict[str, dict[str, object]]:
        request = self.context.get("request")
        records = {record.item: record for record in submission.files.all()}
        ordered = [records[item] for item in Item.values if item in records]
        rows = ItemFileSerializer(
            [
                {
                    "name": record.original_name,
                    "size": record.size,
                    "sha256": record.sha256,
                    "content_type": record.content_type,
                    "uploaded_at": record.uploaded_at,
                    "download_url": _absolute(
                        request, reverse("api:solution-file", args=[submission.pk, record.item])
                    ),
                }
                for record in ordered
            ],
            many=True,
        ).data
        return {record.item: row for record, row in zip(ordered, rows, strict=True)}

    @extend_schema_field(RunSerializer(many=True))
    def get_runs(self, submission: Submission) -> list[dict[str, object]]:
        return runs_json(
            submission.localization_runs.select_related("dataset"), self.context.get("request")
        )

    @extend_schema_field(RobotSerializer(many=True))
    def get_robots(self, submission: Submission) -> list[dict[str, object]]:
        """A multi-robot BS: one trajectory per component, in the robots' order ([] else)."""
        records = submission.robot_trajectories.select_related("component__dataset")
        return [
            {
                "component": record.component.name,
                "name": record.original_name,
                "size": record.size,
                "sha256": record.sha256,
                "download_url": _absolute(
                    self.context.get("request"),
                    reverse("api:solution-robot", args=[submission.pk, record.component.order]),
                ),
                "rt": {
                    "source": record.rt_source,
                    "x": record.rt_x,
                    "y": record.rt_y,
                    "theta": record.rt_theta,
                },
            }
            for record in records.order_by("component__order")
        ]

    @extend_schema_field(MissingSerializer(many=True))
    def get_missing(self, submission: Submission) -> list[dict[str, str]]:
        """What a draft still lacks to be submitted, and why (empty once submitted)."""
        if submission.status != Status.DRAFT:
            return []
        return [{"item": item, "reason": why} for item, why in missing_items(submission)]

    @extend_schema_field({"type": "object", "additionalProperties": SCORE_SCHEMA})
    def get_scores(self, submission: Submission) -> dict[str, dict[str, object]]:
        """The headline score of each measure (the score table's default figures)."""
        request = self.context.get("request")
        # From the scores the other fields read: no query of its own.
        headline = headline_of(self._scores(submission))
        scores = {measure: score_json(score, request) for measure, score in headline.items()}
        return {m: scores[m] for m in sorted(scores, key=measures.rank)}

    @extend_schema_field(
        {
            "type": "object",
            "description": "The current score of each measure against each poseGT source "
            "(ATE against GROUNDTRUTH and GT-extended, ...), by measure then source; ME and "
            'REC, which need no poseGT, under the source "".',
            "additionalProperties": {"type": "object", "additionalProperties": SCORE_SCHEMA},
        }
    )
    def get_scores_by_source(self, submission: Submission) -> dict[str, dict[str, object]]:
        request = self.context.get("request")
        current = sorted(
            self._current(submission).items(),
            key=lambda item: (measures.rank(item[0][0]), source_rank(item[0][1])),
        )
        scores: dict[str, dict[str, object]] = {}
        for (measure, source), score in current:
            scores.setdefault(measure, {})[source] = score_json(score, request)
        return scores

    @extend_schema_field(ScoreHistorySerializer(many=True))
    def get_score_history(self, submission: Submission) -> list[dict[str, object]]:
        """Every score of the BS (old ones stay as history after a re-scoring)."""
        request = self.context.get("request")
        history = self._scores(submission)
        current = {score.pk for score in self._current(submission).values()}
        return ScoreHistorySerializer(
            [
                {
                    "score_id": score.pk,
                    "measure": score.measure,
                    "gt_source": score.gt_source,
                    "gt_versions": _versions(score),
                    "engine_version": score.engine_version,
                    "headline": score.headline,
                    "current": score.pk in current,
                    "ok": score.ok,
                    "created_at": score.created_at,
                    "arrays_url": _arrays_url(request, score),
                }
                for score in history
            ],
            many=True,
        ).data


def score_json(score: Score, request: Request | None) -> dict[str, object]:
    """A score as the API shows it: the engine's summary and what it was computed against."""
    body = dict(score.summary) if isinstance(score.summary, dict) else {}
    body.update(
        gt_source=score.gt_source or body.get("gt_source") or None,
        gt_source_name=pose_source_name(score.gt_source) or None,
        gt_versions=_versions(score),
        engine_version=score.engine_version,
        score_id=score.pk,
        error=score.error or None,
        arrays_url=_arrays_url(request, score),
    )
    return body


def _run_fields(run: LocalizationRun, request: Request | None) -> dict[str, object]:
    url = reverse("api:solution-run", args=[run.submission_id, run.pk])
    return {
        "id": run.pk,
        "dataset": run.dataset.key,
        "kidnap": run.kidnap,
        "name": run.original_name,
        "size": run.size,
        "sha256": run.sha256,
        "download_url": _absolute(request, url),
    }


def run_json(run: LocalizationRun, request: Request | None) -> dict[str, object]:
    return RunSerializer(_run_fields(run, request)).data


def runs_json(runs: Iterable[LocalizationRun], request: Request | None) -> list[dict[str, object]]:
    """Many runs through one serializer: DRF copies a serializer's fields for each instance,
    about a millisecond a run when each has its own."""
    return RunSerializer([_run_fields(run, request) for run in runs], many=True).data


def file_json(record: SubmissionFile, request: Request | None) -> dict[str, object]:
    url = reverse("api:solution-file", args=[record.submission_id, record.item])
    return {
        "item": record.item,
        "name": record.original_name,
        "size": record.size,
        "sha256": record.sha256,
        "content_type": record.content_type,
        "uploaded_at": record.uploaded_at,
        "download_url": _absolute(request, url),
    }


class StoredFileSerializer(ItemFileSerializer):
    item = serializers.ChoiceField(choices=Item.values)


class StatusSerializer(serializers.Serializer):
    id = serializers.IntegerField()
    status = serializers.ChoiceField(choices=Status.values)
    current_measure = serializers.CharField(allow_blank=True, help_text="While scoring.")
    attempts = serializers.IntegerField()
    failure = serializers.CharField(allow_blank=True)
    message = serializers.CharField(
        allow_blank=True,
        help_text="The state in words; for a failed BS the reason, and that no retry is "
        "coming: copy it into a new draft (POST .../copy/), fix it and submit again.",
    )


class QuotaSerializer(serializers.Serializer):
    limit = serializers.IntegerField(help_text="BSs a user may submit per UTC day.")
    used = serializers.IntegerField(help_text="Submitted today, not failed.")
    remaining = serializers.IntegerField()
    resets_at = serializers.DateTimeField(help_text="The next UTC midnight.")
