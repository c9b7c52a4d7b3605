"""The consistency check's default parameters, apart from the check itself: the command
line shows them in its help, and `python -m scoring ate` should not import the check to
build that help."""

from __future__ import annotations

from collections.abc import Mapping

# Sensing ranges of the RAWSEEDS robot's sensor families (catalog keys), metres: how far the
# other robot, a body of about half a metre, would show in that sensor's data. The disk
# ignores walls, so where a sensor reaches far the reliable range is taken, not the maximum.
SENSING_RANGE_M: Mapping[str, float] = {
    # SICK LMS 291: 80 m at most, 30 m on a target of 10% reflectivity (a dark robot body).
    "laser": 30.0,
    # A half-metre body spans ~15 pixels of a 640-pixel, 60-degree image at 20 m.
    "monocular": 20.0,
    "stereo": 20.0,
    "trinocular": 20.0,
    # The catadioptric image spreads 360 degrees over the same sensor: half the distance.
    "omnidirectional": 10.0,
    # Ultrasonic rangers return echoes from a few metres.
    "sonar": 5.0,
}
# A multi-robot dataset serves every BP of its location, so it must hold for the sensor that
# reaches farthest.
DEFAULT_RANGE_M = max(SENSING_RANGE_M.values())
# Long enough to bridge the few-second gaps of the poseGT and a scene seen shortly before the
# other robot passes; short against sessions of half an hour or more.
DEFAULT_WINDOW_S = 10.0
# The region errs by at most two cell diagonals (2.8 m at 1 m) against a 30 m range.
DEFAULT_CELL_M = 1.0

# The shift search of `suggest_shifts`: an hour either side, in steps of a second.
DEFAULT_SEARCH_S = 3600.0
DEFAULT_STEP_S = 1.0
