"""REC, the Rough Estimate of Complexity (D4.1; mandatory).

The BS gives its running time once per second of the dataset, timestamps counting from the
dataset's start (a log in the dataset's Unix time is converted by `readers.read_rec`).
Reported: the total running time, the real-time factor (last running time over last
timestamp: below 1 the algorithm kept up with the data), the growth exponent b of
running_time ≈ a·t^b (least squares on log-log, over the points where both are positive) and
its qualitative shape, which is what D4.1 asks to compare across machines.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

import numpy as np

from scoring.engine.data import RecLog
from scoring.engine.errors import MeasureError

# b within this distance of 1 reads as linear growth; the band absorbs start-up costs and
# timer noise that bend a linear algorithm's log-log line a little.
LINEAR_BAND = 0.1


class Shape(enum.Enum):
    SUB_LINEAR = "sub-linear"
    LINEAR = "linear"
    SUPER_LINEAR = "super-linear"

    @classmethod
    def of(cls, exponent: float) -> Shape:
        if exponent < 1.0 - LINEAR_BAND:
            return cls.SUB_LINEAR
        if exponent > 1.0 + LINEAR_BAND:
            return cls.SUPER_LINEAR
        return cls.LINEAR


@dataclass(frozen=True, eq=False)
class RECResult:
    """REC of one running-time log; t and running_time are the log's (N,) arrays, seconds."""

    total_s: float
    realtime_factor: float
    growth_exponent: float
    growth_coefficient: float
    shape: Shape
    points_fitted: int
    t: np.ndarray
    running_time: np.ndarray
    dataset_start: float | None = None  # subtracted from the log's Unix timestamps (RecLog)

    def summary(self) -> dict[str, object]:
        """The JSON `python -m scoring rec` prints."""
        summary: dict[str, object] = {
            "total_s": self.total_s,
            "realtime_factor": self.realtime_factor,
            "growth_exponent": self.growth_exponent,
            "growth_coefficient": self.growth_coefficient,
            "shape": self.shape.value,
            "points_fitted": self.points_fitted,
        }
        if self.dataset_start is not None:
            summary["dataset_start"] = self.dataset_start
        return summary

    def fitted(self, t: np.ndarray) -> np.ndarray:
        """The fitted growth a·t^b at t (s), for plotting beside the log."""
        return self.growth_coefficient * np.asarray(t, dtype=np.float64) ** self.growth_exponent


def rec(log: RecLog) -> RECResult:
    positive = (log.t > 0) & (log.running_time > 0)
    if np.count_nonzero(positive) < 2 or np.ptp(log.t[positive]) == 0:
        raise MeasureError(
            "REC needs at least 2 lines with a positive timestamp and running time",
            file=log.name,
        )
    log_t = np.log(log.t[positive])
    log_r = np.log(log.running_time[positive])
    exponent, intercept = np.polyfit(log_t, log_r, 1)
    last_t = float(log.t[-1])
    if last_t <= 0:
        raise MeasureError("the last timestamp must be positive", file=log.name)
    total = float(log.running_time[-1])
    return RECResult(
        total_s=total,
        realtime_factor=total / last_t,
        growth_exponent=float(exponent),
        growth_coefficient=float(np.exp(intercept)),
        shape=Shape.of(float(exponent)),
        points_fitted=int(np.count_nonzero(positive)),
        t=log.t,
        running_time=log.running_time,
        dataset_start=log.dataset_start,
    )
