import math

import numpy as np
import pytest

from scoring.engine import readers
from scoring.engine.align import RT, ScaleMode, fit_corners
from scoring.engine.ate import ate
from scoring.engine.me import me
from scoring.engine.rec import rec
from scoring.engine.rpe import relations_from_ground_truth, rpe
from scoring.engine.se2 import wrap
from scoring.engine.synthetic import (
    DEFAULT_PLAN,
    DEFAULT_START_TIME,
    FEATURE_ID_BASE,
    MAX_SPEED_MS,
    MIN_SPEED_MS,
    EstimateKind,
    FloorPlan,
    NoiseModel,
    cut_gaps,
    features_for,
    floor_plan_corners,
    generate_dataset,
    ground_truth_path,
    rec_log,
    simulated_estimate,
    write_associations,
    write_groundtruth_csv,
    write_landmarks,
    write_rec,
    write_relations,
    write_trajectory,
    write_tum,
)

# Writers keep 6 decimals, as the RAWSEEDS files do: values come back within half of that.
SIX_DECIMALS = 5e-7 + 1e-12


@pytest.fixture(scope="module")
def path():
    """Five minutes of gapless poseGT through the default plan."""
    return ground_truth_path(duration_s=300.0, seed=3)


def _pairwise_min(xy: np.ndarray) -> float:
    a, b = np.triu_indices(len(xy), k=1)
    return float(np.hypot(*(xy[a] - xy[b]).T).min())


# --------------------------------------------------------------------------------------------
# Floor plan


def test_default_plan_corners_are_the_rooms_and_halls_of_one_corridor():
    corners = floor_plan_corners()
    assert len(corners) == DEFAULT_PLAN.corner_count == 12 * 8 + 4
    np.testing.assert_array_equal(corners.ids, np.arange(1, 101).astype(str))
    # Corridor 0's first south room: inner corners half a wall off the partition at x = 0,
    # its corridor wall (0.2 m thick) at y in [-0.2, 0].
    np.testing.assert_allclose(corners.xy[:4], [[0.1, -0.2], [4.9, -0.2], [4.9, -6.2], [0.1, -6.2]])
    # Its door jambs, 1 m apart around x = 2.5, on both faces of that wall.
    np.testing.assert_allclose(corners.xy[4:8], [[2.0, 0.0], [3.0, 0.0], [2.0, -0.2], [3.0, -0.2]])
    # Every corner is distinct (ME divides by corner distances), the closest a wall apart.
    assert _pairwise_min(corners.xy) == pytest.approx(DEFAULT_PLAN.wall)


@pytest.mark.parametrize("wanted", [1, 100, 101, 500, 2224])
def test_sized_for_gives_at_least_the_corners_asked_for(wanted):
    plan = FloorPlan.sized_for(wanted)
    corners = floor_plan_corners(plan)
    assert len(corners) == plan.corner_count >= max(wanted, DEFAULT_PLAN.corner_count)
    assert len(np.unique(corners.xy, axis=0)) == len(corners)
    assert plan.length <= 2.0 * plan.corridors * plan.pitch + plan.room_width


def test_a_floor_plan_refuses_a_door_wider_than_its_room():
    with pytest.raises(ValueError, match="door"):
        FloorPlan(door_width=5.0)


# --------------------------------------------------------------------------------------------
# poseGT


def test_the_path_is_sampled_like_a_posegt(path):
    t = path.t
    assert t[0] == DEFAULT_START_TIME
    assert np.all(np.diff(t) > 0)
    assert np.median(np.diff(t)) == pytest.approx(0.02, abs=2e-4)
    assert len(path) == 300 * 50
    # Whole microseconds, so that the 6-decimal files keep them bit for bit.
    np.testing.assert_array_equal(np.round(t * 1e6) / 1e6, t)


def test_the_path_is_smooth_at_walking_speed_and_heads_where_it_goes(path):
    step = np.diff(path.xy, axis=0)
    dt = np.diff(path.t)
    speed = np.hypot(*step.T) / dt
    assert speed.min() >= MIN_SPEED_MS - 1e-3 and speed.max() <= MAX_SPEED_MS + 1e-3
    assert 0.5 < np.median(speed) < 1.0
    # On a smooth curve the chord between two samples points along the mean of their headings.
    chord = np.arctan2(step[:, 1], step[:, 0])
    mean_heading = path.theta[:-1] + wrap(path.theta[1:] - path.theta[:-1]) / 2.0
    assert np.abs(wrap(chord - mean_heading)).max() < 1e-3
    yaw_rate = np.abs(wrap(np.diff(path.theta))) / dt
    assert yaw_rate.max() < 1.0  # rad/s: no turning on the spot


def test_the_path_stays_inside_the_building(path):
    corners = floor_plan_corners()
    low, high = corners.xy.min(axis=0), corners.xy.max(axis=0)
    # The corridor floor is y in [0, 2.4], the halls beyond the rooms at both ends.
    assert np.all(path.xy[:, 1] > 0.0) and np.all(path.xy[:, 1] < DEFAULT_PLAN.corridor_width)
    assert np.all(path.xy[:, 0] > low[0]) and np.all(path.xy[:, 0] < high[0])


def test_the_path_is_deterministic_by_seed(path):
    again = ground_truth_path(duration_s=300.0, seed=3)
    np.testing.assert_array_equal(again.t, path.t)
    np.testing.assert_array_equal(again.xy, path.xy)
    np.testing.assert_array_equal(again.theta, path.theta)
    other = ground_truth_path(duration_s=300.0, seed=4)
    assert not np.array_equal(other.xy[:100], path.xy[:100])


def test_drawn_gaps_are_missing_stretches_of_the_same_path(path):
    gapped = ground_truth_path(duration_s=300.0, seed=3, gaps=2)
    assert np.count_nonzero(np.diff(gapped.t) > 1.0) == 2
    assert len(gapped) < len(path)
    kept = np.searchsorted(path.t, gapped.t)
    np.testing.assert_array_equal(path.t[kept], gapped.t)
    np.testing.assert_array_equal(path.xy[kept], gapped.xy)
    assert gapped.t[0] == path.t[0] and gapped.t[-1] == path.t[-1]


def test_explicit_gaps_remove_exactly_their_stretches(path):
    gapped = cut_gaps(path, gaps=[(10.0, 5.0), (100.0, 30.0)])
    offset = gapped.t - path.t[0]
    assert not np.any((offset > 10.0) & (offset < 15.0))
    assert not np.any((offset > 100.0) & (offset < 130.0))
    outside = path.t - path.t[0]
    inside = ((outside > 10.0) & (outside < 15.0)) | ((outside > 100.0) & (outside < 130.0))
    assert len(gapped) == np.count_nonzero(~inside)
    assert len(path) == 300 * 50  # the input is unchanged


# --------------------------------------------------------------------------------------------
# Simulated BS trajectories


@pytest.mark.parametrize("kind", list(EstimateKind))
def test_an_estimate_starts_at_the_origin_of_its_own_frame_at_its_own_rate(path, kind):
    estimate = simulated_estimate(path, kind=kind, seed=5)
    trajectory = estimate.trajectory
    np.testing.assert_array_equal(trajectory.poses[0], [0.0, 0.0, 0.0])
    assert trajectory.t[0] > path.t[0] and trajectory.t[-1] <= path.t[-1]
    assert np.median(np.diff(trajectory.t)) == pytest.approx(1 / 75, abs=2e-4)
    # Interleaved with the poseGT's timestamps, never on them.
    assert not np.isin(trajectory.t, path.t).any()
    # The true RT is the first estimated instant's pose in the GT frame.
    first = path.t.searchsorted(trajectory.t[0])
    assert estimate.rt.x == pytest.approx(path.xy[first, 0], abs=0.02)
    assert estimate.rt.y == pytest.approx(path.xy[first, 1], abs=0.02)


def test_a_noiseless_estimate_at_the_gt_timestamps_is_the_gt_in_the_bs_frame(path):
    estimate = simulated_estimate(
        path, kind=EstimateKind.LASER_SLAM, seed=5, noise=NoiseModel(0.0, 0.0), times=path.t
    )
    result = ate(estimate.trajectory, path, rt=estimate.rt)
    assert result.translation.max < 1e-9
    assert result.rotation.max < 1e-12
    assert estimate.rt == RT(*path.poses[0])


def test_the_laser_slam_estimate_has_the_error_built_in(path):
    estimate = simulated_estimate(path, kind=EstimateKind.LASER_SLAM, seed=5)
    sigma = estimate.noise.position_m
    result = ate(estimate.trajectory, path, rt=estimate.rt)
    # Each of x and y is off by sigma (sample std), smooth and bounded at 3 sigma.
    assert result.translation.rmse == pytest.approx(math.sqrt(2.0) * sigma, rel=0.05)
    assert result.translation.max < 3.0 * math.sqrt(2.0) * sigma
    assert result.rotation.rmse == pytest.approx(estimate.noise.heading_rad, rel=0.05)
    fitted = ate(estimate.trajectory, path)
    assert fitted.rt.x == pytest.approx(estimate.rt.x, abs=0.05)
    assert fitted.rt.y == pytest.approx(estimate.rt.y, abs=0.05)
    assert wrap(fitted.rt.theta - estimate.rt.theta) == pytest.approx(0.0, abs=0.005)
    assert fitted.translation.rmse <= result.translation.rmse


def test_dead_reckoning_drifts(path):
    estimate = simulated_estimate(path, kind=EstimateKind.DEAD_RECKONING, seed=5)
    errors = ate(estimate.trajectory, path, rt=estimate.rt).errors
    # Exact at the start, then drifting without bound (not monotonically: driving back along a
    # corridor undoes part of a scale error).
    assert errors[:50].max() < 0.05
    assert errors.max() > 0.3
    laser = simulated_estimate(path, kind=EstimateKind.LASER_SLAM, seed=5)
    assert errors.mean() > 5.0 * ate(laser.trajectory, path, rt=laser.rt).errors.mean()
    # Odometry is locally good: consecutive relations are off by millimetres.
    relative = rpe(estimate.trajectory, relations_from_ground_truth(path))
    assert relative.translation.rmse < 0.005


def test_the_monocular_estimate_has_an_unknown_scale_the_fit_recovers(path):
    estimate = simulated_estimate(path, kind=EstimateKind.MONOCULAR_SLAM, seed=5, scale=0.25)
    assert estimate.rt.scale == 4.0
    known = ate(estimate.trajectory, path, rt=estimate.rt)
    assert known.translation.rmse == pytest.approx(math.sqrt(2.0) * 0.10, rel=0.05)
    fitted = ate(estimate.trajectory, path, scale=ScaleMode.UNKNOWN)
    assert fitted.rt.scale == pytest.approx(4.0, rel=0.01)
    drawn = simulated_estimate(path, kind=EstimateKind.MONOCULAR_SLAM, seed=5)
    assert 1 / 5.0 <= drawn.rt.scale <= 5.0 and drawn.rt.scale != 1.0


def test_estimates_are_deterministic_by_seed(path):
    a = simulated_estimate(path, kind=EstimateKind.MONOCULAR_SLAM, seed=9).trajectory
    b = simulated_estimate(path, kind=EstimateKind.MONOCULAR_SLAM, seed=9).trajectory
    c = simulated_estimate(path, kind=EstimateKind.MONOCULAR_SLAM, seed=10).trajectory
    np.testing.assert_array_equal(a.t, b.t)
    np.testing.assert_array_equal(a.poses, b.poses)
    assert not np.array_equal(a.t[:10], c.t[:10])


def test_an_estimate_refuses_a_ground_truth_with_gaps(path):
    with pytest.raises(ValueError, match="gapless"):
        simulated_estimate(cut_gaps(path, gaps=1), kind=EstimateKind.LASER_SLAM, seed=1)
    with pytest.raises(ValueError, match="monocular"):
        simulated_estimate(path, kind=EstimateKind.LASER_SLAM, seed=1, scale=2.0)


# --------------------------------------------------------------------------------------------
# BS maps


def test_noiseless_features_fit_back_to_the_rt_and_have_no_mapping_error():
    corners = floor_plan_corners()
    rt = RT(3.0, -7.5, 2.1)
    features, associations = features_for(corners, rt=rt, noise_m=0.0, seed=2)
    fit = fit_corners(features, corners, associations)
    assert fit.rt.x == pytest.approx(3.0, abs=1e-9)
    assert fit.rt.y == pytest.approx(-7.5, abs=1e-9)
    assert fit.rt.theta == pytest.approx(2.1, abs=1e-12)
    assert fit.rmse < 1e-9
    assert np.abs(me(features, corners, associations).normalized_values).max() < 1e-9


def test_features_have_their_own_ids_missing_and_extra_ones():
    corners = floor_plan_corners()
    features, associations = features_for(corners, rt=RT(), seed=2, missing=0.1, extra=0.05)
    assert len(associations) == 90  # every reconstructed corner, 10 of 100 missing
    assert len(features) == 90 + 5
    assert features.ids.astype(np.int64).min() >= FEATURE_ID_BASE
    assert len(np.unique(features.ids)) == len(features)
    assert set(associations.rec_ids) <= set(features.ids.tolist())
    assert set(associations.gt_ids) <= set(corners.ids.tolist())
    # The file order does not give the association away.
    assert not np.array_equal(np.sort(features.ids), features.ids)
    _, few = features_for(corners, rt=RT(), seed=2, n_associations=10)
    assert len(few) == 10
    with pytest.raises(ValueError, match="n_associations"):
        features_for(corners, rt=RT(), seed=2, n_associations=91)


def test_features_of_a_monocular_bs_carry_its_scale():
    corners = floor_plan_corners()
    features, associations = features_for(corners, rt=RT(1.0, 2.0, -0.4, 3.0), seed=2)
    fit = fit_corners(features, corners, associations, scale=ScaleMode.UNKNOWN)
    assert fit.rt.scale == pytest.approx(3.0, rel=0.01)
    scaled = me(features, corners, associations, scale=ScaleMode.UNKNOWN)
    assert abs(scaled.normalized.median) < 0.01


# --------------------------------------------------------------------------------------------
# REC


@pytest.mark.parametrize("exponent", [0.7, 1.0, 1.6])
def test_the_exact_rec_log_has_the_exponent_and_realtime_factor_asked_for(exponent):
    result = rec(rec_log(600.0, exponent=exponent, realtime_factor=0.3))
    assert result.growth_exponent == pytest.approx(exponent, abs=1e-9)
    assert result.realtime_factor == pytest.approx(0.3, abs=1e-12)
    assert result.points_fitted == 600


def test_a_jittered_rec_log_keeps_its_total_and_never_decreases():
    log = rec_log(600.0, exponent=1.2, realtime_factor=2.0, seed=1)
    np.testing.assert_array_equal(log.t, np.arange(1.0, 601.0))
    assert np.all(np.diff(log.running_time) >= 0)
    assert log.running_time[-1] == pytest.approx(1200.0)
    assert rec(log).growth_exponent == pytest.approx(1.2, abs=0.05)


# --------------------------------------------------------------------------------------------
# Writers: every file reads back with the readers, detected by content


def _detect_and_read(file, expected):
    assert readers.detect_format(file) is expected
    return readers.read(file)


def test_trajectory_round_trip(path, tmp_path):
    file = write_trajectory(tmp_path / "traj.csv", path)
    assert file.read_text().splitlines()[0].count(", ") == 3
    back = _detect_and_read(file, readers.Format.TRAJECTORY)
    np.testing.assert_array_equal(back.t, path.t)
    np.testing.assert_allclose(back.xy, path.xy, rtol=0, atol=SIX_DECIMALS)
    assert np.abs(wrap(back.theta - path.theta)).max() <= SIX_DECIMALS


def test_groundtruth_round_trip_with_its_covariance(path, tmp_path):
    gapped = cut_gaps(path, gaps=2, seed=1)
    file = write_groundtruth_csv(tmp_path / "gt.csv", gapped)
    assert len(file.read_text().splitlines()[0].split(",")) == 13
    back = _detect_and_read(file, readers.Format.GROUNDTRUTH)
    np.testing.assert_array_equal(back.t, gapped.t)
    np.testing.assert_allclose(back.xy, gapped.xy, rtol=0, atol=SIX_DECIMALS)
    np.testing.assert_allclose(back.xy_std, 0.003, rtol=1e-9)
    covariance = np.diag([1e-4, 4e-4, 9e-4]) + np.array([[0, 1e-5, 0], [1e-5, 0, 0], [0, 0, 0]])
    file = write_groundtruth_csv(tmp_path / "gt2.csv", gapped, covariance=covariance)
    values = np.loadtxt(file, delimiter=",")
    np.testing.assert_allclose(values[:, 4:], np.tile(covariance.ravel(), (len(gapped), 1)))
    np.testing.assert_allclose(readers.read_groundtruth(file).xy_std, [[0.01, 0.02]] * len(gapped))


def test_tum_round_trip(path, tmp_path):
    file = write_tum(tmp_path / "traj.tum", path)
    first = file.read_text().splitlines()[0].split(" ")
    assert len(first) == 8 and first[3] == "0.000000"
    back = _detect_and_read(file, readers.Format.TUM)
    np.testing.assert_array_equal(back.t, path.t)
    np.testing.assert_allclose(back.xy, path.xy, rtol=0, atol=SIX_DECIMALS)
    assert np.abs(wrap(back.theta - path.theta)).max() < 1e-8


def test_landmarks_and_associations_round_trip(tmp_path):
    corners = floor_plan_corners()
    features, associations = features_for(corners, rt=RT(1.0, 2.0, 0.3), seed=4)
    back = _detect_and_read(write_landmarks(tmp_path / "c.txt", corners), readers.Format.LANDMARKS)
    np.testing.assert_array_equal(back.ids, corners.ids)
    np.testing.assert_allclose(back.xy, corners.xy, rtol=0, atol=SIX_DECIMALS)
    back = readers.read_landmarks(write_landmarks(tmp_path / "f.txt", features))
    np.testing.assert_array_equal(back.ids, features.ids)
    file = write_associations(tmp_path / "a.txt", associations)
    back = _detect_and_read(file, readers.Format.ASSOCIATIONS)
    np.testing.assert_array_equal(back.gt_ids, associations.gt_ids)
    np.testing.assert_array_equal(back.rec_ids, associations.rec_ids)


def test_relations_round_trip(path, tmp_path):
    relations = relations_from_ground_truth(path)
    file = write_relations(tmp_path / "gt.relations", relations)
    assert len(file.read_text().splitlines()[0].split(" ")) == 8
    back = _detect_and_read(file, readers.Format.RELATIONS)
    np.testing.assert_array_equal(back.t1, relations.t1)
    np.testing.assert_array_equal(back.t2, relations.t2)
    np.testing.assert_allclose(back.delta, relations.delta, rtol=0, atol=SIX_DECIMALS)


def test_rec_round_trip(tmp_path):
    log = rec_log(100.0, exponent=1.3, realtime_factor=0.7, seed=3)
    back = _detect_and_read(write_rec(tmp_path / "rec.csv", log), readers.Format.REC)
    np.testing.assert_array_equal(back.t, log.t)
    np.testing.assert_allclose(back.running_time, log.running_time, rtol=0, atol=SIX_DECIMALS)


def test_a_position_only_trajectory_cannot_be_written_as_poses(path, tmp_path):
    from scoring.engine.data import Trajectory

    positions = Trajectory(t=path.t, xy=path.xy)
    with pytest.raises(ValueError, match="positions only"):
        write_trajectory(tmp_path / "x.csv", positions)


# --------------------------------------------------------------------------------------------
# A whole dataset


def test_generate_dataset_writes_files_the_engine_scores(tmp_path):
    files = generate_dataset(tmp_path / "set", duration_s=120.0, n_associations=150, seed=11)
    expected = {
        "gt_csv": readers.Format.TRAJECTORY,
        "gt_groundtruth_csv": readers.Format.GROUNDTRUTH,
        "gt_tum": readers.Format.TUM,
        "estimate_csv": readers.Format.TRAJECTORY,
        "estimate_tum": readers.Format.TUM,
        "corners": readers.Format.LANDMARKS,
        "features": readers.Format.LANDMARKS,
        "associations": readers.Format.ASSOCIATIONS,
        "rec": readers.Format.REC,
        "relations": readers.Format.RELATIONS,
    }
    paths = files.paths()
    assert set(paths) == set(expected)
    for name, fmt in expected.items():
        assert paths[name].parent == tmp_path / "set"
        assert readers.detect_format(paths[name]) is fmt, name

    gt = readers.read_ground_truth(files.gt_csv)
    assert len(gt) == 120 * 50
    estimate = readers.read_estimate(files.estimate_csv)
    result = ate(estimate, gt, rt=files.rt)
    assert result.translation.rmse == pytest.approx(math.sqrt(2.0) * 0.03, rel=0.15)
    tum_gt = readers.read_ground_truth(files.gt_tum)
    from_tum = ate(readers.read_estimate(files.estimate_tum), tum_gt)
    assert from_tum.translation.rmse == pytest.approx(ate(estimate, gt).translation.rmse, rel=1e-4)
    relations = readers.read_relations(files.relations)
    assert len(relations) == len(gt) - 1
    corners = readers.read_landmarks(files.corners)
    features = readers.read_landmarks(files.features)
    associations = readers.read_associations(files.associations)
    assert len(associations) == 150
    assert abs(me(features, corners, associations).normalized.median) < 0.01
    assert rec(readers.read_rec(files.rec)).growth_exponent == pytest.approx(1.05, abs=0.05)
