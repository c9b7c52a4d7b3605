import math

import numpy as np
import pytest

from scoring.engine.errors import MeasureError
from scoring.engine.stats import STATS_KEYS, stats


def test_hand_computed_block():
    s = stats(np.array([1.0, 2.0, 3.0, 4.0]))
    std = math.sqrt(5.0 / 3.0)  # sample std, n − 1
    assert s.n == 4
    assert s.mean == pytest.approx(2.5)
    assert s.std == pytest.approx(std)
    assert (s.ci3_low, s.ci3_high) == pytest.approx((2.5 - 3 * std, 2.5 + 3 * std))
    assert (s.ci_mean_low, s.ci_mean_high) == pytest.approx((2.5 - 1.5 * std, 2.5 + 1.5 * std))
    assert s.rmse == pytest.approx(math.sqrt(30.0 / 4.0))
    assert s.median == pytest.approx(2.5)
    assert s.max == 4.0
    assert s.vector == pytest.approx((2.5, std, 2.5 - 3 * std, 2.5 + 3 * std))
    assert tuple(s.to_dict()) == STATS_KEYS


def test_interval_of_the_mean_has_the_form_of_d41_drawings_check():
    # D4.1: 30 measurements, mean 0.55 mm, sigma 90.34 mm, 95% interval [-31.78, 32.88].
    # That interval is mean ∓ 1.96·sigma/sqrt(n); our block reports the 3-sigma one of the
    # same form, so rescaling its half-width by 1.96/3 must give D4.1's numbers.
    z = np.linspace(-1.0, 1.0, 30)
    z = (z - z.mean()) / z.std(ddof=1)
    s = stats(0.55 + 90.34 * z)
    assert s.std == pytest.approx(90.34)
    half_95 = (s.ci_mean_high - s.mean) * 1.96 / 3.0
    assert round(s.mean - half_95, 2) == -31.78
    assert round(s.mean + half_95, 2) == 32.88


def test_single_value_has_no_spread():
    s = stats(np.array([0.3]))
    assert s.n == 1 and s.mean == 0.3 and s.max == 0.3
    assert s.std is None and s.ci3_low is None and s.ci_mean_high is None


def test_no_values_is_a_measure_error():
    with pytest.raises(MeasureError, match="no translation errors"):
        stats(np.array([]), what="translation errors")
