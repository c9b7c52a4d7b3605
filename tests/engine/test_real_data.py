"""The real RAWSEEDS files parse and score (../shared/data/rawseeds, never copied here)."""

import numpy as np
import pytest

from scoring.engine import readers
from scoring.engine.align import RT, ScaleMode
from scoring.engine.ate import ate
from scoring.engine.rpe import rpe

BICOCCA = "Bicocca_2009-02-25b"
BOVISA = "Bovisa_2008-10-04"


@pytest.fixture(scope="module")
def graphslam(rawseeds):
    return readers.read_estimate(rawseeds / BICOCCA / "GraphSLAM Laser.csv")


@pytest.fixture(scope="module")
def extended(rawseeds):
    return readers.read_ground_truth(rawseeds / BICOCCA / f"{BICOCCA}-GT-extended.csv")


@pytest.fixture(scope="module")
def monocular(rawseeds):
    return readers.read_estimate(rawseeds / BOVISA / "EKF Monocular.csv")


@pytest.fixture(scope="module")
def gps(rawseeds):
    return readers.read_ground_truth(rawseeds / BOVISA / f"{BOVISA}-GPS.csv")


def _independent_errors(est, gt, rt: RT) -> tuple[np.ndarray, np.ndarray]:
    """ATE errors by np.interp per coordinate: a second implementation to check against."""
    t = np.asarray(gt.t)
    inside = (t >= est.t[0]) & (t <= est.t[-1])
    x = np.interp(t[inside], est.t, est.xy[:, 0])
    y = np.interp(t[inside], est.t, est.xy[:, 1])
    c, s = np.cos(rt.theta), np.sin(rt.theta)
    gx = rt.scale * (c * x - s * y) + rt.x
    gy = rt.scale * (s * x + c * y) + rt.y
    return t[inside], np.hypot(gx - gt.xy[inside, 0], gy - gt.xy[inside, 1])


def test_graphslam_laser_against_the_extended_gt(graphslam, extended):
    result = ate(graphslam, extended)
    t, errors = _independent_errors(graphslam, extended, result.rt)
    np.testing.assert_array_equal(result.t, t)
    np.testing.assert_allclose(result.errors, errors, atol=1e-9)
    assert not result.fit.mirrored_better
    assert result.translation.rmse == pytest.approx(result.fit.rmse)
    # Least squares: any other RT leaves a larger RMSE.
    for nudge in (RT(0.05, 0, 0), RT(0, -0.05, 0), RT(0, 0, 0.01)):
        moved = RT(result.rt.x + nudge.x, result.rt.y + nudge.y, result.rt.theta + nudge.theta)
        assert ate(graphslam, extended, rt=moved).translation.rmse > result.translation.rmse
    # A laser SLAM on the path it mapped: decimetres, not metres.
    assert result.translation.mean < 1.0
    assert result.rotation.mean < 0.1


def test_graphslam_laser_against_the_independent_gt_covers_the_gt_area(rawseeds, graphslam):
    gt = readers.read_ground_truth(rawseeds / BICOCCA / f"{BICOCCA}-GROUNDTRUTH.csv")
    assert gt.kind == "groundtruth"
    result = ate(graphslam, gt)
    inside = (gt.t >= graphslam.t[0]) & (gt.t <= graphslam.t[-1])
    assert result.coverage["scored"] == int(inside.sum())
    assert result.gt_std_mean["x"] == pytest.approx(float(gt.xy_std[inside, 0].mean()))
    _, errors = _independent_errors(graphslam, gt, result.rt)
    np.testing.assert_allclose(result.errors, errors, atol=1e-9)


def test_graphslam_laser_against_the_relations(rawseeds, graphslam):
    relations = readers.read_relations(rawseeds / BICOCCA / f"{BICOCCA}.relations")
    result = rpe(graphslam, relations)
    t1, t2 = np.asarray(relations.t1), np.asarray(relations.t2)
    span = (graphslam.t[0], graphslam.t[-1])
    covered = (t1 >= span[0]) & (t1 <= span[1]) & (t2 >= span[0]) & (t2 <= span[1])
    assert result.relations_used == int(covered.sum())
    assert result.relations_total == len(relations)
    assert np.isfinite(result.translation_errors).all()
    assert result.rotation_errors.max() <= np.pi
    assert result.translation_mean_sq == pytest.approx(np.mean(result.translation_errors**2))


def test_ekf_monocular_against_gps_with_unknown_scale(monocular, gps):
    scaled = ate(monocular, gps, scale=ScaleMode.UNKNOWN)
    rigid = ate(monocular, gps)
    assert scaled.rt.scale > 0 and scaled.rt.scale != 1.0
    # The similarity fit has one more degree of freedom: never a worse RMSE.
    assert scaled.translation.rmse <= rigid.translation.rmse + 1e-12
    assert scaled.rotation is None  # GPS gives positions only
    assert 0 < scaled.gt_std_mean["x"] < readers.GPS_MAX_STD_M
    assert 0 < scaled.gt_std_mean["y"] < readers.GPS_MAX_STD_M
    _, errors = _independent_errors(monocular, gps, scaled.rt)
    np.testing.assert_allclose(scaled.errors, errors, atol=1e-9)


def test_ekf_monocular_against_the_bovisa_relations_with_its_fitted_scale(rawseeds, monocular, gps):
    relations = readers.read_relations(rawseeds / BOVISA / f"{BOVISA}.relations")
    scale = ate(monocular, gps, scale=ScaleMode.UNKNOWN).rt.scale
    result = rpe(monocular, relations, scale=scale)
    assert result.scale == scale
    assert 0 < result.relations_used <= len(relations)
