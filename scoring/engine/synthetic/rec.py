"""A simulated REC log: running times with a known growth exponent."""

from __future__ import annotations

import math

import numpy as np

from scoring.engine.data import Origin, RecLog


def rec_log(
    duration_s: float,
    *,
    exponent: float = 1.0,
    realtime_factor: float = 0.5,
    seed: int | None = None,
    jitter: float = 0.2,
) -> RecLog:
    """A REC log: one line per second t = 1..floor(duration_s) of running_time = a·t^exponent,
    with `a` such that the last running time is realtime_factor·t_last.

    seed: None gives the exact curve; a seed jitters each second's increment by up to ±jitter
    of itself (the total stays as set, the log non-decreasing).
    """
    if duration_s < 2 or exponent <= 0 or realtime_factor <= 0:
        raise ValueError("need duration_s >= 2 and a positive exponent and realtime_factor")
    t = np.arange(1.0, math.floor(duration_s) + 1.0)
    total = realtime_factor * t[-1]
    running = total * (t / t[-1]) ** exponent
    if seed is not None:
        rng = np.random.default_rng(seed)
        increments = np.diff(running, prepend=0.0) * rng.uniform(1 - jitter, 1 + jitter, len(t))
        running = np.cumsum(increments) * total / increments.sum()
    return RecLog(t=t, running_time=running, origin=Origin(name=f"synthetic REC (b={exponent})"))
