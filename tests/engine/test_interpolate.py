import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from scoring.engine.data import Trajectory
from scoring.engine.interpolate import GAP_S, interpolate


def _l_path() -> Trajectory:
    return Trajectory(
        t=np.array([0.0, 1.0, 3.0]),
        xy=np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 2.0]]),
        theta=np.array([0.0, np.pi / 2, np.pi / 2]),
    )


def test_linear_position_and_heading_hand_computed():
    out = interpolate(_l_path(), np.array([0.5, 2.0, 3.0]))
    np.testing.assert_allclose(out.xy, [[0.5, 0.0], [1.0, 1.0], [1.0, 2.0]])
    np.testing.assert_allclose(out.theta, [np.pi / 4, np.pi / 2, np.pi / 2])
    np.testing.assert_array_equal(out.index, [0, 1, 2])


def test_never_extrapolates():
    out = interpolate(_l_path(), np.array([-0.1, 0.0, 3.0, 3.1]))
    np.testing.assert_array_equal(out.t, [0.0, 3.0])
    np.testing.assert_array_equal(out.index, [1, 2])
    assert out.outside == 2


def test_heading_takes_the_shorter_arc_across_pi():
    traj = Trajectory(t=np.array([0.0, 1.0]), xy=np.zeros((2, 2)), theta=np.array([3.0, -3.0]))
    out = interpolate(traj, np.array([0.5]))
    # From 3.0 to -3.0 the short way passes through pi (0.283 rad), not through 0 (6 rad).
    assert abs(abs(out.theta[0]) - np.pi) < 1e-3


def test_gaps_are_bridged_by_default_and_reported():
    traj = Trajectory(t=np.array([0.0, 0.5, 5.5, 6.0]), xy=np.zeros((4, 2)), theta=np.zeros(4))
    out = interpolate(traj, np.arange(0.0, 6.01, 0.25))
    assert len(out) == 25
    assert out.bridged_gaps == 1
    assert out.longest_bridged_gap_s == 5.0
    assert out.refused == 0


def test_max_gap_refuses_to_bridge_longer_gaps_but_keeps_their_ends():
    traj = Trajectory(t=np.array([0.0, 0.5, 5.5, 6.0]), xy=np.zeros((4, 2)), theta=np.zeros(4))
    times = np.arange(0.0, 6.01, 0.25)
    out = interpolate(traj, times, max_gap=2.0)
    inside_gap = (times > 0.5) & (times < 5.5)
    np.testing.assert_array_equal(out.t, times[~inside_gap])
    assert out.refused == int(inside_gap.sum())
    assert out.longest_bridged_gap_s == 0.5
    assert out.bridged_gaps == 0


def test_short_intervals_are_not_gaps():
    traj = Trajectory(t=np.arange(0.0, 10.0, GAP_S / 2), xy=np.zeros((20, 2)), theta=np.zeros(20))
    assert interpolate(traj, np.arange(0.1, 9.0, 0.3)).bridged_gaps == 0


@settings(max_examples=100)
@given(
    st.lists(st.floats(0.01, 5.0), min_size=2, max_size=30),
    st.lists(st.floats(-10.0, 200.0), min_size=1, max_size=50),
)
def test_results_stay_within_the_span_and_between_neighbours(steps, queries):
    t = np.cumsum(steps)
    rng = np.random.default_rng(len(steps))
    xy = rng.normal(size=(len(t), 2))
    traj = Trajectory(t=t, xy=xy, theta=np.zeros(len(t)))
    out = interpolate(traj, np.array(queries))
    assert np.all((out.t >= t[0]) & (out.t <= t[-1]))
    # Linear interpolation stays inside the bounding box of the two neighbours.
    k = np.clip(np.searchsorted(t, out.t, side="right") - 1, 0, len(t) - 2)
    low = np.minimum(xy[k], xy[k + 1]) - 1e-12
    high = np.maximum(xy[k], xy[k + 1]) + 1e-12
    assert np.all((out.xy >= low) & (out.xy <= high))
