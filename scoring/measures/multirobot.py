"""ATE and RPE of a multi-robot BS (D4.1, "Further BPs"): each robot's trajectory against its
component's poseGT on the common timeline, and pooled over the robots (`scoring.engine.
multirobot`). The ATE and RPE specs hand a multi-robot BS to these; the stored summary has
the pooled blocks where a single-robot summary has its own (so the table's row, its exports
and the admissibility read it unchanged) and `robots`, each robot's summary, for the BS page.
"""

from __future__ import annotations

from dataclasses import replace
from functools import partial

import numpy as np

from catalog.models import Measure
from groundtruth.models import GroundTruthVersion
from scoring.charts import Chart, ate_chart, break_gaps, every, rpe_chart, trajectory_chart
from scoring.engine.align import RT
from scoring.engine.errors import MeasureError
from scoring.engine.multirobot import Robot, multirobot_ate, multirobot_rpe
from scoring.engine.rpe import relations_from_ground_truth
from scoring.measures.base import ChartInput
from scoring.measures.run import Computed, MeasureRun
from submissions.models import RTSource

# What a multi-robot score's gt_source says: the components' headline poseGTs.
SOURCE = "robots"


def _versions(run: MeasureRun) -> list[GroundTruthVersion]:
    """The components' poseGT versions, each once (a dataset may be two components)."""
    unique: dict[int, GroundTruthVersion] = {}
    for shifted in run.truth.robots():
        unique.setdefault(shifted.version.pk, shifted.version)
    return list(unique.values())


def _robots(run: MeasureRun) -> list[Robot]:
    """Each robot's estimate against its component's shifted poseGT, with its own RT."""
    truths = {shifted.component.pk: shifted for shifted in run.truth.robots()}
    robots = []
    for record in run.material.robot_records:
        shifted = truths[record.component_id]
        rt = None
        if record.rt_source == RTSource.VALUE:
            rt = RT(record.rt_x, record.rt_y, record.rt_theta)
        elif record.rt_source == RTSource.FIT_CORNERS:
            rt = run.corner_fit()[0].rt  # the merged map's frame, one for every robot
        robots.append(
            Robot(
                name=shifted.component.name,
                estimate=run.material.robot_trajectory(record),
                ground_truth=shifted.trajectory,
                rt=rt,
            )
        )
    return robots


def score_ate(run: MeasureRun) -> None:
    """ATE per robot and pooled, against the components' current poseGTs (and the corner
    list too when a robot's RT is fitted to it)."""
    if not run.material.robot_records:
        return
    if not run.truth.robots():
        run.outcome.errors[Measure.ATE] = "a component of the multi-robot dataset has no poseGT"
        return
    versions = _versions(run)
    if any(r.rt_source == RTSource.FIT_CORNERS for r in run.material.robot_records):
        if run.truth.corners_version is None or not run.has_map:
            run.outcome.errors[Measure.ATE] = (
                "an RT fitted to the corners needs the mappingGT, the features and the associations"
            )
            return
        versions.append(run.truth.corners_version)
    run.store(Measure.ATE, SOURCE, versions, compute=partial(_compute_ate, run))


def _compute_ate(run: MeasureRun) -> Computed:
    result = multirobot_ate(_robots(run), scale=run.scale)
    return result.summary(), result.arrays()


def score_rpe(run: MeasureRun) -> None:
    """RPE per robot and pooled, over consecutive poses of each component's poseGT."""
    if not run.material.robot_records or not run.truth.robots():
        return
    if any(shifted.trajectory.theta is None for shifted in run.truth.robots()):
        return  # positions only: no default relations (D4.1's RPE needs orientation)
    run.store(Measure.RPE, SOURCE, _versions(run), compute=partial(_compute_rpe, run))


def _compute_rpe(run: MeasureRun) -> Computed:
    robots = _robots(run)
    if not robots:
        raise MeasureError("no robot's trajectory to score")
    relations = [relations_from_ground_truth(robot.ground_truth) for robot in robots]
    result = multirobot_rpe(robots, relations)
    return result.summary(), result.arrays()


def _of_robot(arrays: dict[str, np.ndarray], index: int) -> dict[str, np.ndarray]:
    mine = arrays["robot"] == index
    return {name: values[mine] for name, values in arrays.items()}


def _titled(chart: Chart, name: str) -> Chart:
    return replace(chart, title=f"{name}: {chart.title}")


def ate_charts(chart_input: ChartInput) -> list[Chart]:
    """Per robot: its estimate after its RT over its poseGT at the scored instants, and its
    errors over the common timeline."""
    arrays, key = chart_input.arrays, chart_input.div_key
    drawn = []
    for index, robot in enumerate(chart_input.score.summary.get("robots") or []):
        own = _of_robot(arrays, index)
        if not len(own["t"]):
            continue
        truth = own["ground_truth_xy"][every(len(own["t"]))]
        _, x, y = break_gaps(own["t"][every(len(own["t"]))], truth[:, 0], truth[:, 1])
        name = robot["name"]
        drawn.append(
            _titled(
                trajectory_chart(
                    own,
                    (x, y),
                    pose_source="of its component",
                    pose_number=0,
                    div_id=f"{key}-r{index}-trajectory",
                ),
                name,
            )
        )
        drawn.append(_titled(ate_chart(own, div_id=f"{key}-r{index}-errors"), name))
    return drawn


def rpe_charts(chart_input: ChartInput) -> list[Chart]:
    """Per robot: its relation errors."""
    arrays, key = chart_input.arrays, chart_input.div_key
    return [
        _titled(rpe_chart(_of_robot(arrays, index), div_id=f"{key}-r{index}-errors"), robot["name"])
        for index, robot in enumerate(chart_input.score.summary.get("robots") or [])
        if (arrays["robot"] == index).any()
    ]
