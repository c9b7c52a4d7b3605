"""What each format is: the `Format` enum, the column layouts messages name, and the bounds
and tolerances every reader shares."""

from __future__ import annotations

import enum
import os
from dataclasses import dataclass
from typing import BinaryIO

Source = str | os.PathLike[str] | bytes | BinaryIO


# RTK-GPS fixes are kept when both horizontal standard deviations of $GPGST are below this,
# as the RAWSEEDS metrics toolkit does (metres).
GPS_MAX_STD_M = 0.2
# REC timestamps count from the dataset's start (D4.1); a first timestamp beyond this many
# seconds is Unix time, accepted only inside the dataset's span (and converted).
REC_MAX_FIRST_TIMESTAMP_S = 1.0e6
# REC has a line once a second: its last may fall up to a second past the poseGT's last.
REC_SPAN_TOLERANCE_S = 1.0
# No record of any format comes near this many bytes: a longer line is refused before numpy
# parses it (a 100 MB line would otherwise become a 10-million-column row).
MAX_LINE_BYTES = 65536
# A TUM quaternion must be unit within this tolerance.
QUATERNION_NORM_TOLERANCE = 1e-3
# Unix seconds of a RAWSEEDS-era recording lie between 1973 and 2286: a column of such values
# that strictly increases is a timestamp column wherever it stands.
UNIX_TIME_RANGE_S = (1.0e8, 1.0e10)


class Format(enum.Enum):
    """File formats the engine reads. AUTO detects by content, never by file name."""

    AUTO = "auto"
    TRAJECTORY = "trajectory"  # t x y theta (BS item 13, SLE runs, GT-extended)
    GROUNDTRUTH = "groundtruth"  # RAWSEEDS SESSION-GROUNDTRUTH.csv: t x y theta + 3x3 covariance
    GPS = "gps"  # RAWSEEDS SESSION-GPS.csv: NMEA $GPGGA / $GPGST with Unix timestamps
    TUM = "tum"  # t x y z qx qy qz qw
    RELATIONS = "relations"  # t1 t2 x y z roll pitch yaw
    LANDMARKS = "landmarks"  # id x y (features, corners)
    ASSOCIATIONS = "associations"  # gt_id rec_id
    REC = "rec"  # t running_time
    SEGMENTS = "segments"  # x1 y1 x2 y2 or x1 y1 z1 x2 y2 z2

    def __str__(self) -> str:
        return self.value


GROUND_TRUTH_FORMATS = (Format.TRAJECTORY, Format.GROUNDTRUTH, Format.GPS, Format.TUM)
ESTIMATE_FORMATS = (Format.TRAJECTORY, Format.TUM)


@dataclass(frozen=True)
class Layout:
    """The columns of a file layout, named as a user of that file knows them: error messages
    say what was expected in these terms, never in the format detector's."""

    names: tuple[str, ...]
    summary: str | None = None  # how a message lists the columns when there are many
    label: str | None = None  # the layout's name when an item takes several (`TUM`)

    def __len__(self) -> int:
        return len(self.names)

    def columns(self) -> str:
        listed = self.summary or ", ".join(self.names)
        return f"{self.label}: {listed}" if self.label else listed


_COVARIANCE = tuple(f"cov_{a}_{b}" for a in ("x", "y", "theta") for b in ("x", "y", "theta"))
TRAJECTORY_LAYOUT = Layout(("timestamp", "x", "y", "theta"))
GROUNDTRUTH_LAYOUT = Layout(
    ("timestamp", "x", "y", "theta", *_COVARIANCE),
    summary="timestamp, x, y, theta, then the 3x3 covariance of (x, y, theta) row by row",
    label="RAWSEEDS GROUNDTRUTH",
)
TUM_LAYOUT = Layout(("timestamp", "x", "y", "z", "qx", "qy", "qz", "qw"), label="TUM")
RELATIONS_LAYOUT = Layout(("t1", "t2", "x", "y", "z", "roll", "pitch", "yaw"))
LANDMARKS_LAYOUT = Layout(("id", "x", "y"))
ASSOCIATIONS_LAYOUT = Layout(("gt_id", "rec_id"))
REC_LAYOUT = Layout(("timestamp", "running_time"))
SEGMENTS_LAYOUTS = (
    Layout(("x1", "y1", "x2", "y2")),
    Layout(("x1", "y1", "z1", "x2", "y2", "z2"), label="3D"),
)
KIDNAPS_LAYOUT = Layout(("kidnap_timestamp",))
LAYOUTS: dict[Format, tuple[Layout, ...]] = {
    Format.TRAJECTORY: (TRAJECTORY_LAYOUT,),
    Format.GROUNDTRUTH: (GROUNDTRUTH_LAYOUT,),
    Format.TUM: (TUM_LAYOUT,),
    Format.RELATIONS: (RELATIONS_LAYOUT,),
    Format.LANDMARKS: (LANDMARKS_LAYOUT,),
    Format.ASSOCIATIONS: (ASSOCIATIONS_LAYOUT,),
    Format.REC: (REC_LAYOUT,),
    Format.SEGMENTS: SEGMENTS_LAYOUTS,
}


def expected_columns(layouts: tuple[Layout, ...]) -> str:
    """`4 columns (timestamp, x, y, theta) or 8 (TUM: timestamp, x, ...)`."""
    parts = []
    for index, layout in enumerate(layouts):
        count = len(layout)
        unit = f" column{'s' if count != 1 else ''}" if index == 0 else ""
        parts.append(f"{count}{unit} ({layout.columns()})")
    return " or ".join(parts)
