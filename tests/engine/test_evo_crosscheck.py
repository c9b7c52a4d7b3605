"""The engine against evo 1.38 (the reference tool researchers compare with), on synthetic data.

evo works in SE(3): planar poses go in with z = 0 and a yaw quaternion. Where both tools
compute the same quantity they must agree to 1e-9 (metres, radians, unitless scale); where
they differ by design the difference is pinned here, so that a change on either side shows.
"""

import numpy as np
import pytest
from evo.core import lie_algebra as lie
from evo.core import metrics, sync
from evo.core.sync_method import SyncMethod
from evo.core.trajectory import PoseTrajectory3D
from evo.core.units import Unit
from evo.tools import file_interface

from scoring.engine.align import RT, ScaleMode
from scoring.engine.ate import ate
from scoring.engine.data import Trajectory
from scoring.engine.rpe import relations_from_ground_truth, rpe
from scoring.engine.se2 import wrap
from scoring.engine.synthetic import (
    EstimateKind,
    ground_truth_path,
    simulated_estimate,
    write_tum,
)

TOLERANCE = 1e-9

KINDS = list(EstimateKind)


@pytest.fixture(scope="module")
def gt() -> Trajectory:
    """Two minutes of poseGT at 50 Hz: 6,001 poses, small enough for evo's per-pose loops."""
    return ground_truth_path(duration_s=120.0, seed=21)


def _estimate(gt: Trajectory, kind: EstimateKind, *, same_times: bool = True):
    return simulated_estimate(gt, kind=kind, seed=22, times=gt.t if same_times else None)


def _evo(trajectory: Trajectory) -> PoseTrajectory3D:
    zero = np.zeros(len(trajectory))
    half = trajectory.theta / 2.0
    return PoseTrajectory3D(
        positions_xyz=np.column_stack([trajectory.xy, zero]),
        orientations_quat_wxyz=np.column_stack([np.cos(half), zero, zero, np.sin(half)]),
        timestamps=trajectory.t,
    )


def _rz(theta: float) -> np.ndarray:
    c, s = np.cos(theta), np.sin(theta)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _apply_rt(trajectory: PoseTrajectory3D, rt: RT) -> None:
    """evo's own way to apply a similarity, in place: scale, then rotate and translate."""
    trajectory.scale(rt.scale)
    trajectory.transform(lie.se3(_rz(rt.theta), np.array([rt.x, rt.y, 0.0])))


def _synced(gt: Trajectory, estimate: Trajectory, **options):
    ref, est = sync.associate_trajectories(_evo(gt), _evo(estimate), **options)
    return ref, est


def _ape(ref: PoseTrajectory3D, est: PoseTrajectory3D, relation: metrics.PoseRelation):
    ape = metrics.APE(relation)
    ape.process_data((ref, est))
    return ape


def _rpe(ref: PoseTrajectory3D, est: PoseTrajectory3D, relation: metrics.PoseRelation):
    # Consecutive pairs: delta of one frame (all_pairs gives the same pairs for delta 1).
    rpe_metric = metrics.RPE(relation, delta=1, delta_unit=Unit.frames, all_pairs=True)
    rpe_metric.process_data((ref, est))
    return rpe_metric


def _theta_of(rotation: np.ndarray) -> float:
    return float(np.arctan2(rotation[1, 0], rotation[0, 0]))


# --------------------------------------------------------------------------------------------
# (a) ATE with a given RT = evo APE after applying the same RT


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("which_rt", ["true", "arbitrary"])
def test_ate_with_a_given_rt_equals_evo_ape(gt, kind, which_rt):
    simulated = _estimate(gt, kind)
    rt = simulated.rt if which_rt == "true" else RT(12.5, -3.25, 2.6, simulated.rt.scale)
    ours = ate(simulated.trajectory, gt, rt=rt)

    ref, est = _synced(gt, simulated.trajectory, max_diff=1e-6)
    assert ref.num_poses == est.num_poses == len(gt) == len(ours.t)
    _apply_rt(est, rt)
    translation = _ape(ref, est, metrics.PoseRelation.translation_part)
    np.testing.assert_allclose(ours.errors, translation.error, rtol=0, atol=TOLERANCE)
    rotation = _ape(ref, est, metrics.PoseRelation.rotation_angle_rad)
    np.testing.assert_allclose(ours.rotation_errors, rotation.error, rtol=0, atol=TOLERANCE)

    evo_stats = translation.get_all_statistics()
    for name in ("rmse", "mean", "median", "max"):
        assert getattr(ours.translation, name) == pytest.approx(evo_stats[name], abs=TOLERANCE)
    # evo's std divides by n, the D4.1 std (as the RAWSEEDS toolkit's) by n - 1.
    n = ours.translation.n
    assert ours.translation.std == pytest.approx(
        evo_stats["std"] * np.sqrt(n / (n - 1)), abs=TOLERANCE
    )


# --------------------------------------------------------------------------------------------
# (b) ATE with the trajectory fit = evo's Umeyama alignment (-a, and -as for monocular)


@pytest.mark.parametrize("kind", KINDS)
def test_fitted_rt_and_ate_equal_evo_umeyama_alignment(gt, kind):
    simulated = _estimate(gt, kind)
    unknown = kind is EstimateKind.MONOCULAR_SLAM
    ours = ate(simulated.trajectory, gt, scale=ScaleMode.UNKNOWN if unknown else ScaleMode.KNOWN)

    ref, est = _synced(gt, simulated.trajectory, max_diff=1e-6)
    rotation, translation, scale = est.align(ref, correct_scale=unknown)
    # On z = 0 data the fit stays in the plane: a rotation about z, no height.
    assert rotation[2, 2] == pytest.approx(1.0, abs=TOLERANCE)
    assert translation[2] == pytest.approx(0.0, abs=TOLERANCE)
    assert ours.rt.x == pytest.approx(translation[0], abs=TOLERANCE)
    assert ours.rt.y == pytest.approx(translation[1], abs=TOLERANCE)
    assert wrap(ours.rt.theta - _theta_of(rotation)) == pytest.approx(0.0, abs=TOLERANCE)
    assert ours.rt.scale == pytest.approx(scale, abs=TOLERANCE)
    if not unknown:
        assert scale == 1.0

    errors = _ape(ref, est, metrics.PoseRelation.translation_part).error
    np.testing.assert_allclose(ours.errors, errors, rtol=0, atol=TOLERANCE)
    rotation_errors = _ape(ref, est, metrics.PoseRelation.rotation_angle_rad).error
    np.testing.assert_allclose(ours.rotation_errors, rotation_errors, rtol=0, atol=TOLERANCE)


# --------------------------------------------------------------------------------------------
# (c) RPE over consecutive poseGT pairs = evo RPE, delta 1 frame


@pytest.mark.parametrize("kind", KINDS)
def test_rpe_over_consecutive_pairs_equals_evo_rpe(gt, kind):
    simulated = _estimate(gt, kind)
    # A monocular BS is scored at the fitted scale; give both tools the true one.
    scale = simulated.rt.scale
    ours = rpe(simulated.trajectory, relations_from_ground_truth(gt), scale=scale)
    assert ours.relations_used == len(gt) - 1

    ref, est = _synced(gt, simulated.trajectory, max_diff=1e-6)
    est.scale(scale)
    translation = _rpe(ref, est, metrics.PoseRelation.translation_part)
    rotation = _rpe(ref, est, metrics.PoseRelation.rotation_angle_rad)
    assert len(translation.error) == len(ours.translation_errors)
    np.testing.assert_allclose(ours.translation_errors, translation.error, rtol=0, atol=TOLERANCE)
    np.testing.assert_allclose(ours.rotation_errors, rotation.error, rtol=0, atol=TOLERANCE)
    assert ours.translation.rmse == pytest.approx(
        translation.get_statistic(metrics.StatisticsType.rmse), abs=TOLERANCE
    )
    # The errors are not trivially zero: the comparison has something to compare.
    assert ours.translation.mean > 1e-5 and ours.rotation.mean > 1e-6


# --------------------------------------------------------------------------------------------
# (d) Interleaved timestamps: evo resamples the estimate at the GT timestamps as we do


@pytest.mark.parametrize("kind", KINDS)
def test_ate_at_interleaved_timestamps_equals_evo_with_interpolation(gt, kind):
    simulated = _estimate(gt, kind, same_times=False)
    ours = ate(simulated.trajectory, gt, rt=simulated.rt)

    ref, est = _synced(
        gt, simulated.trajectory, max_diff=0.01, sync_method=SyncMethod.interpolation
    )
    _apply_rt(est, simulated.rt)
    errors = _ape(ref, est, metrics.PoseRelation.translation_part).error
    # evo also keeps GT instants up to max_diff outside the estimate, clamped to its end
    # poses; the engine never extrapolates and leaves them out. Elsewhere: the same numbers.
    common = np.isin(ref.timestamps, ours.t)
    np.testing.assert_array_equal(ref.timestamps[common], ours.t)
    assert np.count_nonzero(~common) <= 2
    outside = ref.timestamps[~common]
    assert np.all((outside < simulated.trajectory.t[0]) | (outside > simulated.trajectory.t[-1]))
    np.testing.assert_allclose(ours.errors, errors[common], rtol=0, atol=TOLERANCE)


# --------------------------------------------------------------------------------------------
# (e) A difference by design: evo's 3D fit of planar data may mirror, the engine's never does


def test_a_mirrored_estimate_is_flagged_here_and_silently_mirrored_by_evo(gt):
    simulated = _estimate(gt, EstimateKind.LASER_SLAM)
    bs = simulated.trajectory
    mirrored = Trajectory(t=bs.t, xy=bs.xy * np.array([1.0, -1.0]), theta=wrap(-bs.theta))

    ours = ate(mirrored, gt)
    assert ours.fit.mirrored_better
    assert ours.translation.rmse > 10 * ate(bs, gt).translation.rmse

    ref, est = _synced(gt, mirrored, max_diff=1e-6)
    rotation, _, _ = est.align(ref)
    # A half turn about an axis in the floor: on z = 0 data, a reflection of the plane.
    assert rotation[2, 2] == pytest.approx(-1.0, abs=TOLERANCE)
    assert np.linalg.det(rotation[:2, :2]) == pytest.approx(-1.0, abs=TOLERANCE)
    evo_rmse = _ape(ref, est, metrics.PoseRelation.translation_part).get_statistic(
        metrics.StatisticsType.rmse
    )
    assert evo_rmse == pytest.approx(ate(bs, gt).translation.rmse, rel=1e-6)


# --------------------------------------------------------------------------------------------
# The TUM files the generator writes are the ones evo reads


def test_evo_reads_the_generated_tum_files(gt, tmp_path):
    file = write_tum(tmp_path / "gt.tum", gt)
    loaded = file_interface.read_tum_trajectory_file(str(file))
    np.testing.assert_array_equal(loaded.timestamps, gt.t)
    np.testing.assert_allclose(loaded.positions_xyz[:, :2], gt.xy, rtol=0, atol=5e-7)
    yaw = loaded.get_orientations_euler("sxyz")[:, 2]
    assert np.abs(wrap(yaw - gt.theta)).max() < 1e-8
