"""What a poseGT and a simulated BS share: jittered timestamps on whole microseconds, and
smooth unit noise."""

from __future__ import annotations

import math

import numpy as np
from scipy.ndimage import gaussian_filter1d

# Sample times jitter by up to this share of the sampling period, as logged timestamps do.
TIMESTAMP_JITTER = 0.1


def unit_noise(rng: np.random.Generator, n: int, dims: int, sigma_samples: float) -> np.ndarray:
    """(n, dims) smooth Gaussian noise, each column of sample mean 0 and sample std 1."""
    white = rng.standard_normal((n, dims))
    smooth = white
    if sigma_samples > 0:
        smooth = gaussian_filter1d(white, sigma_samples, axis=0, mode="reflect")
    smooth = smooth - smooth.mean(axis=0)
    return smooth / smooth.std(axis=0)


def timestamps_us(
    rng: np.random.Generator, start_us: int, phase_s: float, duration_s: float, rate_hz: float
) -> np.ndarray:
    """Integer microseconds of the samples at rate_hz over [phase, duration) from start_us,
    jittered, increasing: an hour at 50 Hz is 180,000 samples."""
    count = max(math.ceil((duration_s - phase_s) * rate_hz - 1e-9), 1)
    nominal = phase_s + np.arange(count) / rate_hz
    jitter = rng.uniform(-TIMESTAMP_JITTER, TIMESTAMP_JITTER, size=count) / rate_hz
    jitter[0] = 0.0
    return start_us + np.round((nominal + jitter) * 1e6).astype(np.int64)


def seconds(microseconds: np.ndarray) -> np.ndarray:
    # An integer count of microseconds divided by 1e6 is the double nearest to the decimal
    # `%.6f` text of it, so timestamps survive a write and a read bit for bit.
    return microseconds / 1e6
