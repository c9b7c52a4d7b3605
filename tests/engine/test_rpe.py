import numpy as np
import pytest
from hypothesis import given, settings

from scoring.engine.data import Relations, Trajectory
from scoring.engine.errors import MeasureError
from scoring.engine.rpe import relations_from_ground_truth, rpe
from scoring.engine.se2 import compose, inverse
from tests.engine.strategies import poses, rigid, trajectory


def _line(n: int) -> Trajectory:
    t = np.arange(float(n))
    return Trajectory(t=t, xy=np.column_stack([t, np.zeros(n)]), theta=np.zeros(n))


def test_d41_one_dimensional_example_counts_an_early_error_once():
    # D4.1: an error e in the first motion only. ATE-like sums grow with T; RPE sees e once.
    gt = _line(6)
    est_x = np.array([0.0, 1.1, 2.1, 3.1, 4.1, 5.1])
    est = Trajectory(t=gt.t, xy=np.column_stack([est_x, np.zeros(6)]), theta=np.zeros(6))
    result = rpe(est, relations_from_ground_truth(gt))
    np.testing.assert_allclose(result.translation_errors, [0.1, 0, 0, 0, 0], atol=1e-12)
    assert result.translation_mean_sq == pytest.approx(0.01 / 5)  # Eq. 5
    assert result.translation.mean == pytest.approx(0.1 / 5)  # Eq. 6
    assert result.summary()["translation"]["mean_abs"] == pytest.approx(0.02)
    assert result.relations_used == 5


def test_rotation_error_of_a_turn_hand_computed():
    gt = Trajectory(t=[0.0, 1.0], xy=[[0, 0], [1, 0]], theta=[0.0, 0.5])
    est = Trajectory(t=[0.0, 1.0], xy=[[0, 0], [1, 0]], theta=[0.0, 0.3])
    result = rpe(est, relations_from_ground_truth(gt))
    assert result.rotation_errors == pytest.approx([0.2])
    assert result.translation_errors == pytest.approx([0.0], abs=1e-12)
    assert result.rotation_mean_sq == pytest.approx(0.04)


def test_relation_with_t2_before_t1_is_the_motion_backwards():
    # GT: pose at t=0 is the origin, at t=1 one metre ahead. The relation (t1=1, t2=0) is
    # the motion from t=1 back to t=0: one metre backwards. The estimate went 1.2 m.
    relations = Relations(t1=[1.0], t2=[0.0], delta=[[-1.0, 0.0, 0.0]])
    est = Trajectory(t=[0.0, 1.0], xy=[[0.0, 0.0], [1.2, 0.0]], theta=[0.0, 0.0])
    assert rpe(est, relations).translation_errors == pytest.approx([0.2])


def test_reversed_relations_give_the_same_rotation_errors():
    gt = trajectory(np.arange(10.0), poses(10, seed=2))
    est = trajectory(gt.t, poses(10, seed=3))
    forward = relations_from_ground_truth(gt)
    backward = Relations(t1=forward.t2, t2=forward.t1, delta=inverse(np.array(forward.delta)))
    a, b = rpe(est, forward), rpe(est, backward)
    np.testing.assert_allclose(b.rotation_errors, a.rotation_errors, atol=1e-9)


def test_relations_outside_the_estimate_are_left_out_and_counted():
    gt = _line(10)
    est = Trajectory(t=[2.0, 5.0], xy=[[2.0, 0.0], [5.0, 0.0]], theta=[0.0, 0.0])
    result = rpe(est, relations_from_ground_truth(gt))
    assert result.relations_total == 9
    assert result.relations_used == 3
    np.testing.assert_array_equal(result.t1, [2.0, 3.0, 4.0])


def test_no_usable_relation_is_a_measure_error():
    est = Trajectory(t=[20.0, 21.0], xy=np.zeros((2, 2)), theta=[0.0, 0.0])
    with pytest.raises(MeasureError, match="no relation"):
        rpe(est, relations_from_ground_truth(_line(5)))


def test_position_only_ground_truth_cannot_give_relations():
    gt = Trajectory(t=[0.0, 1.0], xy=np.zeros((2, 2)))
    with pytest.raises(MeasureError, match="relations file"):
        relations_from_ground_truth(gt)


def test_scale_is_applied_to_the_estimate_translations():
    gt = _line(5)
    est = Trajectory(t=gt.t, xy=np.array(gt.xy) / 4.0, theta=np.zeros(5))
    assert rpe(est, relations_from_ground_truth(gt), scale=4.0).translation.max < 1e-12
    assert rpe(est, relations_from_ground_truth(gt)).translation.mean == pytest.approx(0.75)


@settings(max_examples=80)
@given(rigid)
def test_rpe_is_unchanged_by_any_rigid_motion_of_the_estimate(motion):
    gt = trajectory(np.arange(40.0), poses(40, seed=8))
    est = trajectory(np.arange(40.0) + 0.25, poses(40, seed=9))
    moved = trajectory(est.t, compose(np.array(motion), est.poses))
    relations = relations_from_ground_truth(gt)
    a, b = rpe(est, relations), rpe(moved, relations)
    np.testing.assert_allclose(b.translation_errors, a.translation_errors, atol=1e-6)
    np.testing.assert_allclose(b.rotation_errors, a.rotation_errors, atol=1e-8)


def test_angles_wrap_across_pi():
    gt = Trajectory(t=[0.0, 1.0], xy=np.zeros((2, 2)), theta=[3.1, -3.1])
    est = Trajectory(t=[0.0, 1.0], xy=np.zeros((2, 2)), theta=[-3.1, 3.1])
    # GT turns +0.083 rad through pi, the estimate turns −0.083: the error is 0.166, not 12.2.
    result = rpe(est, relations_from_ground_truth(gt))
    assert result.rotation_errors[0] == pytest.approx(2 * (2 * np.pi - 6.2))


def test_chained_relations_sampled_once_give_each_relations_own_errors():
    # The poseGT's consecutive pairs share their timestamps and are sampled once; the same
    # relations in another order are not chained and sample t1 and t2 apart. An estimate with
    # a long gap (refused by max_gap) and a span shorter than the GT's leaves some out.
    rng = np.random.default_rng(5)
    gt_t = np.cumsum(rng.uniform(0.01, 0.03, 400))
    gt = trajectory(gt_t, poses(400, seed=1))
    est_t = np.concatenate([gt_t[20:150] + 0.004, gt_t[200:380] + 0.007])
    est = trajectory(est_t, poses(len(est_t), seed=2))
    chained = relations_from_ground_truth(gt)
    order = rng.permutation(len(chained))
    shuffled = Relations(t1=chained.t1[order], t2=chained.t2[order], delta=chained.delta[order])
    a = rpe(est, chained, max_gap=0.5)
    b = rpe(est, shuffled, max_gap=0.5)
    assert 0 < a.relations_used == b.relations_used < len(chained)
    by_time = np.argsort(b.t1)
    np.testing.assert_array_equal(b.t1[by_time], a.t1)
    assert b.translation_errors[by_time].tobytes() == a.translation_errors.tobytes()
    assert b.rotation_errors[by_time].tobytes() == a.rotation_errors.tobytes()
