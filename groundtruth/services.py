"""Changes to the ground truth: the only way a version is stored."""

from __future__ import annotations

import hashlib
from dataclasses import dataclass

from django.conf import settings
from django.contrib.auth.models import AbstractBaseUser
from django.core.files.base import ContentFile
from django.db import transaction

from catalog.models import Dataset, Location, PoseSource
from groundtruth import diff as gt_diff
from groundtruth.models import GroundTruthKind, GroundTruthSeries, GroundTruthVersion
from groundtruth.parsing import parse, summarize
from groundtruth.selectors import version_parse
from groundtruth.signals import version_stored
from portal.errors import DomainError
from scoring.engine.uploads import safe_display_name


class GroundTruthError(DomainError):
    """An amendment that cannot be stored (the reason is for the curator to read)."""

    code = "ground_truth_refused"


@dataclass(frozen=True)
class Amendment:
    version: GroundTruthVersion
    diff: dict[str, object] | None


def ground_truth_series_get_or_create(
    *,
    kind: str,
    location: Location | None = None,
    dataset: Dataset | None = None,
    source: str = "",
) -> GroundTruthSeries:
    if kind == GroundTruthKind.CORNERS:
        if location is None:
            raise GroundTruthError("a corner list belongs to a location")
        series, _ = GroundTruthSeries.objects.get_or_create(kind=kind, location=location)
        return series
    if dataset is None:
        raise GroundTruthError(f"a {kind} series belongs to a dataset")
    if kind == GroundTruthKind.POSE and source not in PoseSource.values:
        raise GroundTruthError(f"a poseGT needs a source among {PoseSource.values}")
    if kind != GroundTruthKind.POSE:
        source = ""
    series, _ = GroundTruthSeries.objects.get_or_create(kind=kind, dataset=dataset, source=source)
    return series


def ground_truth_check_size(*, size: int, file_name: str) -> None:
    """Refuse a file above GROUND_TRUTH_MAX_BYTES, before anyone reads it into memory."""
    if size > settings.GROUND_TRUTH_MAX_BYTES:
        raise GroundTruthError(
            f"{safe_display_name(file_name)}: {size} bytes is above the limit of "
            f"{settings.GROUND_TRUTH_MAX_BYTES} bytes"
        )


def ground_truth_amend(
    *,
    series: GroundTruthSeries,
    content: bytes,
    file_name: str,
    author: AbstractBaseUser | None,
    justification: str = "",
    author_name: str = "",
) -> Amendment:
    """Store `content` as the next version of `series` and return it with its diff; the BSs
    it affects are re-scored (`groundtruth.signals.version_stored`, which scoring receives).

    The file is read with the engine first (a bad file raises FormatError naming file and
    line, and nothing is stored). Every version after the first needs a justification; a
    file identical to the current version is refused. Versions are numbered under a row lock
    on the series, so two curators amending at once get N+1 and N+2, never two N+1.
    """
    justification = justification.strip()
    file_name = safe_display_name(file_name)  # as every message and page will show it
    ground_truth_check_size(size=len(content), file_name=file_name)
    parsed = parse(series.kind, content, name=file_name)
    sha256 = hashlib.sha256(content).hexdigest()
    stored_name: str | None = None
    try:
        with transaction.atomic():
            locked = GroundTruthSeries.objects.select_for_update().get(pk=series.pk)
            previous = locked.versions.order_by("-number").first()
            if previous is not None:
                _check_amends(locked, previous, justification, sha256, file_name)
            changes = gt_diff.diff(version_parse(previous), parsed) if previous else None
            version = GroundTruthVersion(
                series=locked,
                number=previous.number + 1 if previous else 1,
                original_name=file_name[:255],
                sha256=sha256,
                size=len(content),
                rows=len(parsed),
                author=author if author is not None and author.is_authenticated else None,
                author_name=author_name or (author.get_username() if author else "") or "import",
                justification=justification,
                summary=summarize(parsed),
                diff=changes,
            )
            version.file.save(file_name, ContentFile(content), save=False)
            stored_name = version.file.name
            version.save()
            # Scoring re-scores what the version affects, in this transaction.
            version_stored.send(
                sender=GroundTruthVersion, version=version, author=author, author_name=author_name
            )
    except BaseException:
        if stored_name is not None:
            # The row was not committed: do not leave its file behind.
            version.file.storage.delete(stored_name)
        raise
    return Amendment(version=version, diff=changes)


def _check_amends(
    series: GroundTruthSeries,
    previous: GroundTruthVersion,
    justification: str,
    sha256: str,
    file_name: str,
) -> None:
    """A version after the first says why, and changes something."""
    if not justification:
        raise GroundTruthError(
            f"version {previous.number + 1} of {series} needs a written justification"
        )
    if previous.sha256 == sha256:
        raise GroundTruthError(
            f"{file_name} is identical to version {previous.number}: nothing to amend"
        )


def ground_truth_series_store(
    *,
    kind: str,
    location: Location | None = None,
    dataset: Dataset | None = None,
    source: str = "",
    content: bytes,
    file_name: str,
    author: AbstractBaseUser | None,
    justification: str = "",
) -> Amendment:
    """Store `content` as the next version of the `kind` series of a location (corners) or a
    dataset (and `source`, for a poseGT), creating the series if it is new, in one
    transaction: a refused file (FormatError, GroundTruthError) leaves no empty series behind.
    The version is stored by `ground_truth_amend`, so re-scoring starts with it (its signal).
    """
    with transaction.atomic():
        series = ground_truth_series_get_or_create(
            kind=kind, location=location, dataset=dataset, source=source
        )
        return ground_truth_amend(
            series=series,
            content=content,
            file_name=file_name,
            author=author,
            justification=justification,
        )
