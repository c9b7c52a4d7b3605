import math

import numpy as np
import pytest
from hypothesis import given, settings

from scoring.engine.align import RT, ScaleMode
from scoring.engine.ate import ate
from scoring.engine.data import Trajectory
from scoring.engine.errors import MeasureError
from scoring.engine.se2 import compose, inverse
from tests.engine.strategies import poses, rigid, trajectory


def _straight_gt() -> Trajectory:
    t = np.array([0.0, 1.0, 2.0, 3.0])
    return Trajectory(t=t, xy=np.column_stack([t, np.zeros(4)]), theta=np.zeros(4))


def test_hand_computed_ate_with_a_given_rt():
    gt = _straight_gt()
    est = Trajectory(
        t=gt.t, xy=[[0.0, 0.0], [1.0, 0.1], [2.0, -0.1], [3.0, 0.2]], theta=[0.0, 0.1, 0.1, 0.1]
    )
    result = ate(est, gt, rt=RT())
    np.testing.assert_allclose(result.errors, [0.0, 0.1, 0.1, 0.2], atol=1e-12)
    # mean 0.1, sample std sqrt((0.01 + 0 + 0 + 0.01) / 3)
    std = math.sqrt(0.02 / 3.0)
    assert result.vector == pytest.approx((0.1, std, 0.1 - 3 * std, 0.1 + 3 * std))
    assert result.rotation.mean == pytest.approx(0.075)
    assert result.coverage["scored"] == 4 and result.coverage["share"] == 1.0
    np.testing.assert_allclose(result.per_instant(), np.column_stack([gt.t, result.errors]))


def test_a_given_rt_moves_the_bs_frame_into_the_gt_frame():
    gt = _straight_gt()
    rt = RT(5.0, -2.0, np.pi / 2)
    # The BS saw the same path in its own frame: p_bs = R(rt)^-1 (p_gt - t).
    bs = compose(inverse(np.array([rt.x, rt.y, rt.theta])), gt.poses)
    est = Trajectory(t=gt.t, xy=bs[:, :2], theta=bs[:, 2])
    result = ate(est, gt, rt=rt)
    assert result.translation.max < 1e-12
    assert result.rotation.max < 1e-12
    assert ate(est, gt, rt=RT()).translation.mean > 1.0


def test_gt_poses_outside_the_estimate_are_left_out():
    gt = Trajectory(t=np.arange(0.0, 10.0), xy=np.zeros((10, 2)), theta=np.zeros(10))
    est = Trajectory(t=[2.5, 6.0], xy=[[0.0, 0.0], [0.0, 0.0]], theta=[0.0, 0.0])
    result = ate(est, gt, rt=RT())
    np.testing.assert_array_equal(result.t, [3.0, 4.0, 5.0, 6.0])
    assert result.coverage["gt_poses"] == 10
    assert result.coverage["share"] == pytest.approx(0.4)
    assert result.coverage["outside_span"] == 6


def test_no_overlap_is_a_measure_error_naming_the_estimate():
    gt = _straight_gt()
    est = trajectory(np.array([10.0, 11.0]), np.zeros((2, 3)), name="late.csv")
    with pytest.raises(MeasureError) as error:
        ate(est, gt, rt=RT())
    assert str(error.value).startswith("late.csv: no ground-truth timestamp")


def test_position_only_ground_truth_reports_its_mean_standard_deviation():
    gt = Trajectory(
        t=[0.0, 1.0, 2.0, 3.0],
        xy=[[0, 0], [1, 0], [2, 0], [3, 0]],
        xy_std=[[0.1, 0.2], [0.1, 0.2], [0.3, 0.4], [0.9, 0.9]],
        kind="gps",
    )
    est = Trajectory(t=[0.0, 2.0], xy=[[0.0, 0.0], [2.0, 0.0]], theta=[0.0, 0.0])
    result = ate(est, gt, rt=RT())
    assert result.rotation is None and result.rotation_errors is None
    assert result.gt_std_mean == pytest.approx({"x": 0.5 / 3, "y": 0.8 / 3})
    assert result.summary()["rotation"] is None


def test_unknown_scale_is_fitted_and_applied():
    p = poses(200, seed=3)
    gt = trajectory(np.arange(200.0), p)
    rt = RT(4.0, 1.0, -0.6)
    bs_xy = (
        np.array([[np.cos(-rt.theta), -np.sin(-rt.theta)], [np.sin(-rt.theta), np.cos(-rt.theta)]])
        @ (p[:, :2] - [rt.x, rt.y]).T
    )
    est = Trajectory(t=gt.t, xy=bs_xy.T / 3.0, theta=gt.theta - rt.theta)
    scaled = ate(est, gt, scale=ScaleMode.UNKNOWN)
    assert scaled.rt.scale == pytest.approx(3.0)
    assert scaled.translation.max < 1e-9
    assert scaled.rotation.max < 1e-9
    assert ate(est, gt).translation.mean > 1.0


@settings(max_examples=60)
@given(rigid, rigid)
def test_ate_is_invariant_to_moving_trajectory_and_rt_together(rt_values, motion):
    p = poses(50, seed=11)
    gt = trajectory(np.arange(50.0), p)
    est_poses = poses(50, seed=12)
    est = trajectory(np.arange(50.0) + 0.3, est_poses)
    rt = RT(*rt_values)
    base = ate(est, gt, rt=rt)
    # Move the BS's frame by M: poses become M ⊕ p, so the same GT-frame poses need RT ⊕ M⁻¹.
    m = np.array(motion)
    moved = trajectory(est.t, compose(m, est.poses))
    rt_moved = compose(np.array([rt.x, rt.y, rt.theta]), inverse(m))
    moved_result = ate(moved, gt, rt=RT(*rt_moved))
    np.testing.assert_allclose(moved_result.errors, base.errors, atol=1e-6)
    np.testing.assert_allclose(moved_result.rotation_errors, base.rotation_errors, atol=1e-6)


@settings(max_examples=60)
@given(rigid)
def test_fitted_ate_is_invariant_to_any_rigid_motion_of_the_estimate(motion):
    gt = trajectory(np.arange(80.0), poses(80, seed=5))
    est = trajectory(np.arange(80.0), poses(80, seed=6))
    moved = trajectory(est.t, compose(np.array(motion), est.poses))
    np.testing.assert_allclose(ate(moved, gt).errors, ate(est, gt).errors, atol=1e-6)
