"""Time spans (scoring.engine.timespan) and a REC log in the dataset's Unix time.

The checks before submit must refuse exactly what the worker cannot score: their minimum is
the engine's own (ate_min_ground_truth_poses), and each refusal below is paired with the
engine's ATE failing on the same files.
"""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from scoring.engine import readers
from scoring.engine.align import MIN_FIT_PAIRS, RTSource
from scoring.engine.ate import ate, ate_min_ground_truth_poses
from scoring.engine.data import Origin, Trajectory
from scoring.engine.errors import FormatError, MeasureError
from scoring.engine.rec import rec
from scoring.engine.timespan import (
    PoseCover,
    Span,
    covered_segments,
    estimate_time_problems,
    timestamps_inside_at_most,
)

REPO = Path(__file__).resolve().parents[2]
BICOCCA = "Bicocca_2009-02-25b"


def _trajectory(t, name="trajectory.csv") -> Trajectory:
    t = np.asarray(t, dtype=np.float64)
    xy = np.column_stack([t * 0.1, t * 0.0])
    return Trajectory(t=t, xy=xy, theta=t * 0.0, origin=Origin(name))


def _cover(t, label="GT-extended") -> PoseCover:
    t = np.asarray(t, dtype=np.float64)
    return PoseCover("extended", label, Span.of(t), tuple(covered_segments(t)))


# --------------------------------------------------------------------------------------------
# Spans and covered segments


def test_covered_segments_split_where_a_step_is_longer_than_a_second():
    t = np.array([10.0, 10.5, 11.0, 13.0, 13.5, 20.0])
    assert covered_segments(t) == [(10.0, 11.0, 3), (13.0, 13.5, 2), (20.0, 20.0, 1)]
    # A step of exactly one second is still covered (the interpolation's own GAP_S rule).
    assert covered_segments(np.array([0.0, 1.0, 2.0])) == [(0.0, 2.0, 3)]


def test_timestamps_inside_is_exact_for_whole_segments_and_counts_a_cut_one_whole():
    segments = [(10.0, 11.0, 3), (13.0, 13.5, 2), (20.0, 20.0, 1)]
    assert timestamps_inside_at_most(segments, Span(0.0, 9.99)) == 0
    assert timestamps_inside_at_most(segments, Span(12.0, 19.0)) == 2
    assert timestamps_inside_at_most(segments, Span(19.5, 30.0)) == 1
    assert timestamps_inside_at_most(segments, Span(10.7, 13.1)) == 5  # both cut: an upper bound
    assert timestamps_inside_at_most(segments, Span(11.0, 12.0)) == 1  # touches one instant
    assert timestamps_inside_at_most([], Span(0.0, 1e10)) == 0


def test_span_text_overlap_and_union():
    a, b = Span(0.0, 1755.22462), Span(1235603336.014442, 1235605091.239062)
    assert str(a) == "0.000000 … 1755.224620"
    assert not a.overlaps(b) and b.overlaps(Span(1235605091.239062, 1235605100.0))
    assert Span.union([b, Span(1235604664.443286, 1235605067.488693)]) == b
    assert Span.union([]) is None


def test_the_minimum_is_the_rt_fit_s_for_a_fit_and_one_pose_otherwise():
    assert ate_min_ground_truth_poses(RTSource.FIT_TRAJECTORY) == MIN_FIT_PAIRS == 2
    assert ate_min_ground_truth_poses(RTSource.VALUE) == 1
    assert ate_min_ground_truth_poses(RTSource.FIT_CORNERS) == 1


# --------------------------------------------------------------------------------------------
# The checks agree with the worker's ATE


def test_a_trajectory_counting_from_zero_is_refused_naming_both_spans():
    gt = np.arange(1000.0, 1100.0, 0.5)
    estimate = _trajectory(np.arange(0.0, 100.0, 0.5))
    problems = estimate_time_problems(
        estimate=Span.of(estimate.t),
        dataset="Demo_1",
        dataset_span=Span(1000.0, 1099.5),
        headline=_cover(gt),
        minimum=2,
    )
    assert problems == [
        "its timestamps span 0.000000 … 99.500000 s, but the dataset Demo_1 spans "
        "1000.000000 … 1099.500000 s: timestamps are expected in the dataset's Unix seconds, "
        "1000.000000 … 1099.500000"
    ]
    with pytest.raises(MeasureError, match="fewer than 2 ground-truth timestamps"):
        ate(estimate, _trajectory(gt, "gt.csv"))


def test_an_estimate_between_two_poseGT_segments_is_refused_as_the_worker_refuses_it():
    # The poseGT covers 0-10 s and 50-60 s (GROUNDTRUTH has such holes); the estimate lies in
    # the hole but inside the dataset's span: one poseGT pose (t = 10) is inside it.
    gt = np.concatenate([np.arange(0.0, 10.01, 0.5), np.arange(50.0, 60.01, 0.5)])
    estimate = _trajectory(np.arange(10.0, 40.0, 0.5))
    cover = _cover(gt, "GROUNDTRUTH")
    args = {"dataset": "D", "dataset_span": Span(0.0, 60.0), "headline": cover}
    (problem,) = estimate_time_problems(estimate=Span.of(estimate.t), minimum=2, **args)
    assert problem == (
        "fewer than 2 ground-truth timestamps of the poseGT (GROUNDTRUTH, 0.000000 … "
        "60.000000 s) fall inside its time span 10.000000 … 39.500000 s: ATE could not be "
        "computed"
    )
    with pytest.raises(MeasureError, match="fewer than 2 ground-truth timestamps"):
        ate(estimate, _trajectory(gt, "gt.csv"))
    # With a given RT one pose is enough, for the check and for the engine alike.
    assert estimate_time_problems(estimate=Span.of(estimate.t), minimum=1, **args) == []
    from scoring.engine.align import RT

    assert len(ate(estimate, _trajectory(gt, "gt.csv"), rt=RT(0.0, 0.0, 0.0)).t) == 1


def test_no_span_known_checks_nothing_here():
    assert (
        estimate_time_problems(
            estimate=Span(0.0, 1.0), dataset="D", dataset_span=None, headline=None, minimum=2
        )
        == []
    )


def test_the_real_graphslam_trajectory_passes_and_its_copy_from_zero_is_refused(rawseeds):
    folder = rawseeds / BICOCCA
    extended = readers.read_ground_truth(folder / f"{BICOCCA}-GT-extended.csv")
    groundtruth = readers.read_ground_truth(folder / f"{BICOCCA}-GROUNDTRUTH.csv")
    estimate = readers.read_estimate(folder / "GraphSLAM Laser.csv")
    dataset_span = Span.union([Span.of(extended.t), Span.of(groundtruth.t)])
    assert dataset_span == Span(1235603336.014442, 1235605091.239062)
    headline = PoseCover(
        "groundtruth", "GROUNDTRUTH", Span.of(groundtruth.t), tuple(covered_segments(groundtruth.t))
    )
    # GROUNDTRUTH covers part of the path, with one hole of 280 s.
    assert len(headline.segments) == 2 and sum(n for *_, n in headline.segments) == 5829
    args = {"dataset": BICOCCA, "dataset_span": dataset_span, "headline": headline, "minimum": 2}
    assert estimate_time_problems(estimate=Span.of(estimate.t), **args) == []
    relative = Span.of(estimate.t - estimate.t[0])
    (problem,) = estimate_time_problems(estimate=relative, **args)
    assert problem == (
        "its timestamps span 0.000000 … 1755.224620 s, but the dataset Bicocca_2009-02-25b spans "
        "1235603336.014442 … 1235605091.239062 s: timestamps are expected in the dataset's "
        "Unix seconds, 1235603336.014442 … 1235605091.239062"
    )


# --------------------------------------------------------------------------------------------
# REC in the dataset's Unix time

T0, T1 = 1235603336.014442, 1235605091.239062
# Running time 0.5·t over 4 lines once a second from t0 + 1: known answers below.
UNIX_REC = b"".join(f"{T0 + k:.6f} {0.5 * k:.6f}\n".encode() for k in range(1, 5))


def test_a_rec_in_the_dataset_s_unix_time_is_converted_to_seconds_from_its_start():
    log = readers.read_rec(UNIX_REC, name="rec.txt", dataset_start=T0, dataset_end=T1)
    np.testing.assert_allclose(log.t, [1.0, 2.0, 3.0, 4.0], atol=1e-6)
    assert log.dataset_start == T0
    result = rec(log)
    assert result.total_s == 2.0
    assert result.realtime_factor == pytest.approx(0.5, abs=1e-6)
    assert result.growth_exponent == pytest.approx(1.0, abs=1e-6)
    assert result.summary()["dataset_start"] == T0
    # A log counting from the start is read as it was, and says nothing of a conversion.
    relative = readers.read_rec(b"1 0.5\n2 1.0\n", name="rec.txt", dataset_start=T0)
    assert relative.dataset_start is None and "dataset_start" not in rec(relative).summary()


def test_a_rec_in_neither_time_is_refused_naming_both_spans():
    other_day = b"1223134360.000000 0.5\n1223134361.000000 0.7\n"
    with pytest.raises(FormatError) as refused:
        readers.read_rec(other_day, name="rec.txt", dataset_start=T0, dataset_end=T1)
    assert str(refused.value) == (
        "rec.txt:1: timestamps span 1223134360.000000 … 1223134361.000000 s: neither seconds "
        "from the dataset's start (0 … 1755.224620, D4.1) nor the dataset's Unix time "
        "(1235603336.014442 … 1235605091.239062)"
    )
    # Running past the dataset's end by more than a line's second is refused too.
    late = f"{T0 + 1:.6f} 0.5\n{T1 + 5:.6f} 0.7\n".encode()
    with pytest.raises(FormatError, match="neither seconds from the dataset's start"):
        readers.read_rec(late, name="rec.txt", dataset_start=T0, dataset_end=T1)


def test_python_m_scoring_rec_converts_with_dataset_start(tmp_path):
    path = tmp_path / "rec.txt"
    path.write_bytes(UNIX_REC)

    def run(*extra: str) -> subprocess.CompletedProcess:
        command = [sys.executable, "-m", "scoring", "rec", "--rec", str(path), *extra]
        return subprocess.run(command, cwd=REPO, capture_output=True, text=True, timeout=60)

    refused = run()
    assert refused.returncode == 2 and "not Unix time" in refused.stderr
    done = run("--dataset-start", repr(T0))
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["dataset_start"] == T0 and summary["total_s"] == 2.0
    assert summary["realtime_factor"] == pytest.approx(0.5, abs=1e-6)
    early = run("--dataset-start", repr(T0 + 10))
    assert early.returncode == 2 and "neither seconds from the dataset's start" in early.stderr
