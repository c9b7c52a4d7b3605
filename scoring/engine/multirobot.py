"""ATE and RPE of a multi-robot BS (D4.1, "Further BPs"): per robot and pooled over the robots.

A multi-robot BS gives one trajectory per component dataset, on the multi-robot dataset's
common timeline (seconds; the components' poseGT shifted onto it, `groundtruth.selectors.
multirobot_ground_truth`). Each robot is scored as a single-robot BS against its own
component's poseGT (`ate`, `rpe`, each with its own RT); the pooled figure is D4.1's vector of
every robot's errors together: `stats` of the concatenation, so a robot with more scored
instants weighs more (it is not the mean of the robots' means).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from scoring.engine.align import RT, ScaleMode
from scoring.engine.ate import ATEResult, ate
from scoring.engine.data import Relations, Trajectory
from scoring.engine.errors import MeasureError
from scoring.engine.rpe import RPEResult, rpe
from scoring.engine.stats import Stats, stats


@dataclass(frozen=True)
class Robot:
    """One robot of a multi-robot BS: its estimate (BS frame, common timeline), its component's
    poseGT (GT frame, common timeline) and the RT to apply (None: fitted to that poseGT)."""

    name: str
    estimate: Trajectory
    ground_truth: Trajectory
    rt: RT | None = None


def _names(robots: Sequence[Robot]) -> tuple[str, ...]:
    if not robots:
        raise MeasureError("a multi-robot BS has at least one robot's trajectory")
    names = tuple(robot.name for robot in robots)
    if len(set(names)) != len(names):
        raise MeasureError(f"each robot is named once: {', '.join(names)}")
    return names


def _pooled(arrays: Sequence[np.ndarray | None], what: str) -> Stats | None:
    if any(array is None for array in arrays):
        return None
    return stats(np.concatenate(arrays), what=what)


@dataclass(frozen=True, eq=False)
class MultiRobotATE:
    """ATE of each robot (`robots`, in the order given) and pooled over all of them.

    `robot_index` (M,) int: the robot of each pooled instant, in the order of `robots`; the
    pooled arrays are the robots' arrays one after the other (t in s, errors in m).
    """

    names: tuple[str, ...]
    robots: tuple[ATEResult, ...]
    translation: Stats
    rotation: Stats | None

    @property
    def robot_index(self) -> np.ndarray:
        return np.repeat(np.arange(len(self.robots)), [len(r.t) for r in self.robots])

    def summary(self) -> dict[str, object]:
        """The pooled blocks as a single-robot ATE names them, and each robot's own summary."""
        gt_poses = sum(int(r.coverage["gt_poses"]) for r in self.robots)
        scored = sum(int(r.coverage["scored"]) for r in self.robots)
        return {
            "translation": self.translation.to_dict(),
            "rotation": self.rotation.to_dict() if self.rotation else None,
            "coverage": {"gt_poses": gt_poses, "scored": scored, "share": scored / gt_poses},
            "robots": [
                {"name": name, **result.summary()}
                for name, result in zip(self.names, self.robots, strict=True)
            ],
        }

    def arrays(self) -> dict[str, np.ndarray]:
        """The pooled per-instant arrays and `robot` (the index of each instant's robot)."""
        arrays = {
            "robot": self.robot_index,
            "t": np.concatenate([r.t for r in self.robots]),
            "errors": np.concatenate([r.errors for r in self.robots]),
            "estimate_xy": np.concatenate([r.estimate_xy for r in self.robots]),
            "ground_truth_xy": np.concatenate([r.ground_truth_xy for r in self.robots]),
        }
        if all(r.rotation_errors is not None for r in self.robots):
            arrays["rotation_errors"] = np.concatenate([r.rotation_errors for r in self.robots])
        return arrays


def multirobot_ate(robots: Sequence[Robot], *, scale: ScaleMode = ScaleMode.KNOWN) -> MultiRobotATE:
    """ATE of every robot against its component's poseGT, and pooled (a robot that cannot be
    scored fails the whole: its MeasureError names it)."""
    names = _names(robots)
    results = []
    for robot in robots:  # a loop over the robots (a handful), each vectorised inside
        try:
            results.append(ate(robot.estimate, robot.ground_truth, rt=robot.rt, scale=scale))
        except MeasureError as error:
            raise MeasureError(f"robot {robot.name}: {error}") from error
    return MultiRobotATE(
        names=names,
        robots=tuple(results),
        translation=_pooled([r.errors for r in results], "translation errors"),
        rotation=_pooled([r.rotation_errors for r in results], "orientation errors"),
    )


@dataclass(frozen=True, eq=False)
class MultiRobotRPE:
    """RPE of each robot over its component's relations, and pooled over all relations used."""

    names: tuple[str, ...]
    robots: tuple[RPEResult, ...]
    translation: Stats
    rotation: Stats

    def summary(self) -> dict[str, object]:
        translation = np.concatenate([r.translation_errors for r in self.robots])
        rotation = np.concatenate([r.rotation_errors for r in self.robots])
        return {
            "translation": {
                **self.translation.to_dict(),
                "mean_sq": float(np.mean(translation**2)),
                "mean_abs": self.translation.mean,
            },
            "rotation": {
                **self.rotation.to_dict(),
                "mean_sq": float(np.mean(rotation**2)),
                "mean_abs": self.rotation.mean,
            },
            "relations_used": sum(r.relations_used for r in self.robots),
            "relations_total": sum(r.relations_total for r in self.robots),
            "scale": self.robots[0].scale,
            "robots": [
                {"name": name, **result.summary()}
                for name, result in zip(self.names, self.robots, strict=True)
            ],
        }

    def arrays(self) -> dict[str, np.ndarray]:
        counts = [len(r.t1) for r in self.robots]
        return {
            "robot": np.repeat(np.arange(len(self.robots)), counts),
            "t1": np.concatenate([r.t1 for r in self.robots]),
            "t2": np.concatenate([r.t2 for r in self.robots]),
            "translation_errors": np.concatenate([r.translation_errors for r in self.robots]),
            "rotation_errors": np.concatenate([r.rotation_errors for r in self.robots]),
        }


def multirobot_rpe(
    robots: Sequence[Robot], relations: Sequence[Relations], *, scale: float = 1.0
) -> MultiRobotRPE:
    """RPE of every robot over its component's relations (`relations[i]` for `robots[i]`,
    on the common timeline), and pooled."""
    names = _names(robots)
    if len(relations) != len(robots):
        raise MeasureError(f"{len(relations)} relation sets for {len(robots)} robots")
    results = []
    for robot, own in zip(robots, relations, strict=True):
        try:
            results.append(rpe(robot.estimate, own, scale=scale))
        except MeasureError as error:
            raise MeasureError(f"robot {robot.name}: {error}") from error
    return MultiRobotRPE(
        names=names,
        robots=tuple(results),
        translation=stats(
            np.concatenate([r.translation_errors for r in results]),
            what="translational relation errors",
        ),
        rotation=stats(
            np.concatenate([r.rotation_errors for r in results]),
            what="rotational relation errors",
        ),
    )
