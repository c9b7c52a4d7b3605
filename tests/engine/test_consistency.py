"""D4.1's consistency condition for multi-robot datasets (scoring/engine/consistency*.py).

The hand-computed cases run on a grid of 1 m cells, poses at whole seconds on cell centres, so
that every distance and time apart is a whole number and each boundary can be worked out on
paper (the rule: cells (di, dj) apart are within a range R when
max(|di| - 1, 0)² + max(|dj| - 1, 0)² <= R², the closest points of the two cells).
"""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scoring.engine import consistency, consistency_shifts, readers
from scoring.engine.cli import main
from scoring.engine.cli_consistency import ComponentArgument, component_argument
from scoring.engine.consistency import (
    DEFAULT_RANGE_M,
    SENSING_RANGE_M,
    Component,
    Conflict,
    check_consistency,
    consistency_chart,
)
from scoring.engine.consistency_shifts import suggest_shifts
from scoring.engine.data import Origin, Trajectory
from scoring.engine.errors import MeasureError
from scoring.engine.synthetic import write_groundtruth_csv, write_trajectory, write_tum

BICOCCA = "Bicocca_2009-02-25b"
START = 1_235_603_336.0  # a Unix time like the RAWSEEDS sessions'


def path(t, x, y, name="gt.csv") -> Trajectory:
    t = np.asarray(t, dtype=np.float64)
    xy = np.column_stack([np.broadcast_to(x, t.shape), np.broadcast_to(y, t.shape)])
    return Trajectory(t=START + t, xy=xy, origin=Origin(name))


def crossing_pair(shift_b: float = 0.0) -> list[Component]:
    """A drives a 101 m corridor along y = 0.5 from x = 0.5 at 1 m/s; B drives it back."""
    t = np.arange(101.0)
    return [
        Component("A", path(t, t + 0.5, 0.5)),
        Component("B", path(t, 100.5 - t, 0.5), shift_s=shift_b),
    ]


CROSSING = {"range_m": 10.0, "window_s": 10.0, "cell_m": 1.0}


def test_robots_crossing_one_corridor_at_the_same_time_conflict_where_they_meet():
    result = check_consistency(crossing_pair(), **CROSSING)
    # A at time ta is in cell ta, B at time tb in cell 100 - tb: within range when
    # |ta + tb - 100| - 1 <= 10, in one window when |ta - tb| <= 10. The earliest such pair
    # is (40, 49) or (40, 50), the latest (50, 60) or (51, 60): from 40 s to 60 s; they
    # meet in cell 50 at 50 s, whose centre is (50.5, 0.5).
    assert result.conflicts == (Conflict(("A", "B"), 40.0, 60.0, 50.5, 0.5),)
    assert not result.consistent
    assert dict(result.offsets_s) == {"A": -START, "B": -START}


def test_components_of_shift_0_start_together_whenever_they_were_recorded():
    a, b = crossing_pair()
    day_later = Trajectory(t=b.ground_truth.t + 86_400.0, xy=b.ground_truth.xy)
    result = check_consistency([a, Component("B", day_later)], **CROSSING)
    assert result.conflicts == check_consistency([a, b], **CROSSING).conflicts
    assert dict(result.offsets_s) == {"A": -START, "B": -START - 86_400.0}
    # The offsets put each component's first pose at its shift from the earliest.
    shifted = check_consistency([Component("A", a.ground_truth, 7.5), b], **CROSSING)
    assert shifted.offsets_s["A"] + a.ground_truth.t[0] == 7.5
    assert shifted.offsets_s["B"] + b.ground_truth.t[0] == 0.0


def crossing_a_minute_apart(window_s: float) -> list[Conflict]:
    """A drives along y through the origin, passing it at 50 s; B drives along x, passing it
    at 110 s (a minute later)."""
    t = np.arange(101.0)
    a = Component("A", path(t, t - 49.5, 0.5))
    b = Component("B", path(t, 0.5, t - 49.5), shift_s=60.0)
    return check_consistency([a, b], range_m=5.0, window_s=window_s, cell_m=1.0).conflicts


def test_robots_crossing_a_minute_apart_conflict_only_with_a_window_that_bridges_it():
    assert crossing_a_minute_apart(30.0) == ()
    # The closest pairs within 5 m: A 5 cells past the crossing and B 4 before it (4² + 3²),
    # or 4 and 5 (3² + 4²): A at 55 s and B at 106 s, or A at 54 s and B at 105 s, 51 s apart.
    assert crossing_a_minute_apart(50.0) == ()
    # The earliest of the two closest is the place: cells (4, 0) and (0, -5), midpoint (2.5, -2).
    assert crossing_a_minute_apart(51.0) == (Conflict(("A", "B"), 54.0, 106.0, 2.5, -2.0),)


def test_a_robot_standing_still_within_range_the_whole_time_is_one_conflict():
    t = np.arange(0.0, 120.1, 0.1)
    still = Component("still", path(t, 0.5, 0.5))
    pacing = Component("pacing", path(t, 0.5 + 9.0 * np.sin(2 * np.pi * t / 60.0), 0.5))
    result = check_consistency([still, pacing], range_m=10.0, window_s=10.0, cell_m=1.0)
    # The pacing robot starts in the still one's cell: the closest pair, at 0 s.
    assert result.conflicts == (Conflict(("still", "pacing"), 0.0, 120.0, 0.5, 0.5),)
    # Out of range: 11 cells apart, 10 between their closest points.
    far = Component("far", path(t, 11.5, 0.5))
    assert check_consistency([still, far], range_m=10.0, window_s=10.0, cell_m=1.0).conflicts == (
        Conflict(("still", "far"), 0.0, 120.0, 6.0, 0.5),
    )
    assert check_consistency([still, far], range_m=9.9, window_s=10.0, cell_m=1.0).consistent


def test_the_larger_range_of_two_components_counts():
    t = np.arange(10.0)
    a = Component("laser", path(t, 0.5, 0.5), range_m=SENSING_RANGE_M["laser"])
    b = Component("sonar", path(t, 20.5, 0.5), range_m=SENSING_RANGE_M["sonar"])
    result = check_consistency([a, b], range_m=1.0)
    assert not result.consistent
    assert dict(result.ranges_m) == {"laser": 30.0, "sonar": 5.0}
    assert check_consistency([a, Component("b", b.ground_truth, range_m=5.0)], range_m=5.0)
    assert DEFAULT_RANGE_M == max(SENSING_RANGE_M.values())


def brute_force_shift(components, *, search_s, step_s=1.0, **parameters) -> float | None:
    """The closest shift of the last component (the later one of two equally close) for which
    the check finds no conflict, one check per shift."""
    *fixed, moved = components
    for steps in range(math.floor(search_s / step_s) + 1):
        for delta in (steps * step_s, -steps * step_s) if steps else (0.0,):
            shifted = Component(moved.name, moved.ground_truth, moved.shift_s + delta)
            if check_consistency([*fixed, shifted], **parameters).consistent:
                return moved.shift_s + delta
    return None


def test_the_suggested_shift_is_the_smallest_that_works():
    # Driving a corridor in opposite directions, the robots meet whenever both are in it:
    # B must start after A's last pose (100 s) by more than the window (10 s) and the range
    # (cells 100 and 0 are 100 apart, 11 too close): 111 s.
    suggested = suggest_shifts(crossing_pair(), search_s=150, **CROSSING)
    assert suggested == {"A": 0.0, "B": 111.0}
    assert brute_force_shift(crossing_pair(), search_s=150, **CROSSING) == 111.0
    assert check_consistency(crossing_pair(111.0), **CROSSING).consistent
    assert not check_consistency(crossing_pair(110.0), **CROSSING).consistent
    # Beyond the search: none.
    assert suggest_shifts(crossing_pair(), search_s=100, **CROSSING)["B"] is None
    # Already consistent: kept; the earliest component keeps its shift whichever is listed first.
    assert suggest_shifts(crossing_pair(200.0), search_s=150, **CROSSING)["B"] == 200.0
    # B first (A starts 30 s later): A moves 81 s later rather than 141 s earlier.
    later_a = [Component("A", crossing_pair()[0].ground_truth, 30.0), crossing_pair()[1]]
    assert suggest_shifts(later_a, search_s=150, **CROSSING) == {"A": 111.0, "B": 0.0}


def test_the_shift_search_agrees_with_one_check_per_shift_on_a_winding_path():
    rng = np.random.default_rng(7)
    t = np.arange(0.0, 200.0, 0.5)
    walk = np.cumsum(rng.normal(0.0, 0.4, (len(t), 2)), axis=0)
    a = Component("a", path(t, walk[:, 0], walk[:, 1]))
    b = Component("b", path(t + 0.25, walk[::-1, 0] + 3.0, walk[::-1, 1]), shift_s=20.0)
    parameters = {"range_m": 4.0, "window_s": 5.0, "cell_m": 0.5}
    expected = brute_force_shift([a, b], search_s=300, **parameters)
    assert expected is not None and expected != 20.0
    assert suggest_shifts([a, b], search_s=300, **parameters) == {"a": 0.0, "b": expected}


def test_three_components_are_placed_one_after_the_other():
    t = np.arange(101.0)
    a, b = crossing_pair()
    c = Component("C", path(t, t + 0.5, 1.5), shift_s=5.0)
    suggested = suggest_shifts([a, b, c], search_s=400, **CROSSING)
    assert suggested["A"] == 0.0
    placed = [Component(x.name, x.ground_truth, suggested[x.name]) for x in (a, b, c)]
    assert check_consistency(placed, **CROSSING).consistent
    # C drives behind A (1 m beside it): it must clear A's window and range, and B's crossing.
    assert suggested["C"] != 5.0


def test_working_in_small_chunks_changes_nothing(monkeypatch, extended):
    made = [Component("a", extended), Component("b", extended, 100.0)]
    expected = check_consistency(made, range_m=10.0)
    shifts = suggest_shifts(made, range_m=10.0, search_s=600.0)
    monkeypatch.setattr(consistency, "_CHUNK_PAIRS", 7)
    monkeypatch.setattr(consistency_shifts, "_CHUNK_ROWS", 5)
    assert check_consistency(made, range_m=10.0) == expected
    assert suggest_shifts(made, range_m=10.0, search_s=600.0) == shifts
    assert not expected.consistent and shifts["b"] != 100.0


# --------------------------------------------------------------------------------------------
# Real data


@pytest.fixture(scope="module")
def extended(rawseeds):
    return readers.read_ground_truth(rawseeds / BICOCCA / f"{BICOCCA}-GT-extended.csv")


@pytest.fixture(scope="module")
def groundtruth(rawseeds):
    return readers.read_ground_truth(rawseeds / BICOCCA / f"{BICOCCA}-GROUNDTRUTH.csv")


@pytest.mark.parametrize("source", ["extended", "groundtruth"])
def test_a_session_with_itself_unshifted_conflicts_wherever_it_is(source, request):
    gt = request.getfixturevalue(source)
    result = check_consistency([Component("a", gt), Component("b", gt)])
    assert not result.consistent
    # Every pose lies in a conflict's span: the robot is where its copy sees it, always.
    tau = gt.t - gt.t.min()
    spans = np.array([(c.t0, c.t1) for c in result.conflicts])
    covered = ((tau[:, None] >= spans[:, 0]) & (tau[:, None] <= spans[:, 1])).any(axis=1)
    assert covered.all()
    # ... at the places it passes: each conflict's place is within a cell of a pose.
    for conflict in result.conflicts:
        distance = np.hypot(gt.xy[:, 0] - conflict.x, gt.xy[:, 1] - conflict.y).min()
        assert distance <= math.sqrt(2) * result.cell_m


@pytest.mark.parametrize("source", ["extended", "groundtruth"])
def test_a_session_with_itself_shifted_past_its_length_is_consistent(source, request):
    gt = request.getfixturevalue(source)
    length = float(gt.t.max() - gt.t.min())
    # Past its length by more than a window: the end and the start share no window.
    shift = length + 10.0 + 1e-3
    result = check_consistency([Component("a", gt), Component("b", gt, shift)], window_s=10.0)
    assert result.consistent and result.conflicts == ()
    suggested = suggest_shifts([Component("a", gt), Component("b", gt)])
    assert 0 < abs(suggested["b"]) <= shift
    assert check_consistency([Component("a", gt), Component("b", gt, suggested["b"])]).consistent


def test_an_rtk_gps_pose_gt_is_checked_alike(capsys, rawseeds):
    path_ = rawseeds / "Bovisa_2008-10-04" / "Bovisa_2008-10-04-GPS.csv"
    code, printed, _ = run(capsys, "--component", f"a={path_}", "--component", f"b={path_}@0")
    assert code == 0 and not printed["consistent"]
    gps = readers.read_ground_truth(path_)
    later = Component("b", gps, float(np.ptp(gps.t)) + 10.001)
    assert check_consistency([Component("a", gps), later]).consistent


# --------------------------------------------------------------------------------------------
# Properties


@st.composite
def components(draw, count=2):
    made = []
    for index in range(count):
        n = draw(st.integers(min_value=1, max_value=40))
        seed = draw(st.integers(min_value=0, max_value=2**16))
        rng = np.random.default_rng(seed)
        # Quarter seconds and quarter metres: exact in binary, so no sum rounds.
        t = np.cumsum(rng.integers(1, 8, n)) * 0.25
        xy = np.cumsum(rng.integers(-6, 7, (n, 2)), axis=0) * 0.25
        shift = draw(st.integers(min_value=-200, max_value=200)) * 0.25
        made.append(Component(f"c{index}", path(t, xy[:, 0], xy[:, 1]), shift_s=shift))
    return made


PARAMETERS = st.fixed_dictionaries(
    {
        "range_m": st.sampled_from([0.5, 2.0, 5.0]),
        "window_s": st.sampled_from([0.5, 3.0, 10.0]),
        "cell_m": st.sampled_from([0.25, 1.0]),
    }
)


@settings(max_examples=60, deadline=None)
@given(components(), PARAMETERS, st.integers(min_value=-(10**6), max_value=10**6))
def test_shifting_every_component_alike_changes_nothing(made, parameters, common):
    moved = [Component(c.name, c.ground_truth, c.shift_s + common) for c in made]
    before = check_consistency(made, **parameters)
    after = check_consistency(moved, **parameters)
    assert after.consistent == before.consistent
    assert after.conflicts == before.conflicts
    assert after.offsets_s == before.offsets_s


@settings(max_examples=60, deadline=None)
@given(components(), PARAMETERS)
def test_swapping_the_components_mirrors_the_conflicts(made, parameters):
    forward = check_consistency(made, **parameters).conflicts
    backward = check_consistency(made[::-1], **parameters).conflicts
    mirrored = tuple(Conflict(c.components[::-1], c.t0, c.t1, c.x, c.y) for c in forward)
    assert backward == mirrored


@settings(max_examples=40, deadline=None)
@given(components(count=3), PARAMETERS)
def test_the_suggested_shifts_make_the_dataset_consistent(made, parameters):
    suggested = suggest_shifts(made, search_s=120.0, step_s=0.5, **parameters)
    if any(shift is None for shift in suggested.values()):
        return  # none within the search for some component: nothing to check
    placed = [Component(c.name, c.ground_truth, suggested[c.name]) for c in made]
    assert check_consistency(placed, **parameters).consistent
    earliest = min(made, key=lambda c: c.shift_s)
    assert suggested[earliest.name] == earliest.shift_s


@settings(max_examples=25, deadline=None)
@given(components(), PARAMETERS)
def test_the_suggested_shift_is_the_first_one_check_per_shift_finds(made, parameters):
    # The search moves the later-starting component: the brute force moves the last one.
    made = sorted(made, key=lambda c: (c.shift_s, c.name))
    suggested = suggest_shifts(made, search_s=20.0, step_s=0.5, **parameters)
    expected = brute_force_shift(made, search_s=20.0, step_s=0.5, **parameters)
    assert suggested[made[-1].name] == expected
    assert suggested[made[0].name] == made[0].shift_s


# --------------------------------------------------------------------------------------------
# Inputs and the chart


def test_bad_inputs_are_refused_with_a_reason():
    a, b = crossing_pair()
    with pytest.raises(MeasureError, match="two components or more"):
        check_consistency([a])
    with pytest.raises(MeasureError, match="A given twice"):
        check_consistency([a, Component("A", b.ground_truth)])
    with pytest.raises(MeasureError, match="window_s must be a positive number"):
        check_consistency([a, b], window_s=0.0)
    with pytest.raises(MeasureError, match="shift must be finite"):
        check_consistency([a, Component("B", b.ground_truth, math.inf)])
    with pytest.raises(MeasureError, match="more than"):
        suggest_shifts([a, b], search_s=1e9, step_s=1.0)


def test_the_chart_marks_the_stretches_in_conflict_on_the_common_timeline():
    made = crossing_pair(shift_b=5.0)
    result = check_consistency(made, **CROSSING)
    chart = consistency_chart(made, result, max_points=1000)
    a, b = chart.paths
    assert (a.name, b.name) == ("A", "B")
    np.testing.assert_array_equal(a.t, np.arange(101.0))
    np.testing.assert_array_equal(b.t, np.arange(101.0) + 5.0)
    (conflict,) = result.conflicts
    np.testing.assert_array_equal(a.in_conflict, (a.t >= conflict.t0) & (a.t <= conflict.t1))
    np.testing.assert_array_equal(b.xy, made[1].ground_truth.xy)
    thinned = consistency_chart(made, result, max_points=10)
    assert len(thinned.paths[0].t) <= 11 and thinned.paths[0].in_conflict.any()


# --------------------------------------------------------------------------------------------
# The command line


def run(capsys, *args: str) -> tuple[int, dict, str]:
    code = main(["consistency", *args])
    out, err = capsys.readouterr()
    return code, (json.loads(out) if code == 0 and out else {}), err


def test_the_command_prints_the_verdict_and_exits_0_either_way(capsys, rawseeds):
    gt = str(rawseeds / BICOCCA / f"{BICOCCA}-GT-extended.csv")
    code, printed, _ = run(capsys, "--component", f"a={gt}", "--component", f"b={gt}@0")
    assert code == 0 and printed["consistent"] is False
    assert set(printed) == {
        "consistent",
        "conflicts",
        "range_m",
        "window_s",
        "cell_m",
        "suggested_shifts",
    }
    assert (printed["range_m"], printed["window_s"], printed["suggested_shifts"]) == (
        DEFAULT_RANGE_M,
        10.0,
        None,
    )
    expected = check_consistency(
        [
            Component("a", readers.read_ground_truth(gt)),
            Component("b", readers.read_ground_truth(gt)),
        ]
    )
    assert printed["conflicts"] == [c.to_dict() for c in expected.conflicts]
    assert set(printed["conflicts"][0]) == {"components", "t0", "t1", "x", "y"}
    assert printed["conflicts"][0]["components"] == ["a", "b"]

    code, printed, _ = run(
        capsys,
        "--component", f"a={gt}@-12.5",
        "--component", f"b={gt}@2000",
        "--range", "5", "--window", "3", "--cell", "0.5", "--suggest-shifts",
    )  # fmt: skip
    assert code == 0 and printed["consistent"] is True and printed["conflicts"] == []
    assert (printed["range_m"], printed["window_s"], printed["cell_m"]) == (5.0, 3.0, 0.5)
    assert printed["suggested_shifts"] == {"a": -12.5, "b": 2000.0}


def test_the_command_suggests_shifts(capsys, tmp_path):
    t = np.arange(101.0)
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    a.write_text("".join(f"{s},{s + 0.5},0.5,0\n" for s in t))
    b.write_text("".join(f"{s},{100.5 - s},0.5,3.14\n" for s in t))
    code, printed, _ = run(
        capsys, "--component", f"A={a}", "--component", f"B={b}",
        "--range", "10", "--window", "10", "--suggest-shifts",
    )  # fmt: skip
    assert code == 0 and printed["conflicts"] == [
        {"components": ["A", "B"], "t0": 40.0, "t1": 60.0, "x": 50.5, "y": 0.5}
    ]
    assert printed["suggested_shifts"] == {"A": 0.0, "B": 111.0}


def test_a_bad_file_exits_2_with_its_line_and_reason(capsys, tmp_path):
    good, bad = tmp_path / "good.csv", tmp_path / "bad.csv"
    good.write_text("0,0,0,0\n1,1,0,0\n")
    bad.write_text("0,0,0,0\n1,x,0,0\n")
    code, _, err = run(capsys, "--component", f"a={good}", "--component", f"b={bad}@5")
    assert code == 2 and err.startswith("bad.csv:2: field 2 is not a number")
    code, _, err = run(capsys, "--component", f"a={good}", "--component", f"b={tmp_path}/none")
    assert code == 2 and "cannot read" in err
    code, _, err = run(capsys, "--component", f"a={good}")
    assert code == 2 and "two --component or more" in err
    code, _, err = run(capsys, "--component", f"a={good}", "--component", f"a={good}@9")
    assert code == 2 and "a given twice" in err


@pytest.mark.parametrize("text", ["a", "=x.csv", "a=", "a=x.csv@", "a=x.csv@soon", "a=x@nan"])
def test_a_malformed_component_is_a_usage_error(capsys, text):
    with pytest.raises(SystemExit) as exit_:
        main(["consistency", "--component", "b=y.csv", "--component", text])
    assert exit_.value.code == 2
    err = capsys.readouterr().err
    assert "usage:" in err and "argument --component" in err


def test_a_file_name_with_an_at_sign_takes_its_shift(tmp_path):
    assert component_argument("a=x@y.csv@1.5") == ComponentArgument("a", "x@y.csv", 1.5)
    assert component_argument("a = b.csv") == ComponentArgument("a", " b.csv", 0.0)
    assert component_argument("robot 2=b.csv@-3e2") == ComponentArgument("robot 2", "b.csv", -300.0)


@pytest.mark.parametrize("writer", [write_trajectory, write_tum, write_groundtruth_csv])
def test_every_pose_gt_format_gives_the_same_verdict(capsys, tmp_path, writer):
    a, b = crossing_pair()
    theta = np.zeros(101)
    files = []
    for component in (a, b):
        gt = component.ground_truth
        posed = Trajectory(t=gt.t, xy=gt.xy, theta=theta)
        files.append(writer(tmp_path / f"{component.name}.txt", posed))
    code, printed, _ = run(
        capsys, "--component", f"A={files[0]}", "--component", f"B={files[1]}",
        "--range", "10", "--window", "10",
    )  # fmt: skip
    assert code == 0
    assert printed["conflicts"] == [
        c.to_dict() for c in check_consistency([a, b], **CROSSING).conflicts
    ]
