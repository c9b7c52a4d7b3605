"""Multi-robot ATE and RPE: each robot as a single-robot BS, and the pooled D4.1 vector of
every robot's errors together (hand-computed)."""

import math

import numpy as np
import pytest

from scoring.engine.align import RT
from scoring.engine.ate import ate
from scoring.engine.data import Trajectory
from scoring.engine.errors import MeasureError
from scoring.engine.multirobot import Robot, multirobot_ate, multirobot_rpe
from scoring.engine.rpe import relations_from_ground_truth, rpe


def _line(t0: float, n: int, y: float = 0.0) -> Trajectory:
    t = t0 + np.arange(n, dtype=float)
    return Trajectory(t=t, xy=np.column_stack([t - t0, np.full(n, y)]), theta=np.zeros(n))


def _offset(truth: Trajectory, dy: list[float]) -> Trajectory:
    return Trajectory(
        t=truth.t, xy=truth.xy + np.column_stack([np.zeros(len(dy)), dy]), theta=truth.theta
    )


def _two_robots() -> list[Robot]:
    # Robot A: 4 poses, lateral errors 0, 0.1, 0.1, 0.2 m; robot B (100 s later, its own
    # corridor): 2 poses, errors 0.3, 0.5 m. Both given in the GT frame (RT identity).
    gt_a, gt_b = _line(0.0, 4), _line(100.0, 2, y=5.0)
    return [
        Robot("A", _offset(gt_a, [0.0, 0.1, -0.1, 0.2]), gt_a, RT()),
        Robot("B", _offset(gt_b, [0.3, -0.5]), gt_b, RT()),
    ]


def test_pooled_ate_is_the_stats_of_every_robots_errors_not_the_mean_of_means():
    result = multirobot_ate(_two_robots())
    assert result.names == ("A", "B")
    np.testing.assert_allclose(result.robots[0].errors, [0.0, 0.1, 0.1, 0.2], atol=1e-12)
    np.testing.assert_allclose(result.robots[1].errors, [0.3, 0.5], atol=1e-12)
    assert result.robots[0].translation.mean == pytest.approx(0.1)
    assert result.robots[1].translation.mean == pytest.approx(0.4)
    # Pooled over the six errors: mean 1.2 / 6 = 0.2 (the mean of means would be 0.25);
    # squares about it 0.04 + 0.01 + 0.01 + 0 + 0.01 + 0.09 = 0.16, sample std sqrt(0.16 / 5).
    std = math.sqrt(0.16 / 5)
    assert result.translation.vector == pytest.approx((0.2, std, 0.2 - 3 * std, 0.2 + 3 * std))
    assert result.translation.n == 6
    summary = result.summary()
    assert summary["coverage"] == {"gt_poses": 6, "scored": 6, "share": 1.0}
    assert [robot["name"] for robot in summary["robots"]] == ["A", "B"]
    assert summary["robots"][1]["translation"]["mean"] == pytest.approx(0.4)
    arrays = result.arrays()
    assert arrays["robot"].tolist() == [0, 0, 0, 0, 1, 1]
    np.testing.assert_allclose(arrays["errors"], [0.0, 0.1, 0.1, 0.2, 0.3, 0.5], atol=1e-12)


def test_each_robot_has_its_own_rt():
    robots = _two_robots()
    rt = RT(2.0, -1.0, math.pi / 2)
    # Robot B's estimate in a BS frame rotated and moved from the GT frame by rt.
    estimate = robots[1].estimate
    inverse = np.column_stack([estimate.xy[:, 1] - rt.y, -(estimate.xy[:, 0] - rt.x)])
    moved = Trajectory(t=estimate.t, xy=inverse, theta=estimate.theta - math.pi / 2)
    result = multirobot_ate([robots[0], Robot("B", moved, robots[1].ground_truth, rt)])
    np.testing.assert_allclose(result.robots[1].errors, [0.3, 0.5], atol=1e-9)
    assert result.translation.mean == pytest.approx(0.2)


def test_a_robot_equals_the_single_robot_ate_of_the_same_files():
    robots = _two_robots()
    alone = ate(robots[0].estimate, robots[0].ground_truth, rt=None)  # fitted RT
    pooled = multirobot_ate([Robot("A", robots[0].estimate, robots[0].ground_truth), robots[1]])
    assert pooled.robots[0].translation == alone.translation


def test_a_robot_outside_its_poseGT_is_named():
    robots = _two_robots()
    late = Trajectory(
        t=robots[1].estimate.t + 1000.0, xy=robots[1].estimate.xy, theta=robots[1].estimate.theta
    )
    with pytest.raises(MeasureError, match=r"^robot B: "):
        multirobot_ate([robots[0], Robot("B", late, robots[1].ground_truth, RT())])
    with pytest.raises(MeasureError, match="each robot is named once"):
        multirobot_ate([robots[0], robots[0]])


def test_pooled_rpe_is_over_every_robots_relations():
    robots = _two_robots()
    relations = [relations_from_ground_truth(r.ground_truth) for r in robots]
    result = multirobot_rpe(robots, relations)
    single = [rpe(r.estimate, rel) for r, rel in zip(robots, relations, strict=True)]
    # Robot A's consecutive displacements err by 0.1, 0.2, 0.3 m laterally, B's by 0.8 m.
    np.testing.assert_allclose(single[0].translation_errors, [0.1, 0.2, 0.3], atol=1e-12)
    np.testing.assert_allclose(single[1].translation_errors, [0.8], atol=1e-12)
    assert result.translation.mean == pytest.approx((0.1 + 0.2 + 0.3 + 0.8) / 4)
    summary = result.summary()
    assert summary["relations_used"] == 4
    assert summary["translation"]["mean_sq"] == pytest.approx((0.01 + 0.04 + 0.09 + 0.64) / 4)
    assert summary["robots"][0]["translation"]["mean"] == pytest.approx(0.2)
    assert result.arrays()["robot"].tolist() == [0, 0, 0, 1]
