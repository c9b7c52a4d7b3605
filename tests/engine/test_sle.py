import numpy as np
import pytest

from scoring.engine.align import RT
from scoring.engine.data import Trajectory
from scoring.engine.errors import MeasureError
from scoring.engine.se2 import rotate
from scoring.engine.sle import LocalizationRun, sle


def _gt() -> Trajectory:
    t = np.arange(0.0, 20.0)
    return Trajectory(t=t, xy=np.column_stack([t, np.ones(20)]), theta=np.zeros(20), kind="x")


def _run(gt: Trajectory, rt: RT, start: float, offset: float, name: str) -> Trajectory:
    keep = np.array(gt.t) >= start - 0.5
    xy_map = rotate(np.array(gt.xy)[keep] - [rt.x, rt.y], -rt.theta) + [offset, 0.0]
    # An offset in the map frame is an offset rotated by RT in the GT frame: same length.
    return Trajectory(
        t=np.array(gt.t)[keep] + 0.0,
        xy=xy_map,
        theta=np.full(keep.sum(), -rt.theta),
        origin=type(gt.origin)(name),
    )


def test_runs_are_scored_from_their_kidnap_on_and_pooled():
    gt, rt = _gt(), RT(3.0, -2.0, 0.5)
    runs = [
        LocalizationRun(kidnap=5.0, trajectory=_run(gt, rt, 5.0, 0.1, "r1.csv"), ground_truth=gt),
        LocalizationRun(kidnap=12.0, trajectory=_run(gt, rt, 12.0, 0.3, "r2.csv"), ground_truth=gt),
    ]
    result = sle(runs, rt=rt, runs_expected=10)
    assert [run["scored"] for run in result.runs] == [15, 8]  # t = 5..19 and 12..19
    assert result.runs[0]["translation_mean"] == pytest.approx(0.1)
    assert result.runs[1]["translation_mean"] == pytest.approx(0.3)
    assert result.translation.mean == pytest.approx((15 * 0.1 + 8 * 0.3) / 23)
    assert result.rotation.max == pytest.approx(0.0, abs=1e-12)
    summary = result.summary()
    assert summary["runs_provided"] == 2 and summary["runs_share"] == pytest.approx(0.2)


def test_a_run_covering_no_gt_after_its_kidnap_is_refused():
    gt, rt = _gt(), RT()
    early = Trajectory(t=[0.0, 1.0], xy=np.zeros((2, 2)), theta=[0.0, 0.0])
    with pytest.raises(MeasureError, match="after its kidnap"):
        sle([LocalizationRun(kidnap=5.0, trajectory=early, ground_truth=gt)], rt=rt)


def test_sle_needs_a_run():
    with pytest.raises(MeasureError):
        sle([], rt=RT())
