"""The RAWSEEDS scoring engine: every D4.1 measure as a pure numeric library.

numpy and scipy (and pyproj for RTK-GPS ground truth) only; never Django. The portal's
workers and `python -m scoring` call the same functions, so a researcher scoring offline gets
the server's numbers. Results are frozen dataclasses, options are enums, inputs are never
changed in place.
"""

from scoring.engine.align import (
    RT,
    Fit,
    RTSource,
    ScaleMode,
    fit_corners,
    fit_points,
    fit_trajectory,
)
from scoring.engine.ate import ATEResult, ate
from scoring.engine.data import (
    Associations,
    Landmarks,
    Origin,
    RecLog,
    Relations,
    Segments,
    Trajectory,
)
from scoring.engine.errors import FormatError, MeasureError, ScoringError
from scoring.engine.gps import GPSConvention, gps_frame
from scoring.engine.me import MEResult, me
from scoring.engine.rec import RECResult, Shape, rec
from scoring.engine.rpe import RPEResult, relations_from_ground_truth, rpe
from scoring.engine.sle import LocalizationRun, SLEResult, sle
from scoring.engine.stats import Stats, stats

# Stored with every score: a score computed by another engine version is another score.
ENGINE_VERSION = "1.0.0"

# No logger, so no `import logging` (8 ms of every `python -m scoring ate`): the engine
# reports through its results and exceptions only.

# The map helpers need scipy.spatial, whose import costs a quarter of a second: every
# `python -m scoring ate` would pay it. They load on first use instead.
_MAP_HELPERS = ("corners_from_clusters", "corners_from_segments", "fit_line", "intersect_lines")


def __getattr__(name: str) -> object:
    if name in _MAP_HELPERS:
        from scoring.engine import maps

        return getattr(maps, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


__all__ = [
    "ENGINE_VERSION",
    "RT",
    "ATEResult",
    "Associations",
    "Fit",
    "FormatError",
    "GPSConvention",
    "Landmarks",
    "LocalizationRun",
    "MEResult",
    "MeasureError",
    "Origin",
    "RECResult",
    "RPEResult",
    "RTSource",
    "RecLog",
    "Relations",
    "SLEResult",
    "ScaleMode",
    "ScoringError",
    "Segments",
    "Shape",
    "Stats",
    "Trajectory",
    "ate",
    "corners_from_clusters",
    "corners_from_segments",
    "fit_corners",
    "fit_line",
    "fit_points",
    "fit_trajectory",
    "gps_frame",
    "intersect_lines",
    "me",
    "rec",
    "relations_from_ground_truth",
    "rpe",
    "sle",
    "stats",
]
