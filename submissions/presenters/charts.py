"""Each score's charts on the BS page: what to draw, gathered from the stored arrays, the GT
versions and (for the map only) the BS's features and associations; scoring.charts draws."""

from __future__ import annotations

import functools
import hashlib

import numpy as np
from django.core.cache import cache

from catalog.models import Measure, pose_source_name
from groundtruth.models import GroundTruthKind, GroundTruthVersion
from groundtruth.selectors import version_parse
from scoring.charts import (
    Chart,
    ate_chart,
    break_gaps,
    every,
    map_figure,
    me_chart,
    rec_chart,
    rpe_chart,
    sle_chart,
    trajectory_chart,
)
from scoring.engine import readers
from scoring.engine.align import RT, ScaleMode, fit_corners, usable_associations
from scoring.engine.data import Associations, Landmarks, Trajectory
from scoring.models import Score
from scoring.selectors import score_arrays
from submissions.models import Item, Submission, SubmissionFile

# Drawing a score's plots is most of the BS page's time, and they never change: a score is
# immutable, and so are the BS's files and the GT versions it names. They are kept in the
# (shared) cache; the version in the key changes with the way they are drawn or the module
# their Chart class is pickled from (v3: scoring.charts), and the time limit bounds what an
# older portal's drawing leaves behind.
CHARTS_CACHE_KEY = "bs-charts:v3"
CHARTS_CACHE_S = 3600


def version_of(score: Score, kind: str) -> GroundTruthVersion | None:
    """The score's GT version of `kind` (from its prefetched versions), if it names one."""
    return next((v for v in score.gt_versions.all() if v.series.kind == kind), None)


def score_charts(
    submission: Submission, score: Score, files: dict[str, SubmissionFile], *, ate_rt: RT | None
) -> list[Chart]:
    """The score's charts, drawn once and then taken from the cache. `ate_rt` is the RT the
    headline ATE applied (None without one): the map of ME is drawn through it."""
    key = f"{CHARTS_CACHE_KEY}:{score.pk}"
    if score.measure == Measure.ME:
        key += ":" + hashlib.sha256(repr(ate_rt).encode()).hexdigest()
    charts = cache.get(key)
    if charts is None:
        charts = _charts(submission, score, files, ate_rt=ate_rt)
        cache.set(key, charts, CHARTS_CACHE_S)
    return charts


def _charts(
    submission: Submission, score: Score, files: dict[str, SubmissionFile], *, ate_rt: RT | None
) -> list[Chart]:
    arrays = score_arrays(score)
    key = f"chart-{score.measure}-{score.pk}"
    if score.measure == Measure.ATE:
        charts = []
        against = pose_source_name(score.gt_source)
        pose = version_of(score, GroundTruthKind.POSE)
        if pose is not None and "estimate_xy" in arrays:
            charts.append(
                trajectory_chart(
                    arrays,
                    _pose_line(pose.pk, pose.sha256),
                    pose_source=pose_source_name(pose.series.source),
                    pose_number=pose.number,
                    div_id=f"{key}-trajectory",
                )
            )
        charts.append(ate_chart(arrays, div_id=f"{key}-errors", against=against))
        return charts
    if score.measure == Measure.RPE:
        return [rpe_chart(arrays, div_id=f"{key}-errors")]
    if score.measure == Measure.ME:
        charts = [me_chart(arrays, div_id=f"{key}-histogram")]
        corners_version = version_of(score, GroundTruthKind.CORNERS)
        if corners_version is not None and {Item.FEATURES, Item.ASSOCIATIONS} <= files.keys():
            charts.append(_map_chart(submission, files, corners_version, ate_rt, f"{key}-map"))
        return charts
    if score.measure == Measure.SLE:
        return [sle_chart(arrays, div_id=f"{key}-runs")]
    return [rec_chart(arrays, div_id=f"{key}-curve")]


@functools.lru_cache(maxsize=32)
def _pose_line(pk: int, sha256: str) -> tuple[np.ndarray, np.ndarray]:
    """x, y (m) of a poseGT version, thinned and broken at its gaps. Versions are immutable:
    (pk, sha256) names the content, so the parsed line is kept."""
    version = GroundTruthVersion.objects.select_related("series").get(pk=pk)
    trajectory = version_parse(version)
    assert isinstance(trajectory, Trajectory)
    keep = every(len(trajectory))
    _, x, y = break_gaps(trajectory.t[keep], trajectory.xy[keep, 0], trajectory.xy[keep, 1])
    for array in (x, y):
        array.setflags(write=False)
    return x, y


def _map_chart(
    submission: Submission,
    files: dict[str, SubmissionFile],
    corners_version: GroundTruthVersion,
    ate_rt: RT | None,
    div_id: str,
) -> Chart:
    # The one chart that reads the BS's files: ME's arrays keep distances, not the features.
    features, associations, corners = _map_material(files, corners_version)
    if ate_rt is not None:
        rt, note = ate_rt, "features moved with the RT the headline ATE applied"
    else:
        scale = ScaleMode.KNOWN if submission.scale_known else ScaleMode.UNKNOWN
        usable, _ = usable_associations(associations, corners)
        rt = fit_corners(features, corners, usable, scale=scale).rt
        note = "features moved with an RT fitted to the corners (the BS has no ATE)"
    html = map_figure(
        features,
        corners,
        associations,
        rt,
        div_id=div_id,
        corners_label=f"corners ({corners_version})",
    )
    return Chart("Map: features over the mappingGT corners", html, note)


def _map_material(
    files: dict[str, SubmissionFile], corners_version: GroundTruthVersion
) -> tuple[Landmarks, Associations, Landmarks]:
    """The BS's features and associations (items 10, 11) and the corners of a version."""
    features = _read_item(files[Item.FEATURES], readers.read_landmarks)
    associations = _read_item(files[Item.ASSOCIATIONS], readers.read_associations)
    corners = version_parse(corners_version)
    assert isinstance(corners, Landmarks)
    return features, associations, corners


def _read_item(record: SubmissionFile, reader) -> object:
    with record.file.storage.open(record.file.name, "rb") as stored:
        return reader(stored.read(), name=record.original_name)
