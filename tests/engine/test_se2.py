import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from scoring.engine.se2 import compose, inverse, relative, rotate, wrap
from tests.engine.strategies import angle, finite, rigid


def test_wrap_keeps_pi_and_maps_minus_pi_to_pi():
    assert wrap(np.pi) == np.pi
    assert wrap(-np.pi) == np.pi
    assert np.isclose(wrap(3 * np.pi / 2), -np.pi / 2)
    assert np.isclose(wrap(-3 * np.pi / 2), np.pi / 2)
    assert wrap(0.0) == 0.0


@given(st.floats(min_value=-1e4, max_value=1e4, allow_nan=False))
def test_wrap_lands_in_half_open_interval_and_keeps_direction(a):
    w = wrap(a)
    assert -np.pi < w <= np.pi
    assert np.isclose(np.cos(w), np.cos(a), atol=1e-9)
    assert np.isclose(np.sin(w), np.sin(a), atol=1e-9)


def test_compose_hand_computed():
    a = np.array([1.0, 2.0, np.pi / 2])
    b = np.array([1.0, 0.0, np.pi / 2])
    # b is one metre ahead of a: a faces +y, so ahead is +y.
    np.testing.assert_allclose(compose(a, b), [1.0, 3.0, np.pi], atol=1e-12)


def test_inverse_and_relative_hand_computed():
    a = np.array([2.0, 0.0, np.pi / 2])
    np.testing.assert_allclose(inverse(a), [0.0, 2.0, -np.pi / 2], atol=1e-12)
    b = np.array([2.0, 3.0, np.pi / 2])
    # From a (facing +y) to b: 3 m straight ahead, no turn.
    np.testing.assert_allclose(relative(a, b), [3.0, 0.0, 0.0], atol=1e-12)


@settings(max_examples=200)
@given(rigid, rigid)
def test_relative_undoes_compose(a, b):
    a, b = np.array(a), np.array(b)
    back = compose(a, relative(a, b))
    np.testing.assert_allclose(back[:2], b[:2], atol=1e-8)
    assert np.isclose(wrap(back[2] - b[2]), 0.0, atol=1e-9)


@given(rigid)
def test_inverse_composes_to_identity(a):
    identity = compose(np.array(a), inverse(np.array(a)))
    np.testing.assert_allclose(identity, [0.0, 0.0, 0.0], atol=1e-8)


def test_arrays_broadcast_and_inputs_stay_unchanged():
    a = np.array([[0.0, 0.0, 0.0], [1.0, 1.0, np.pi]])
    b = np.array([[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]])
    a_copy, b_copy = a.copy(), b.copy()
    out = compose(a, b)
    np.testing.assert_allclose(out, [[1.0, 0.0, 0.0], [0.0, 1.0, np.pi]], atol=1e-12)
    np.testing.assert_array_equal(a, a_copy)
    np.testing.assert_array_equal(b, b_copy)


@given(finite, finite, angle)
def test_rotate_keeps_length(x, y, theta):
    out = rotate(np.array([[x, y]]), theta)
    assert np.isclose(np.hypot(*out[0]), np.hypot(x, y), rtol=1e-12, atol=1e-9)
