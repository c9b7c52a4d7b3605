"""Known answers and properties of the map helpers (scoring.engine.maps)."""

from __future__ import annotations

import json
import tracemalloc

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from scoring.engine.data import Landmarks, Origin, Segments
from scoring.engine.errors import MeasureError
from scoring.engine.maps import (
    MAX_CORNERS,
    MAX_SEGMENTS,
    PARALLEL_SIN_TOLERANCE,
    corners_from_clusters,
    corners_from_segments,
    corners_text,
    fit_line,
    intersect_lines,
)
from scoring.engine.readers import read_landmarks, read_segments

# A 6 m x 4 m room drawn as 4 walls that stop 0.1 m short of every corner (a BS's walls
# seldom meet exactly). Segment rows sorted by pair: (0, 1), (0, 3), (1, 2), (2, 3).
ROOM = np.array(
    [
        [[0.1, 0.0], [5.9, 0.0]],  # 0: bottom, y = 0
        [[6.0, 0.1], [6.0, 3.9]],  # 1: right, x = 6
        [[5.9, 4.0], [0.1, 4.0]],  # 2: top, y = 4
        [[0.0, 3.9], [0.0, 0.1]],  # 3: left, x = 0
    ]
)
ROOM_CORNERS = np.array([[6.0, 0.0], [0.0, 0.0], [6.0, 4.0], [0.0, 4.0]])
ROOM_PAIRS = [[0, 1], [0, 3], [1, 2], [2, 3]]


# --------------------------------------------------------------------------------------------
# fit_line


def _noisy_line(base_point, direction, offsets, noise):
    """Points base + t·d ± noise·n: each base point twice, pushed both ways along the normal,
    so that the TLS line is exactly the base line and its residual RMS exactly `noise`."""
    d = np.asarray(direction, dtype=float) / np.linalg.norm(direction)
    n = np.array([-d[1], d[0]])
    base = np.asarray(base_point, dtype=float) + np.outer(offsets, d)
    return np.concatenate([base + noise * n, base - noise * n])


def test_fit_line_recovers_a_known_line_and_its_residual():
    # y = 0.5·x + 1, sampled at x = 0..10, noise 0.02 m either side.
    points = _noisy_line([0.0, 1.0], [2.0, 1.0], np.linspace(0.0, np.hypot(10, 5), 11), 0.02)
    line = fit_line(points)
    unit = np.array([2.0, 1.0]) / np.sqrt(5.0)
    np.testing.assert_allclose(line.direction, unit, atol=1e-12)
    np.testing.assert_allclose(line.normal, [-unit[1], unit[0]], atol=1e-12)
    np.testing.assert_allclose(line.point, [5.0, 3.5], atol=1e-12)  # centroid, on the line
    assert line.residual_rms == pytest.approx(0.02, abs=1e-12)
    assert line.n == 22


def test_fit_line_orientation_does_not_depend_on_the_order_of_the_points():
    points = _noisy_line([3.0, -1.0], [-1.0, -3.0], np.arange(6.0), 0.0)
    forward, backward = fit_line(points), fit_line(points[::-1])
    # The documented orientation: x > 0.
    np.testing.assert_allclose(forward.direction, np.array([1.0, 3.0]) / np.sqrt(10), atol=1e-12)
    np.testing.assert_allclose(backward.direction, forward.direction, atol=1e-12)
    assert forward.residual_rms == pytest.approx(0.0, abs=1e-12)


def test_fit_line_of_a_vertical_wall_points_straight_up():
    points = _noisy_line([3.0, 0.0], [0.0, -1.0], np.arange(5.0), 0.01)
    line = fit_line(points)
    np.testing.assert_allclose(line.point, [3.0, -2.0], atol=1e-12)
    np.testing.assert_allclose(line.direction, [0.0, 1.0], atol=1e-12)  # (0, 1), not (0, −1)
    assert line.residual_rms == pytest.approx(0.01, abs=1e-12)


def test_fit_line_of_a_nearly_vertical_wall_keeps_x_positive():
    # Leaning left as y grows: the direction x > 0 then points down.
    points = np.array([[3.0, 0.0], [3.01, 1.0], [2.99, 2.0], [3.0, 3.0]])
    line = fit_line(points)
    np.testing.assert_allclose(line.point, [3.0, 1.5], atol=1e-12)
    assert 0.0 < line.direction[0] < 0.01 and line.direction[1] < -0.99
    # Two of the points are 0.01 m off x = 3; the fitted line passes closer to them.
    assert 0.0 < line.residual_rms < np.sqrt(2 * 0.01**2 / 4)


def test_fit_line_of_two_points_is_the_line_through_them():
    line = fit_line([[1.0, 1.0], [4.0, 5.0]])
    np.testing.assert_allclose(line.point, [2.5, 3.0])
    np.testing.assert_allclose(line.direction, [0.6, 0.8], atol=1e-12)
    assert line.residual_rms == pytest.approx(0.0, abs=1e-12)
    assert line.to_dict()["n"] == 2
    json.dumps(line.to_dict())


@pytest.mark.parametrize(
    "points",
    [
        [[1.0, 2.0]],  # one point
        [[1.0, 2.0], [1.0, 2.0], [1.0, 2.0]],  # coincident
        [[1e5, -2e5]] * 4,  # coincident far from the origin
        [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]],  # a square: no dominant direction
        [[0.0, 0.0], [np.nan, 1.0]],
    ],
)
def test_fit_line_refuses_points_with_no_support_line(points):
    with pytest.raises(MeasureError):
        fit_line(points)


def test_fit_line_refuses_a_wrong_shape():
    with pytest.raises(ValueError, match="shape"):
        fit_line(np.zeros((4, 3)))


# --------------------------------------------------------------------------------------------
# intersect_lines


def test_intersect_lines_known_answers_and_nan_for_parallel_rows():
    point_a = np.array([[0.0, 0.0], [1.0, 1.0], [0.0, 0.0], [0.0, 0.0], [0.0, 0.0]])
    direction_a = np.array([[1.0, 0.0], [1.0, 1.0], [2.0, 0.0], [1.0, 1.0], [0.0, 0.0]])
    point_b = np.array([[2.0, -1.0], [0.0, 4.0], [0.0, 1.0], [2.0, 2.0], [1.0, 1.0]])
    direction_b = np.array([[0.0, 3.0], [1.0, -1.0], [-5.0, 0.0], [3.0, 3.0], [0.0, 1.0]])
    xy = intersect_lines(point_a, direction_a, point_b, direction_b)
    assert xy.shape == (5, 2)
    np.testing.assert_allclose(xy[0], [2.0, 0.0])  # y = 0 and x = 2, directions not unit
    np.testing.assert_allclose(xy[1], [2.0, 2.0])  # y = x and y = 4 − x
    assert np.isnan(xy[2]).all()  # parallel (opposite directions), 1 m apart
    assert np.isnan(xy[3]).all()  # the same line twice: no single intersection
    assert np.isnan(xy[4]).all()  # a zero direction is no line


def test_intersect_lines_single_pair_and_the_parallel_tolerance():
    np.testing.assert_allclose(intersect_lines([0, 0], [1, 0], [1, 1], [0, 2]), [1.0, 0.0])
    # y = 0 and the line through (0, 1) falling 1e-6 per metre meet at x = 1e6 m...
    far = intersect_lines([0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, -1e-6])
    np.testing.assert_allclose(far, [1e6, 0.0], rtol=1e-9, atol=1e-6)
    # ...but below the documented tolerance the lines count as parallel.
    slope = PARALLEL_SIN_TOLERANCE / 10
    assert np.isnan(intersect_lines([0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, -slope])).all()
    assert np.isfinite(
        intersect_lines([0.0, 0.0], [1.0, 0.0], [0.0, 1.0], [1.0, -10 * PARALLEL_SIN_TOLERANCE])
    ).all()


def test_intersect_lines_of_no_pairs():
    empty = np.empty((0, 2))
    assert intersect_lines(empty, empty, empty, empty).shape == (0, 2)


# --------------------------------------------------------------------------------------------
# corners_from_segments


def test_an_l_with_a_gap_gives_its_corner():
    # y = 0 up to x = 5; a wall along x = 5.2 starting 0.3 m up: ends 0.36 m apart.
    segments = Segments(ends=[[[0.0, 0.0], [5.0, 0.0]], [[5.2, 0.3], [5.2, 4.0]]])
    result = corners_from_segments(segments)
    np.testing.assert_allclose(result.corners.xy, [[5.2, 0.0]], atol=1e-12)
    assert result.corners.ids.tolist() == ["1"]
    assert result.segment_pairs.tolist() == [[0, 1]]
    assert result.segment_pairs.dtype == np.int64
    np.testing.assert_allclose(result.angles_deg, [90.0])
    # 0.36 m apart: not adjacent within 0.3 m, adjacent within 0.4 m.
    assert len(corners_from_segments(segments, tolerance=0.3)) == 0
    assert len(corners_from_segments(segments, tolerance=0.4)) == 1


def test_an_oblique_corner_is_the_intersection_of_the_support_lines():
    # y = 0 to (4, 0); a wall of direction (1, 2) whose line crosses y = 0 at x = 4.1, drawn
    # from 0.1 m along it: its first end (4.2, 0.2) is 0.28 m from (4, 0).
    segments = Segments(ends=[[[0.0, 0.0], [4.0, 0.0]], [[4.2, 0.2], [5.1, 2.0]]])
    result = corners_from_segments(segments)
    np.testing.assert_allclose(result.corners.xy, [[4.1, 0.0]], atol=1e-12)
    np.testing.assert_allclose(result.angles_deg, [np.degrees(np.arctan(2.0))])


def test_a_rectangle_room_gives_its_four_corners():
    result = corners_from_segments(Segments(ends=ROOM))
    assert result.corners.ids.tolist() == ["1", "2", "3", "4"]
    assert result.segment_pairs.tolist() == ROOM_PAIRS
    np.testing.assert_allclose(result.corners.xy, ROOM_CORNERS, atol=1e-12)
    assert result.adjacent_pairs == 4
    assert result.skipped_pairs.shape == (0, 2)


def test_3d_segments_give_the_corners_of_their_floor_projection():
    lines_2d = "\n".join(" ".join(f"{v:g}" for v in row.ravel()) for row in ROOM)
    # The same walls, with their 3D extrema at various heights.
    heights = [(0.0, 2.5), (1.2, 0.3), (-0.4, 3.0), (2.0, 2.0)]
    lines_3d = "\n".join(
        f"{a[0]:g} {a[1]:g} {za:g} {b[0]:g} {b[1]:g} {zb:g}"
        for (a, b), (za, zb) in zip(ROOM, heights, strict=True)
    )
    flat = corners_from_segments(read_segments(lines_2d.encode(), name="walls.txt"))
    lifted = corners_from_segments(read_segments(lines_3d.encode(), name="walls3d.txt"))
    np.testing.assert_allclose(lifted.corners.xy, flat.corners.xy, atol=1e-12)
    np.testing.assert_allclose(lifted.corners.xy, ROOM_CORNERS, atol=1e-12)
    assert lifted.segment_pairs.tolist() == flat.segment_pairs.tolist() == ROOM_PAIRS
    assert lifted.corners.name == "corners from walls3d.txt"


def test_segments_read_from_a_file_name_their_lines_in_the_summary():
    data = b"# my walls\nx1,y1,x2,y2\n0,0,5,0\n\n5.2,0.3,5.2,4   # the right wall\n"
    result = corners_from_segments(read_segments(data, name="walls.txt"))
    summary = result.summary()
    assert summary == {
        "corners": [
            {
                "id": 1,
                "x": pytest.approx(5.2, abs=1e-12),
                "y": pytest.approx(0.0, abs=1e-12),
                "segments": [0, 1],
                "lines": [3, 5],
                "angle_deg": pytest.approx(90.0),
            }
        ],
        "n": 1,
        "tolerance": 0.5,
        "min_angle_deg": 20.0,
        "adjacent_pairs": 1,
        "skipped_parallel": [],
    }
    json.dumps(summary)
    assert result.corners.name == "corners from walls.txt"


def test_adjacent_parallel_segments_give_no_corner():
    # A wall drawn in two collinear pieces, and two walls 10° apart: below 20°, no corner.
    segments = Segments(
        ends=[
            [[0.0, 0.0], [3.0, 0.0]],
            [[3.1, 0.0], [6.0, 0.0]],
            [[20.0, 0.0], [25.0, 0.0]],
            [[25.0, 0.1], [25.0 + 5 * np.cos(np.radians(10)), 0.1 + 5 * np.sin(np.radians(10))]],
        ]
    )
    result = corners_from_segments(segments)
    assert len(result) == 0
    assert result.corners.xy.shape == (0, 2)
    assert result.adjacent_pairs == 2
    assert result.skipped_pairs.tolist() == [[0, 1], [2, 3]]
    assert result.summary()["skipped_parallel"] == [[0, 1], [2, 3]]
    # With a 5° threshold the 10° pair is a corner: where the lines y = 0 and the tilted one
    # cross, 0.1 m / tan(10°) before x = 25.
    loose = corners_from_segments(segments, min_angle_deg=5.0)
    assert loose.segment_pairs.tolist() == [[2, 3]]
    np.testing.assert_allclose(
        loose.corners.xy, [[25.0 - 0.1 / np.tan(np.radians(10)), 0.0]], atol=1e-9
    )


def test_segments_farther_apart_than_the_tolerance_give_no_corner():
    segments = Segments(ends=[[[0.0, 0.0], [5.0, 0.0]], [[5.0, 0.6], [5.0, 4.0]]])
    result = corners_from_segments(segments)
    assert len(result) == 0 and result.adjacent_pairs == 0
    assert corners_from_segments(segments, tolerance=0.6).segment_pairs.tolist() == [[0, 1]]


def test_a_pair_close_at_both_ends_gives_one_corner():
    # Two short walls whose four ends are all within 0.5 m of one another.
    segments = Segments(ends=[[[0.0, 0.0], [0.3, 0.0]], [[0.0, 0.1], [0.3, 0.4]]])
    result = corners_from_segments(segments)
    assert result.segment_pairs.tolist() == [[0, 1]]
    # y = 0 and y = 0.1 + x meet at x = −0.1.
    np.testing.assert_allclose(result.corners.xy, [[-0.1, 0.0]], atol=1e-12)
    # Each wall is shorter than the tolerance, yet no wall is adjacent to itself.
    assert result.adjacent_pairs == 1 and result.skipped_pairs.shape == (0, 2)


def test_a_wall_in_two_pieces_meeting_a_third_gives_one_corner_per_piece():
    segments = Segments(
        ends=[[[0.0, 0.0], [3.0, 0.0]], [[3.0, 0.0], [6.0, 0.0]], [[3.0, 0.0], [3.0, 4.0]]]
    )
    result = corners_from_segments(segments)
    assert result.segment_pairs.tolist() == [[0, 2], [1, 2]]
    np.testing.assert_allclose(result.corners.xy, [[3.0, 0.0], [3.0, 0.0]], atol=1e-12)
    assert result.skipped_pairs.tolist() == [[0, 1]]


def test_no_segments_give_no_corners():
    result = corners_from_segments(Segments(ends=np.empty((0, 2, 2))))
    assert len(result) == 0 and result.summary()["corners"] == []


def test_a_zero_length_segment_is_refused_with_its_line():
    segments = Segments(ends=[[[0.0, 0.0], [5.0, 0.0]], [[5.0, 1.0], [5.0, 1.0]]])
    with pytest.raises(MeasureError, match="zero length") as error:
        corners_from_segments(segments)
    assert error.value.line == 2


@pytest.mark.parametrize(
    "options",
    [{"tolerance": -0.1}, {"tolerance": np.inf}, {"min_angle_deg": 0.0}, {"min_angle_deg": 91.0}],
)
def test_corners_from_segments_refuses_bad_options(options):
    with pytest.raises(ValueError):
        corners_from_segments(Segments(ends=ROOM), **options)


def _random_walls(count: int, size: float, seed: int = 0) -> np.ndarray:
    return np.random.default_rng(seed).uniform(0.0, size, (count, 2, 2))


def _peak_bytes(call) -> int:
    tracemalloc.start()
    try:
        call()
        return tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


@pytest.mark.parametrize(
    ("options", "reason"),
    [
        ({"tolerance": 1e6, "min_angle_deg": 0.1}, "tolerance 1e\\+06 m is above the limit"),
        ({"tolerance": 10.0, "min_angle_deg": 0.1}, "min angle 0.1° is below the limit"),
        ({"tolerance": 10.0, "min_angle_deg": 1.0}, "can make more than the limit of"),
    ],
)
def test_a_quadratic_corner_request_is_refused_before_its_pairs_are_built(options, reason):
    # The request: 1,000 random walls, every end within the tolerance of every other
    # (500,000 candidate pairs, 2 million end pairs, hundreds of MB if built).
    segments = Segments(ends=_random_walls(1000, 10.0), origin=Origin(name="walls.txt"))
    with pytest.raises(MeasureError, match=reason) as error:
        corners_from_segments(segments, **options)
    assert error.value.file == "walls.txt"

    def refuse() -> None:
        with pytest.raises(MeasureError):
            corners_from_segments(segments, **options)

    assert _peak_bytes(refuse) < 5 * 1024 * 1024


def test_too_many_segments_are_refused_whatever_the_tolerance():
    segments = Segments(ends=_random_walls(MAX_SEGMENTS + 1, 1e5), origin=Origin(name="walls.txt"))
    with pytest.raises(MeasureError, match=f"{MAX_SEGMENTS + 1} segments is above the limit"):
        corners_from_segments(segments, tolerance=0.0)
    assert len(corners_from_segments(segments, tolerance=0.0, max_segments=MAX_SEGMENTS + 1)) == 0


def test_more_corners_than_the_bound_are_refused_and_the_bound_can_be_raised():
    # 150 walls radiating from one point, their far ends on a 50 m circle: 11,175 pairs of
    # close ends (one per pair), under the candidate bound (4 × 5,000 + 150), but ~11,000
    # corners, over the corner bound.
    angle = np.linspace(0.0, 2 * np.pi, 150, endpoint=False)
    unit = np.column_stack([np.cos(angle), np.sin(angle)])
    segments = Segments(
        ends=np.stack([0.5 * unit, 50.0 * unit], axis=1), origin=Origin(name="walls.txt")
    )
    with pytest.raises(MeasureError, match=f"corners is above the limit of {MAX_CORNERS}"):
        corners_from_segments(segments, tolerance=2.0, min_angle_deg=1.0)
    lifted = corners_from_segments(segments, tolerance=2.0, min_angle_deg=1.0, max_corners=20_000)
    assert MAX_CORNERS < len(lifted) <= 11_175


def test_the_largest_accepted_map_costs_megabytes():
    # Within every bound: the most segments, spread so that the corners stay under the bound.
    segments = Segments(ends=_random_walls(MAX_SEGMENTS, 4000.0))
    result = []
    peak = _peak_bytes(
        lambda: result.append(corners_from_segments(segments, tolerance=10.0, min_angle_deg=1.0))
    )
    assert 0 < len(result[0]) <= MAX_CORNERS
    assert peak < 50 * 1024 * 1024


# --------------------------------------------------------------------------------------------
# corners_from_clusters


def _room_points(noise=0.01):
    """Points on the 4 walls of the 6 x 4 room, none near a corner, ±noise across each wall.

    Labels 30 (bottom), 10 (right), 20 (top), 40 (left): walls in their order of first
    appearance, not in the order of their label values.
    """
    walls = [
        _noisy_line([0.0, 0.0], [1.0, 0.0], np.linspace(0.5, 5.5, 11), noise),
        _noisy_line([6.0, 0.0], [0.0, 1.0], np.linspace(0.5, 3.5, 7), noise),
        _noisy_line([6.0, 4.0], [-1.0, 0.0], np.linspace(0.5, 5.5, 11), noise),
        _noisy_line([0.0, 4.0], [0.0, -1.0], np.linspace(0.5, 3.5, 7), noise),
    ]
    labels = np.concatenate(
        [np.full(len(w), label) for w, label in zip(walls, [30, 10, 20, 40], strict=True)]
    )
    return np.concatenate(walls), labels


CLUSTER_CORNERS = np.array([[6.0, 0.0], [6.0, 4.0], [0.0, 4.0], [0.0, 0.0]])


def test_clusters_of_a_closed_room_give_its_four_corners():
    points, labels = _room_points()
    result = corners_from_clusters(points, labels, closed=True)
    np.testing.assert_allclose(result.corners.xy, CLUSTER_CORNERS, atol=1e-12)
    assert result.corners.ids.tolist() == ["1", "2", "3", "4"]
    assert result.labels.tolist() == [30, 10, 20, 40]
    assert result.cluster_pairs.tolist() == [[30, 10], [10, 20], [20, 40], [40, 30]]
    np.testing.assert_allclose(result.angles_deg, 90.0)
    assert [line.n for line in result.lines] == [22, 14, 22, 14]
    np.testing.assert_allclose([line.residual_rms for line in result.lines], 0.01, atol=1e-12)
    np.testing.assert_allclose(result.lines[1].point, [6.0, 2.0], atol=1e-12)
    summary = result.summary()
    json.dumps(summary)
    assert summary["n"] == 4 and summary["closed"] is True and summary["skipped"] == []
    assert summary["corners"][3]["clusters"] == [40, 30]
    assert [line["label"] for line in summary["lines"]] == [30, 10, 20, 40]


def test_clusters_of_an_open_chain_give_one_corner_fewer():
    points, labels = _room_points()
    result = corners_from_clusters(points, labels, closed=False, name="walls.csv")
    np.testing.assert_allclose(result.corners.xy, CLUSTER_CORNERS[:3], atol=1e-12)
    assert result.cluster_pairs.tolist() == [[30, 10], [10, 20], [20, 40]]
    assert result.corners.name == "corners from walls.csv"


def test_cluster_order_is_that_of_first_appearance_not_of_the_rows():
    points, labels = _room_points()
    # Move every other point to the end: the first point of each wall stays in wall order.
    first = np.unique(labels, return_index=True)[1]
    moved = np.setdiff1d(np.arange(len(points))[1::2], first)
    order = np.concatenate([np.setdiff1d(np.arange(len(points)), moved), moved])
    result = corners_from_clusters(points[order], labels[order], closed=True)
    assert result.labels.tolist() == [30, 10, 20, 40]
    np.testing.assert_allclose(result.corners.xy, CLUSTER_CORNERS, atol=1e-12)


def test_near_parallel_consecutive_clusters_are_skipped_and_reported():
    # The bottom wall clustered in two pieces (labels 1, 2), then the right wall (3).
    left = _noisy_line([0.0, 0.0], [1.0, 0.0], np.linspace(0.5, 2.5, 5), 0.01)
    right = _noisy_line([0.0, 0.0], [1.0, 0.0], np.linspace(3.5, 5.5, 5), 0.01)
    up = _noisy_line([6.0, 0.0], [0.0, 1.0], np.linspace(0.5, 3.5, 7), 0.01)
    points = np.concatenate([left, right, up])
    labels = np.repeat([1, 2, 3], [len(left), len(right), len(up)])
    result = corners_from_clusters(points, labels)
    assert result.cluster_pairs.tolist() == [[2, 3]]
    np.testing.assert_allclose(result.corners.xy, [[6.0, 0.0]], atol=1e-12)
    assert result.corners.ids.tolist() == ["1"]
    assert result.summary()["skipped"] == [{"clusters": [1, 2], "angle_deg": pytest.approx(0.0)}]


def test_a_closed_pair_of_clusters_gives_one_corner():
    points, labels = _room_points()
    keep = np.isin(labels, [30, 10])
    result = corners_from_clusters(points[keep], labels[keep], closed=True)
    assert result.cluster_pairs.tolist() == [[30, 10]]
    np.testing.assert_allclose(result.corners.xy, [[6.0, 0.0]], atol=1e-12)


def test_corners_from_clusters_does_not_change_its_inputs():
    points, labels = _room_points()
    points_before, labels_before = points.copy(), labels.copy()
    corners_from_clusters(points, labels, closed=True)
    np.testing.assert_array_equal(points, points_before)
    np.testing.assert_array_equal(labels, labels_before)
    assert points.flags.writeable


@pytest.mark.parametrize(
    ("points", "labels", "match"),
    [
        ([[0.0, 0.0], [1.0, 0.0]], [1, 1], "at least 2 clusters"),
        ([[0.0, 0.0], [1.0, 0.0], [5.0, 5.0]], [1, 1, 2], "cluster 2 has fewer than 2"),
        ([[0.0, 0.0], [1.0, 0.0], [5.0, 5.0], [5.0, 5.0]], [1, 1, 7, 7], "cluster 7 has all"),
    ],
)
def test_corners_from_clusters_refuses_clusters_without_support_lines(points, labels, match):
    with pytest.raises(MeasureError, match=match):
        corners_from_clusters(np.array(points), np.array(labels))


def test_corners_from_clusters_refuses_bad_labels():
    points, labels = _room_points()
    with pytest.raises(ValueError):
        corners_from_clusters(points, labels[:-1])
    with pytest.raises(ValueError, match="integers"):
        corners_from_clusters(points, labels + 0.5)


# --------------------------------------------------------------------------------------------
# corners_text


def test_corners_text_known_answer():
    landmarks = Landmarks(ids=[3, 1], xy=[[1.5, -2.0], [-1e-7, 12345.6789014]])
    assert corners_text(landmarks) == "3 1.500000 -2.000000\n1 0.000000 12345.678901\n"


def test_corners_of_segments_round_trip_through_read_landmarks():
    result = corners_from_segments(Segments(ends=ROOM))
    back = read_landmarks(corners_text(result.corners).encode(), name="corners.txt")
    assert back.ids.tolist() == ["1", "2", "3", "4"]
    np.testing.assert_allclose(back.xy, ROOM_CORNERS, atol=5e-7)


# --------------------------------------------------------------------------------------------
# Properties


def _motion(xy, theta, shift, mirror):
    """An isometry of the plane: mirror y (optionally), rotate by theta, shift."""
    xy = np.asarray(xy, dtype=float) * np.array([1.0, -1.0 if mirror else 1.0])
    c, s = np.cos(theta), np.sin(theta)
    return xy @ np.array([[c, s], [-s, c]]) + np.asarray(shift)


coordinate = st.floats(-20.0, 20.0, allow_nan=False, allow_infinity=False)
jitter = st.floats(-0.15, 0.15, allow_nan=False, allow_infinity=False)


@st.composite
def wall_chains(draw):
    """(N, 2, 2) segments along a random polyline, each end jittered: consecutive walls have
    ends within 0.43 m, so they are adjacent at the default tolerance (0.5 m)."""
    n = draw(st.integers(3, 7))
    vertices = np.array(draw(st.lists(st.tuples(coordinate, coordinate), min_size=n, max_size=n)))
    if draw(st.booleans()):
        vertices = np.vstack([vertices, vertices[:1]])  # a closed room
    offsets = np.array(
        draw(
            st.lists(
                st.tuples(jitter, jitter),
                min_size=2 * (len(vertices) - 1),
                max_size=2 * (len(vertices) - 1),
            )
        )
    ).reshape(-1, 2, 2)
    ends = np.stack([vertices[:-1], vertices[1:]], axis=1) + offsets
    return ends


def _robust(ends, tolerance, min_angle_deg):
    """True when no end distance and no angle between two segments is within rounding of the
    thresholds, so that a rigid motion cannot tip a pair over one."""
    flat = ends.reshape(-1, 2)
    distance = np.linalg.norm(flat[:, None] - flat[None], axis=2)
    d = ends[:, 1] - ends[:, 0]
    cross = d[:, None, 0] * d[None, :, 1] - d[:, None, 1] * d[None, :, 0]
    dot = d @ d.T
    angle = np.degrees(np.arctan2(np.abs(cross), np.abs(dot)))
    return (
        np.all(np.linalg.norm(d, axis=1) > 1.0)
        and not np.any(np.abs(distance - tolerance) < 1e-6)
        and not np.any(np.abs(angle - min_angle_deg) < 1e-6)
    )


@settings(deadline=None)
@given(
    ends=wall_chains(),
    theta=st.floats(-np.pi, np.pi),
    shift=st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)),
    mirror=st.booleans(),
)
def test_corners_move_with_the_segments(ends, theta, shift, mirror):
    assume(_robust(ends, 0.5, 20.0))
    result = corners_from_segments(Segments(ends=ends))
    assume(len(result) > 0)
    moved_ends = _motion(ends.reshape(-1, 2), theta, shift, mirror).reshape(-1, 2, 2)
    moved = corners_from_segments(Segments(ends=moved_ends))
    assert moved.segment_pairs.tolist() == result.segment_pairs.tolist()
    np.testing.assert_allclose(
        moved.corners.xy, _motion(result.corners.xy, theta, shift, mirror), atol=1e-8
    )
    np.testing.assert_allclose(moved.angles_deg, result.angles_deg, atol=1e-8)
    # Every corner lies on the support lines of both its segments.
    for side in (0, 1):
        rows = result.segment_pairs[:, side]
        start, d = ends[rows, 0], ends[rows, 1] - ends[rows, 0]
        offset = result.corners.xy - start
        across = (offset[:, 0] * d[:, 1] - offset[:, 1] * d[:, 0]) / np.linalg.norm(d, axis=1)
        np.testing.assert_allclose(across, 0.0, atol=1e-9)


@settings(deadline=None)
@given(
    theta=st.floats(-np.pi, np.pi),
    shift=st.tuples(st.floats(-1e3, 1e3), st.floats(-1e3, 1e3)),
    mirror=st.booleans(),
)
def test_cluster_corners_move_with_the_points(theta, shift, mirror):
    points, labels = _room_points()
    result = corners_from_clusters(_motion(points, theta, shift, mirror), labels, closed=True)
    np.testing.assert_allclose(
        result.corners.xy, _motion(CLUSTER_CORNERS, theta, shift, mirror), atol=1e-8
    )
    np.testing.assert_allclose([line.residual_rms for line in result.lines], 0.01, atol=1e-9)


@given(
    ids=st.lists(st.integers(-(10**12), 10**12), min_size=1, max_size=30, unique=True),
    data=st.data(),
)
def test_corners_text_round_trips_through_read_landmarks(ids, data):
    xy = np.array(
        data.draw(
            st.lists(
                st.tuples(st.floats(-1e6, 1e6), st.floats(-1e6, 1e6)),
                min_size=len(ids),
                max_size=len(ids),
            )
        )
    )
    landmarks = Landmarks(ids=ids, xy=xy)
    back = read_landmarks(corners_text(landmarks).encode(), name="corners.txt")
    assert back.ids.tolist() == [str(i) for i in ids]
    # 6 decimals: at most half a micrometre off, plus the rounding of numbers near 1e6 m.
    np.testing.assert_allclose(back.xy, xy, rtol=0, atol=5e-7 + 1e-9)
