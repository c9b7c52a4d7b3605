import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from scoring.engine.align import ScaleMode, fit_corners
from scoring.engine.data import Associations, Landmarks, Origin, id_array
from scoring.engine.errors import MeasureError
from scoring.engine.me import me
from scoring.engine.se2 import rotate
from tests.engine.strategies import rigid

CORNERS = Landmarks(ids=[1, 2, 3], xy=[[0.0, 0.0], [3.0, 0.0], [0.0, 4.0]], origin=Origin("c.txt"))
ASSOCIATIONS = Associations(gt_ids=[1, 2, 3], rec_ids=[10, 20, 30])


def test_hand_computed_normalized_differences():
    features = Landmarks(ids=[30, 10, 20], xy=[[0.0, 4.0], [0.0, 0.0], [3.3, 0.0]])
    result = me(features, CORNERS, ASSOCIATIONS)
    # Pairs (1,2), (1,3), (2,3): D_GT 3, 4, 5; D 3.3, 4, sqrt(3.3² + 4²).
    expected = [0.1, 0.0, (math.sqrt(3.3**2 + 16.0) - 5.0) / 5.0]
    np.testing.assert_allclose(result.normalized_values, expected, atol=1e-12)
    np.testing.assert_array_equal(result.gt_a, ["1", "1", "2"])
    np.testing.assert_array_equal(result.gt_b, ["2", "3", "3"])
    assert result.pairs == 3 and result.scale == 1.0
    assert result.normalized.mean == pytest.approx(sum(expected) / 3)


def test_unknown_scale_is_fitted_from_the_mapping_gt():
    features_xy = 0.25 * rotate(np.array(CORNERS.xy), 1.0) + [7.0, -3.0]
    features = Landmarks(ids=[10, 20, 30], xy=features_xy)
    assert me(features, CORNERS, ASSOCIATIONS).normalized.mean == pytest.approx(-0.75)
    scaled = me(features, CORNERS, ASSOCIATIONS, scale=ScaleMode.UNKNOWN)
    assert scaled.scale == pytest.approx(4.0)
    assert np.abs(scaled.normalized_values).max() < 1e-12


@settings(max_examples=80)
@given(rigid)
def test_me_is_unchanged_by_any_rigid_motion_of_the_features(motion):
    rng = np.random.default_rng(4)
    corners = Landmarks(ids=np.arange(1, 31), xy=rng.uniform(-20, 20, (30, 2)))
    features_xy = np.array(corners.xy) + rng.normal(0, 0.2, (30, 2))
    features = Landmarks(ids=np.arange(101, 131), xy=features_xy)
    associations = Associations(gt_ids=np.arange(1, 31), rec_ids=np.arange(101, 131))
    x, y, theta = motion
    moved = Landmarks(ids=features.ids, xy=rotate(features_xy, theta) + [x, y])
    a, b = me(features, corners, associations), me(moved, corners, associations)
    assert a.pairs == b.pairs == 30 * 29 // 2
    np.testing.assert_allclose(b.normalized_values, a.normalized_values, atol=1e-7)


def test_unknown_feature_id_names_the_association_line():
    features = Landmarks(ids=[10, 20, 31], xy=[[0, 0], [1, 0], [0, 1]], origin=Origin("f.txt"))
    associations = Associations(
        gt_ids=[1, 2, 3], rec_ids=[10, 20, 30], origin=Origin("a.txt", lambda row: row + 2)
    )
    with pytest.raises(MeasureError) as error:
        me(features, CORNERS, associations)
    assert str(error.value) == "a.txt:4: rec_id 30 is not in f.txt"


def test_me_needs_two_associations():
    with pytest.raises(MeasureError, match="at least 2 associations"):
        me(CORNERS, CORNERS, Associations(gt_ids=[1], rec_ids=[1]))


def test_coincident_corners_are_refused():
    corners = Landmarks(ids=[1, 2], xy=[[1.0, 1.0], [1.0, 1.0]])
    with pytest.raises(MeasureError, match="coincide"):
        me(corners, corners, Associations(gt_ids=[1, 2], rec_ids=[1, 2]))


_TOKEN = st.text(
    alphabet="abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-.:/éß",
    min_size=1,
    max_size=8,
)


@settings(max_examples=60, deadline=None)
@given(data=st.data(), n=st.integers(min_value=2, max_value=40), scale=st.sampled_from(ScaleMode))
def test_me_and_the_rt_fit_with_token_ids_equal_them_with_numbers(data, n, scale):
    """Renaming every corner and feature id to a token changes nothing but the ids."""
    seed = data.draw(st.integers(min_value=0, max_value=2**32 - 1))
    rng = np.random.default_rng(seed)
    corner_xy = rng.uniform(-50, 50, size=(n + 3, 2))
    feature_xy = rotate(corner_xy[:n], 0.3) * 1.1 + [2.0, -1.0] + rng.normal(0, 0.05, (n, 2))
    corner_ids = np.arange(1, n + 4)
    feature_ids = 1000 + rng.permutation(n)
    numeric = (
        Landmarks(ids=feature_ids, xy=feature_xy),
        Landmarks(ids=corner_ids, xy=corner_xy),
        Associations(gt_ids=corner_ids[:n], rec_ids=feature_ids),
    )
    drawn = data.draw(st.lists(_TOKEN, min_size=2 * n + 3, max_size=2 * n + 3, unique_by=canonical))
    tokens = [canonical(token) for token in drawn]  # `007` is the id `7`
    corner_name = dict(zip(corner_ids.astype(str), tokens[: n + 3], strict=True))
    feature_name = dict(zip(feature_ids.astype(str), tokens[n + 3 :], strict=True))
    renamed = (
        Landmarks(ids=[feature_name[str(i)] for i in feature_ids], xy=feature_xy),
        Landmarks(ids=[corner_name[str(i)] for i in corner_ids], xy=corner_xy),
        Associations(
            gt_ids=[corner_name[str(i)] for i in corner_ids[:n]],
            rec_ids=[feature_name[str(i)] for i in feature_ids],
        ),
    )
    expected, got = me(*numeric, scale=scale), me(*renamed, scale=scale)
    assert got.summary() == expected.summary()
    np.testing.assert_array_equal(got.normalized_values, expected.normalized_values)
    assert got.gt_a.tolist() == [corner_name[i] for i in expected.gt_a.tolist()]
    assert got.gt_b.tolist() == [corner_name[i] for i in expected.gt_b.tolist()]
    fit, fit_renamed = fit_corners(*numeric, scale=scale), fit_corners(*renamed, scale=scale)
    assert fit_renamed.to_dict() == fit.to_dict()


def canonical(token: str) -> str:
    return str(id_array([token])[0])


def test_a_large_me_keeps_its_pairs_figures_and_makes_their_ids_when_asked():
    """At n associations ME has n(n−1)/2 pairs: their text ids (two gathers of strings) were
    most of its memory and a sixth of its time, and the score needs none of them."""
    import tracemalloc

    n = 1000
    rng = np.random.default_rng(5)
    xy = rng.uniform(0.0, 50.0, size=(n, 2))
    ids = [f"corner{i}" for i in range(n)]
    corners = Landmarks(ids=ids, xy=xy)
    features = Landmarks(ids=[f"f{i}" for i in range(n)], xy=xy + rng.normal(0, 0.01, (n, 2)))
    associations = Associations(gt_ids=ids, rec_ids=[f"f{i}" for i in range(n)])
    tracemalloc.start()
    try:
        result = me(features, corners, associations)
        kept, _ = tracemalloc.get_traced_memory()
    finally:
        tracemalloc.stop()
    pairs = n * (n - 1) // 2
    assert result.pairs == pairs
    assert kept < 1.2 * 3 * pairs * 8  # d_gt, d and normalized: float64 a pair each
    a, b = np.triu_indices(n, k=1)
    np.testing.assert_array_equal(result.gt_a, np.array(ids)[a])
    np.testing.assert_array_equal(result.gt_b, np.array(ids)[b])
    assert result.gt_a is result.gt_a and not result.gt_a.flags.writeable
