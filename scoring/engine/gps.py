"""How RTK-GPS ground truth is put in a frame and a clock: the portal's way or the toolkit's.

Both keep the same fixes (`$GPGST` latitude and longitude deviations below
`readers.GPS_MAX_STD_M`, each paired with the `$GPGGA` position before it) and project them
to UTM in the zone of the file's first kept fix. They differ in two things, measured on
Bovisa_2008-10-04 with `EKF Monocular.csv` (`rawseeds-score ate`, RT fitted, rigid):

- **the time of a fix.** `PORTAL` stamps it with the Unix time of its `$GPGGA` line (when
  the position was received); `TOOLKIT`, as the RAWSEEDS metrics toolkit (2009) does, with
  that of its `$GPGST` line, 9.4 ms later on average (0.2 to 22 ms). This alone moves the
  ATE mean from 5.61280 m (portal) to 5.61222 m (toolkit).
- **the origin.** `PORTAL` puts it at the file's first kept fix: one fixed frame per dataset,
  so an RT a BS gives (item 15) means the same whatever span its trajectory covers, and the
  stored poseGT is the same for every BS. `TOOLKIT` puts it at the first kept fix inside the
  estimate's time span, so the frame depends on the BS. A fitted RT absorbs the shift (the
  ATE does not change), but the RT's x, y differ: by 0.69 m and 0.30 m on that BS.

The portal keeps `PORTAL` (the stored poseGT, every score); `TOOLKIT` is there to compare
results with figures published with the toolkit (`rawseeds-score ate --gps-convention
toolkit`): fed this construction, the engine gives the toolkit's ATE to 1e-8 m.
"""

from __future__ import annotations

import dataclasses
import enum

import numpy as np

from scoring.engine.data import Trajectory
from scoring.engine.errors import MeasureError


class GPSConvention(enum.Enum):
    """Which clock and origin RTK-GPS ground truth is read in (module docstring)."""

    PORTAL = "portal"  # stamped at $GPGGA; origin at the file's first kept fix
    TOOLKIT = "toolkit"  # stamped at $GPGST; origin at the first kept fix in the estimate's span

    def __str__(self) -> str:
        return self.value


def gps_frame(
    ground_truth: Trajectory, estimate: Trajectory, convention: GPSConvention
) -> Trajectory:
    """The GPS poseGT in `convention`'s frame for scoring `estimate` against it.

    `ground_truth` is read in that convention's clock (`read_gps(..., convention=...)`),
    relative to the file's first kept fix; for `TOOLKIT` its positions are moved so that the
    first fix with `estimate.t[0] <= t <= estimate.t[-1]` is (0, 0). Any other poseGT, and
    every poseGT under `PORTAL`, is returned as it is. A new Trajectory; nothing in place.
    """
    if convention is GPSConvention.PORTAL or ground_truth.kind != "gps":
        return ground_truth
    t = np.asarray(ground_truth.t)
    inside = np.flatnonzero((t >= estimate.t[0]) & (t <= estimate.t[-1]))
    if not inside.size:
        raise MeasureError(
            f"no kept GPS fix lies inside the estimate's time span "
            f"{estimate.t[0]:.6f} … {estimate.t[-1]:.6f}: the toolkit's origin is undefined",
            file=ground_truth.name,
        )
    return dataclasses.replace(ground_truth, xy=ground_truth.xy - ground_truth.xy[inside[0]])
