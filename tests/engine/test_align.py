import numpy as np
import pytest
from hypothesis import given, settings

from scoring.engine.align import RT, ScaleMode, fit_corners, fit_points, fit_trajectory
from scoring.engine.data import Associations, Landmarks, Origin, Trajectory
from scoring.engine.errors import MeasureError
from scoring.engine.se2 import rotate
from tests.engine.strategies import rigid


def _points(n: int = 20, seed: int = 1) -> np.ndarray:
    return np.random.default_rng(seed).uniform(-10.0, 10.0, (n, 2))


def test_rigid_fit_recovers_a_known_rt():
    source = _points()
    target = rotate(source, 0.3) + [1.0, 2.0]
    fit = fit_points(source, target)
    assert (fit.rt.x, fit.rt.y, fit.rt.theta, fit.rt.scale) == pytest.approx((1.0, 2.0, 0.3, 1.0))
    assert fit.rmse < 1e-12
    assert not fit.mirrored_better


def test_similarity_is_applied_exactly_as_fitted():
    # GT = s·R·p + t. The 2009 toolkit fitted s·(R·p + t) and applied R·(s·p) + t, which
    # leaves a residual of (s − 1)·|t| when s ≠ 1 and t ≠ 0; the engine must leave none.
    source = _points()
    target = 0.5 * rotate(source, -1.1) + [10.0, -4.0]
    fit = fit_points(source, target, scale=ScaleMode.UNKNOWN)
    assert fit.rt.scale == pytest.approx(0.5)
    assert (fit.rt.x, fit.rt.y, fit.rt.theta) == pytest.approx((10.0, -4.0, -1.1))
    np.testing.assert_allclose(fit.rt.apply_points(source), target, atol=1e-9)
    assert fit.residuals.max() < 1e-9


def test_rigid_fit_does_not_fit_scale():
    source = _points()
    target = 2.0 * source
    fit = fit_points(source, target)
    assert fit.rt.scale == 1.0
    assert fit.rmse > 1.0


def test_fit_never_reflects_and_flags_a_mirrored_bs():
    source = _points()
    mirrored_target = rotate(source * [1.0, -1.0], 0.7) + [3.0, 1.0]
    fit = fit_points(source, mirrored_target)
    assert fit.rt.scale == 1.0  # a rotation: nothing can turn it into a reflection
    assert fit.rmse > 1.0
    assert fit.mirrored_rmse < 1e-9
    assert fit.mirrored_better
    assert fit.to_dict()["mirrored_better"] is True


def test_fit_needs_two_pairs():
    with pytest.raises(MeasureError, match="at least 2 pairs"):
        fit_points(np.zeros((1, 2)), np.zeros((1, 2)))


@settings(max_examples=100)
@given(rigid)
def test_fit_recovers_any_rigid_motion(motion):
    x, y, theta = motion
    source = _points(seed=7)
    target = rotate(source, theta) + [x, y]
    fit = fit_points(source, target)
    np.testing.assert_allclose(fit.rt.apply_points(source), target, atol=1e-7)


def test_trajectory_fit_over_an_interval_ignores_what_is_outside():
    t = np.arange(0.0, 20.0, 0.5)
    gt_xy = np.column_stack([np.cos(t / 3.0) * 5.0, np.sin(t / 3.0) * 5.0])
    gt = Trajectory(t=t, xy=gt_xy, theta=np.zeros(len(t)))
    true_rt = RT(2.0, -1.0, 0.4)
    bs_xy = rotate(gt_xy - [true_rt.x, true_rt.y], -true_rt.theta)
    bs_xy[t > 10.0] += [3.0, 0.0]  # the estimate goes wrong after t = 10 s
    est = Trajectory(t=t, xy=bs_xy, theta=np.zeros(len(t)))
    whole = fit_trajectory(est, gt)
    part = fit_trajectory(est, gt, interval=(0.0, 10.0))
    assert (part.rt.x, part.rt.y, part.rt.theta) == pytest.approx((2.0, -1.0, 0.4))
    assert part.pairs == int(np.count_nonzero(t <= 10.0))
    assert abs(whole.rt.x - 2.0) > 0.1


def test_corner_fit_reports_a_residual_per_association_and_names_unknown_ids():
    corners = Landmarks(ids=[1, 2, 3, 4], xy=[[0, 0], [4, 0], [4, 3], [0, 3]])
    features_xy = rotate(np.array(corners.xy) - [1.0, 1.0], -0.2)
    features_xy[3] += [0.0, 0.5]
    features = Landmarks(ids=[11, 12, 13, 14], xy=features_xy)
    associations = Associations(gt_ids=[1, 2, 3, 4], rec_ids=[11, 12, 13, 14])
    fit = fit_corners(features, corners, associations)
    assert fit.residuals.shape == (4,)
    assert int(np.argmax(fit.residuals)) == 3
    unknown = Associations(
        gt_ids=[1, 2, 9], rec_ids=[11, 12, 13], origin=Origin("assoc.txt", lambda row: row + 3)
    )
    with pytest.raises(MeasureError) as error:
        fit_corners(features, corners, unknown)
    assert str(error.value) == "assoc.txt:5: gt_id 9 is not in <memory>"


def test_rt_parse():
    assert RT.parse("1,2,0.5") == RT(1.0, 2.0, 0.5, 1.0)
    assert RT.parse("1, 2, 0.5, 3") == RT(1.0, 2.0, 0.5, 3.0)
    for bad in ("1,2", "a,b,c", "1,2,nan", "1,2,3,0"):
        with pytest.raises(ValueError):
            RT.parse(bad)
