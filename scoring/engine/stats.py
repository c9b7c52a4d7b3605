"""The statistics block every measure reports.

`vector` is the D4.1 4-vector `[mean, std, mean − 3·std, mean + 3·std]`, with the sample
standard deviation (n − 1) exactly as the RAWSEEDS metrics toolkit computes it. Beside it: the
3-sigma interval of the mean, `mean ∓ 3·std/sqrt(n)` (the form of D4.1's drawings check), and
n, RMSE, median and max, so that scores compare with evo and the TUM scripts.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from scoring.engine.errors import MeasureError

STATS_KEYS = (
    "n",
    "mean",
    "std",
    "ci3_low",
    "ci3_high",
    "ci_mean_low",
    "ci_mean_high",
    "rmse",
    "median",
    "max",
)


@dataclass(frozen=True)
class Stats:
    """Summary of n ≥ 1 values. With n = 1 the spread is undefined: std and intervals are None."""

    n: int
    mean: float
    std: float | None
    ci3_low: float | None
    ci3_high: float | None
    ci_mean_low: float | None
    ci_mean_high: float | None
    rmse: float
    median: float
    max: float

    @property
    def vector(self) -> tuple[float, float | None, float | None, float | None]:
        """The D4.1 vector [mean, std, conf.int.endpoint1 (3σ), conf.int.endpoint2 (3σ)]."""
        return (self.mean, self.std, self.ci3_low, self.ci3_high)

    def to_dict(self) -> dict[str, float | int | None]:
        return asdict(self)


def stats(values: np.ndarray, *, what: str = "values") -> Stats:
    """Stats of a 1-D array of finite values (any unit; the block keeps it)."""
    values = np.asarray(values, dtype=np.float64)
    n = int(values.size)
    if n == 0:
        raise MeasureError(f"no {what} to compute statistics on")
    mean = float(values.mean())
    rmse = float(np.sqrt(np.mean(values**2)))
    median = _median(values)
    maximum = float(values.max())
    if n == 1:
        return Stats(n, mean, None, None, None, None, None, rmse, median, maximum)
    std = float(values.std(ddof=1))
    half = 3.0 * std / math.sqrt(n)
    return Stats(
        n=n,
        mean=mean,
        std=std,
        ci3_low=mean - 3.0 * std,
        ci3_high=mean + 3.0 * std,
        ci_mean_low=mean - half,
        ci_mean_high=mean + half,
        rmse=rmse,
        median=median,
        max=maximum,
    )


def _median(values: np.ndarray) -> float:
    """np.median of finite values, bit for bit (the mean of the two middle values of an even
    count), without np.median's NaN check: that imports numpy.ma, 10 ms of every
    `python -m scoring` process."""
    n = len(values)
    middle = n // 2
    if n % 2:
        return float(np.partition(values, middle)[middle])
    part = np.partition(values, (middle - 1, middle))
    return float((part[middle - 1] + part[middle]) / 2.0)
