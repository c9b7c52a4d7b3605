"""One BS scored against one ground truth: what every measure's `score` receives, and the
idempotent store of a score.

Each measure is stored as one `Score` per (measure, poseGT source, GT versions, engine
version): the unique constraint turns a second run into a no-op, and a score already stored
against the same versions is not computed again.
"""

from __future__ import annotations

import io
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np
from django.core.files.base import ContentFile
from django.db import IntegrityError, transaction

from catalog.models import Measure
from groundtruth.models import GroundTruthVersion
from scoring.engine import ENGINE_VERSION
from scoring.engine.align import RT, Fit, ScaleMode, fit_corners, usable_associations
from scoring.engine.errors import ScoringError
from scoring.material import GroundTruth, Material
from scoring.models import Score, gt_key_of
from submissions.models import GivenMap, Item, RTSource, Submission

Computed = tuple[dict[str, object], dict[str, np.ndarray]]  # (summary, per-item arrays)


@dataclass
class Outcome:
    """What one scoring run produced: scores stored, measures that failed and why."""

    stored: list[Score] = field(default_factory=list)
    errors: dict[str, str] = field(default_factory=dict)
    # Computed but not yet saved, with the GT versions each is against (`MeasureRun.defer`):
    # the caller saves them with `scores_save`, in the transaction that ends the work.
    unsaved: list[tuple[Score, list[GroundTruthVersion]]] = field(default_factory=list)

    def failed(self, measures: tuple[str, ...]) -> bool:
        return any(m in measures for m in self.errors)

    def message(self) -> str:
        """One line per failed measure, `ATE: why`, in the order they were scored."""
        return "\n".join(f"{m.upper()}: {e}" for m, e in self.errors.items())


@dataclass
class MeasureRun:
    """One BS scored against one ground truth. The RT fitted to the corners is computed at
    most once, and only if an ATE that needs it is computed; `headline_rt` is the RT of the
    headline ATE, once ATE is scored (None when it failed)."""

    submission: Submission
    material: Material
    truth: GroundTruth
    outcome: Outcome
    headline_rt: RT | None = None
    # The BS's scores with this engine by (measure, source, GT key), when the caller read
    # them for many BSs at once (re-scoring); None: each is looked up when stored.
    known: dict[tuple[str, str, str], Score] | None = None
    # Keep new scores in `outcome.unsaved` (their arrays already in storage) instead of a
    # transaction each: re-scoring saves a few BSs' scores in one (`scores_save`).
    defer: bool = False
    _corner_fit: tuple[Fit, list[str]] | None = None
    _rt_versions: list[GroundTruthVersion] | None = None

    @property
    def scale(self) -> ScaleMode:
        return ScaleMode.KNOWN if self.submission.scale_known else ScaleMode.UNKNOWN

    @property
    def has_map(self) -> bool:
        """Items 10 and 11 are given and apply (not where the mappingGT drawings were the
        map a self-localization BS was given: a file stored for them is not scored)."""
        if self.submission.given_map == GivenMap.MAPPING_GT:
            return False
        return self.material.has(Item.FEATURES) and self.material.has(Item.ASSOCIATIONS)

    def corner_fit(self) -> tuple[Fit, list[str]]:
        """The RT fitted to the current corners, and the associations dropped for it."""
        if self._corner_fit is None:
            corners = self.truth.corners()
            usable, dropped = usable_associations(self.material.associations, corners)
            try:
                fit = fit_corners(self.material.features, corners, usable, scale=self.scale)
            except ScoringError as error:
                raise ScoringError(f"RT fit to the corners: {error}") from error
            self._corner_fit = (fit, dropped)
        return self._corner_fit

    def rt_versions(self) -> list[GroundTruthVersion]:
        """The corner list the BS's RT depends on when it is fitted to the corners (none for
        other RTs); an RT that cannot be fitted is ATE's error."""
        if self._rt_versions is None:
            self._rt_versions = []
            if self.submission.rt_source == RTSource.FIT_CORNERS:
                if self.truth.corners_version is None or not self.has_map:
                    self.outcome.errors[Measure.ATE] = (
                        "an RT fitted to the corners needs the mappingGT, the features and "
                        "the associations"
                    )
                else:
                    self._rt_versions = [self.truth.corners_version]
        return self._rt_versions

    def store(
        self,
        measure: str,
        source: str,
        versions: list[GroundTruthVersion],
        *,
        compute: Callable[[], Computed],
        headline: bool = True,
    ) -> Score:
        """The score of `measure` against `versions`: the one stored before, else computed
        now (a ScoringError stored as the score's error). Errors of headline scores go to the
        outcome; a secondary poseGT source that the estimate misses fails nothing."""
        identity = {
            "submission": self.submission,
            "measure": measure,
            "gt_source": source,
            "gt_key": gt_key_of(versions),
            "engine_version": ENGINE_VERSION,
        }
        if self.known is None:
            existing = Score.objects.filter(**identity).first()
        else:
            existing = self.known.get((measure, source, identity["gt_key"]))
        if existing is not None:
            # Scored before against the same GT with the same engine: a no-op.
            if existing.error and headline:
                self.outcome.errors[measure] = existing.error
            return existing
        try:
            summary, arrays = compute()
            error = ""
        except ScoringError as failure:
            summary, arrays, error = None, {}, str(failure)
            if headline:
                self.outcome.errors[measure] = error
        score = Score(**identity, headline=headline, summary=summary, error=error)
        if arrays:
            score.arrays.save("arrays.npz", _arrays_file(arrays), save=False)
        if self.defer:
            self.outcome.unsaved.append((score, versions))
            return score
        saved = _score_save(score, versions, identity)
        if saved is score:
            self.outcome.stored.append(score)
        return saved


def _score_save(score: Score, versions: list[GroundTruthVersion], identity: dict) -> Score:
    """Save one new score with its GT version links; the one another worker stored meanwhile
    under the same identity when there is one (then this one's arrays are deleted)."""
    try:
        with transaction.atomic():
            score.save()
            # A new score has no links yet: insert them, without `set`'s read of the old.
            Score.gt_versions.through.objects.bulk_create(
                Score.gt_versions.through(score_id=score.pk, groundtruthversion_id=v.pk)
                for v in versions
            )
    except IntegrityError:
        # Another worker stored the same score in the meantime: keep theirs.
        if score.arrays.name:
            score.arrays.storage.delete(score.arrays.name)
        return Score.objects.get(**identity)
    return score


def scores_save(unsaved: list[tuple[Score, list[GroundTruthVersion]]]) -> list[Score]:
    """Save scores computed with `MeasureRun.defer` (those of a few BSs): two INSERTs for them
    all, or, when one of them was stored meanwhile by another worker (a takeover), one at a
    time as `MeasureRun.store` does. Returns the score stored under each identity, in order:
    the one given, or the one found."""
    if not unsaved:
        return []
    scores = [score for score, _ in unsaved]
    try:
        with transaction.atomic():
            Score.objects.bulk_create(scores)
            Score.gt_versions.through.objects.bulk_create(
                Score.gt_versions.through(score_id=score.pk, groundtruthversion_id=v.pk)
                for score, versions in unsaved
                for v in versions
            )
    except IntegrityError:
        for score in scores:
            score.pk = None  # the rolled-back INSERT gave it an id
            score._state.adding = True
        return [_score_save(score, versions, _identity(score)) for score, versions in unsaved]
    return scores


def _identity(score: Score) -> dict[str, object]:
    return {
        "submission_id": score.submission_id,
        "measure": score.measure,
        "gt_source": score.gt_source,
        "gt_key": score.gt_key,
        "engine_version": score.engine_version,
    }


def _arrays_file(arrays: dict[str, np.ndarray]) -> ContentFile:
    """The arrays as an `.npz` (what `numpy.load` reads), deflated at level 1: a third of the
    CPU of `numpy.savez_compressed`'s level 6 for files about 10 % larger (an ME's per-corner
    arrays: 2.3 against 3.4 ms, 68 against 61 KB, measured), paid once per new score."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED, compresslevel=1) as npz:
        for name, array in arrays.items():
            with npz.open(f"{name}.npy", "w", force_zip64=True) as member:
                np.lib.format.write_array(member, np.asanyarray(array), allow_pickle=False)
    return ContentFile(buffer.getvalue(), name="arrays.npz")
