"""Computing and storing the measures of one BS from its material and the ground truth: what
scoring (`scoring.services`) and re-scoring (`scoring.rescoring`) both run, each under its own
lease (`scoring.lease`).

Each measure is stored as one `Score` per (measure, poseGT source, GT versions, engine
version): the unique constraint turns a second run into a no-op, and a score already stored
against the same versions is not computed again.
"""

from __future__ import annotations

import io
from collections.abc import Callable
from dataclasses import dataclass, field
from functools import partial

import numpy as np
from django.core.files.base import ContentFile
from django.db import IntegrityError, transaction

from catalog.models import Measure
from groundtruth.models import GroundTruthVersion
from scoring.engine import ENGINE_VERSION
from scoring.engine.align import RT, Fit, ScaleMode, fit_corners, usable_associations
from scoring.engine.ate import ate
from scoring.engine.errors import ScoringError
from scoring.engine.me import me
from scoring.engine.rec import rec
from scoring.engine.rpe import relations_from_ground_truth, rpe
from scoring.engine.sle import LocalizationRun as EngineRun
from scoring.engine.sle import sle
from scoring.material import GroundTruth, Material, current_ground_truth
from scoring.models import Score, gt_key_of
from submissions.models import Item, RTSource, Submission

MANDATORY = (Measure.ATE, Measure.REC)

Computed = tuple[dict[str, object], dict[str, np.ndarray]]  # (summary, per-item arrays)


@dataclass
class Outcome:
    """What one scoring run produced: scores stored, measures that failed and why."""

    stored: list[Score] = field(default_factory=list)
    errors: dict[str, str] = field(default_factory=dict)

    def mandatory_failed(self, *also: str) -> bool:
        """Whether a mandatory measure (or one of `also`, e.g. "files") failed."""
        return any(m in (*MANDATORY, *also) for m in self.errors)

    def message(self) -> str:
        """One line per failed measure, `ATE: why`, in the order they were scored."""
        return "\n".join(f"{m.upper()}: {e}" for m, e in self.errors.items())


@dataclass
class _Run:
    """One BS scored against one ground truth; the RT fitted to the corners is computed at
    most once, and only if an ATE that needs it is computed."""

    submission: Submission
    material: Material
    truth: GroundTruth
    outcome: Outcome
    _corner_fit: tuple[Fit, list[str]] | None = None

    @property
    def scale(self) -> ScaleMode:
        return ScaleMode.KNOWN if self.submission.scale_known else ScaleMode.UNKNOWN

    @property
    def has_map(self) -> bool:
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


def score_measures(
    *,
    submission: Submission,
    material: Material,
    truth: GroundTruth,
    outcome: Outcome,
    step: Callable[[str], None],
) -> None:
    """Compute and store every measure the BS has material for, against `truth`.

    `step(measure)` is called before each measure: it shows progress and renews the caller's
    lease, and raises TakenOver when another worker has taken the work over. Files are parsed
    only for the measures that are computed.
    """
    run = _Run(submission=submission, material=material, truth=truth, outcome=outcome)
    corner_fit_versions = _corner_fit_versions(run)
    step(Measure.ATE)
    headline_rt = _score_ate(run, corner_fit_versions)
    step(Measure.RPE)
    _score_rpe(run, headline_rt)
    step(Measure.ME)
    _score_me(run)
    step(Measure.SLE)
    if material.run_records and headline_rt is not None:
        _score_sle(run, headline_rt, corner_fit_versions)
    step(Measure.REC)
    _store(run, Measure.REC, "", [], compute=partial(_compute_rec, material))


def _corner_fit_versions(run: _Run) -> list[GroundTruthVersion]:
    """The corner list an RT fitted to the corners depends on (none for other RTs)."""
    if run.submission.rt_source != RTSource.FIT_CORNERS:
        return []
    if run.truth.corners_version is None or not run.has_map:
        run.outcome.errors[Measure.ATE] = (
            "an RT fitted to the corners needs the mappingGT, the features and the associations"
        )
        return []
    return [run.truth.corners_version]


def _score_ate(run: _Run, corner_fit_versions: list[GroundTruthVersion]) -> RT | None:
    """ATE against every poseGT source; the RT of the headline source's (SLE and RPE use it)."""
    if Measure.ATE in run.outcome.errors:
        return None
    if not run.truth.pose_versions:
        run.outcome.errors[Measure.ATE] = "the dataset has no poseGT yet"
    headline_rt = None
    for source, version in run.truth.pose_versions.items():
        is_headline = source == run.truth.headline_source
        score = _store(
            run,
            Measure.ATE,
            source,
            [version, *corner_fit_versions],
            headline=is_headline,
            compute=partial(_compute_ate, run, source),
        )
        if is_headline and score is not None and score.ok:
            headline_rt = RT(**score.summary["rt"])
    return headline_rt


def _compute_ate(run: _Run, source: str) -> Computed:
    applied, fit = _rt_of(run.submission), None
    if run.submission.rt_source == RTSource.FIT_CORNERS:
        fit, dropped = run.corner_fit()
        applied = fit.rt
    result = ate(run.material.trajectory, run.truth.pose(source), rt=applied, scale=run.scale)
    arrays = {
        "t": result.t,
        "errors": result.errors,
        "estimate_xy": result.estimate_xy,
        "ground_truth_xy": result.ground_truth_xy,
    }
    if result.rotation_errors is not None:
        arrays["rotation_errors"] = result.rotation_errors
    summary = result.summary()
    if fit is not None:
        details = fit.to_dict()
        details.pop("rt")
        summary["corner_fit"] = {**details, "dropped_associations": dropped}
    return summary, arrays


def _rt_of(submission: Submission) -> RT | None:
    if submission.rt_source == RTSource.VALUE:
        return RT(submission.rt_x, submission.rt_y, submission.rt_theta)
    return None


def _score_rpe(run: _Run, headline_rt: RT | None) -> None:
    """RPE over the custom relations, or else over the headline poseGT if it has theta."""
    truth = run.truth
    if truth.relations_version is not None:
        version, source = truth.relations_version, "relations"
    elif truth.headline_source and truth.pose(truth.headline_source).has_orientation:
        version, source = truth.pose_versions[truth.headline_source], truth.headline_source
    else:
        return
    scale = headline_rt.scale if headline_rt and not run.submission.scale_known else 1.0
    _store(run, Measure.RPE, source, [version], compute=partial(_compute_rpe, run, source, scale))


def _compute_rpe(run: _Run, source: str, scale: float) -> Computed:
    if source == "relations":
        relations = run.truth.relations()
    else:
        relations = relations_from_ground_truth(run.truth.pose(source))
    result = rpe(run.material.trajectory, relations, scale=scale)
    return result.summary(), {
        "t1": result.t1,
        "t2": result.t2,
        "translation_errors": result.translation_errors,
        "rotation_errors": result.rotation_errors,
    }


def _score_me(run: _Run) -> None:
    if not run.has_map:
        return
    if run.truth.corners_version is None:
        run.outcome.errors[Measure.ME] = "the location has no mappingGT corner list yet"
        return
    _store(run, Measure.ME, "", [run.truth.corners_version], compute=partial(_compute_me, run))


def _compute_me(run: _Run) -> Computed:
    corners = run.truth.corners()
    usable, dropped = usable_associations(run.material.associations, corners)
    result = me(run.material.features, corners, usable, scale=run.scale)
    summary = result.summary()
    summary["dropped_associations"] = dropped
    return summary, {
        "gt_a": result.gt_a,
        "gt_b": result.gt_b,
        "d_gt": result.d_gt,
        "d": result.d,
        "normalized": result.normalized_values,
    }


def _compute_rec(material: Material) -> Computed:
    result = rec(material.rec)
    return result.summary(), {
        "t": result.t,
        "running_time": result.running_time,
        "fitted": result.fitted(result.t),
    }


def _score_sle(run: _Run, rt: RT, corner_fit_versions: list[GroundTruthVersion]) -> None:
    """SLE over the runs; its GT key names every poseGT and kidnap set it depends on."""
    versions: list[GroundTruthVersion] = list(corner_fit_versions)
    truths: dict[int, GroundTruth] = {}
    for record in run.material.run_records:
        if record.dataset_id not in truths:
            truths[record.dataset_id] = current_ground_truth(record.dataset)
        truth = truths[record.dataset_id]
        if truth.headline_source is None:
            run.outcome.errors[Measure.SLE] = f"{record.dataset.key} has no poseGT yet"
            return
        version = truth.pose_versions[truth.headline_source]
        if version not in versions:
            versions.append(version)
    instance = run.submission.bp_instance
    localization = {
        d.pk: truths.get(d.pk) or current_ground_truth(d)
        for d in instance.dataset.location.datasets.exclude(pk=instance.dataset_id)
    }
    for truth in localization.values():
        if truth.kidnaps_version is not None and truth.kidnaps_version not in versions:
            versions.append(truth.kidnaps_version)
    compute = partial(_compute_sle, run, rt, truths, list(localization.values()))
    _store(run, Measure.SLE, "", versions, compute=compute)


def _compute_sle(
    run: _Run, rt: RT, truths: dict[int, GroundTruth], localization: list[GroundTruth]
) -> Computed:
    runs = [
        EngineRun(
            kidnap=record.kidnap,
            trajectory=run.material.run_trajectory(record),
            ground_truth=truths[record.dataset_id].pose(truths[record.dataset_id].headline_source),
            dataset=record.dataset.key,
        )
        for record in run.material.run_records
    ]
    expected = sum(truth.kidnap_count() for truth in localization)
    result = sle(runs, rt=rt, runs_expected=expected or None)
    arrays = {"t": result.t, "errors": result.errors, "run": result.run_of_error}
    if result.rotation_errors is not None:
        arrays["rotation_errors"] = result.rotation_errors
    return result.summary(), arrays


def _arrays_file(arrays: dict[str, np.ndarray]) -> ContentFile:
    buffer = io.BytesIO()
    np.savez_compressed(buffer, **arrays)
    return ContentFile(buffer.getvalue(), name="arrays.npz")


def _store(
    run: _Run,
    measure: str,
    source: str,
    versions: list[GroundTruthVersion],
    *,
    compute: Callable[[], Computed],
    headline: bool = True,
) -> Score:
    """The score of `measure` against `versions`: the one stored before, else computed now
    (a ScoringError stored as the score's error). Errors of headline scores go to the
    outcome; a secondary poseGT source that the estimate misses fails nothing."""
    identity = {
        "submission": run.submission,
        "measure": measure,
        "gt_source": source,
        "gt_key": gt_key_of(versions),
        "engine_version": ENGINE_VERSION,
    }
    existing = Score.objects.filter(**identity).first()
    if existing is not None:
        # Scored before against the same GT with the same engine: a no-op.
        if existing.error and headline:
            run.outcome.errors[measure] = existing.error
        return existing
    try:
        summary, arrays = compute()
        error = ""
    except ScoringError as failure:
        summary, arrays, error = None, {}, str(failure)
        if headline:
            run.outcome.errors[measure] = error
    score = Score(**identity, headline=headline, summary=summary, error=error)
    stored_name = None
    try:
        with transaction.atomic():
            if arrays:
                score.arrays.save("arrays.npz", _arrays_file(arrays), save=False)
                stored_name = score.arrays.name
            score.save()
            score.gt_versions.set(versions)
    except IntegrityError:
        # Another worker stored the same score in the meantime: keep theirs.
        if stored_name:
            score.arrays.storage.delete(stored_name)
        return Score.objects.get(**identity)
    run.outcome.stored.append(score)
    return score

