import numpy as np
import pytest

from scoring.engine.data import RecLog
from scoring.engine.errors import MeasureError
from scoring.engine.rec import Shape, rec


@pytest.mark.parametrize(
    ("exponent", "shape"),
    [(0.5, Shape.SUB_LINEAR), (1.0, Shape.LINEAR), (2.0, Shape.SUPER_LINEAR)],
)
def test_growth_exponent_and_shape_of_power_laws(exponent, shape):
    t = np.arange(1.0, 601.0)
    result = rec(RecLog(t=t, running_time=0.02 * t**exponent))
    assert result.growth_exponent == pytest.approx(exponent)
    assert result.growth_coefficient == pytest.approx(0.02)
    assert result.shape is shape
    assert result.total_s == pytest.approx(0.02 * 600.0**exponent)
    assert result.realtime_factor == pytest.approx(0.02 * 600.0**exponent / 600.0)


def test_hand_computed_totals_and_zero_start():
    result = rec(RecLog(t=[0.0, 1.0, 2.0, 4.0], running_time=[0.0, 0.5, 1.0, 2.0]))
    assert result.total_s == 2.0
    assert result.realtime_factor == 0.5
    assert result.points_fitted == 3  # t = 0 has no logarithm
    assert result.growth_exponent == pytest.approx(1.0)
    assert result.summary()["shape"] == "linear"
    np.testing.assert_allclose(result.fitted([1.0, 4.0]), [0.5, 2.0])


def test_rec_needs_two_positive_points():
    with pytest.raises(MeasureError, match="at least 2"):
        rec(RecLog(t=[0.0, 1.0], running_time=[0.0, 0.0]))
