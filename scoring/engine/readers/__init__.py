"""Readers for every file format the portal accepts (DESIGN.md, "File formats").

All plain-text formats share one grammar: one record per line; fields separated by commas
and/or white space (runs of spaces, trailing spaces and one trailing comma are fine); `#`
starts a comment; one header line of names is allowed before the data. Numbers are decimal
floats. Anything else is refused with a `FormatError` naming the file, the line and the reason.

Parsing runs in numpy array operations over a plain file's bytes (`fast`), or else in numpy's
C reader; the line-by-line Python scan only runs once a file is known to be bad, to say
exactly where.

`layouts` (formats and their columns), `text` (bytes to text, and a line's tokens), `table`
(the shared grammar), `formats` (one reader a format), `detect` (formats told by content),
`blocks` (a large trajectory checked a block at a time), `fast` (the plain case, vectorised).
"""

from scoring.engine.readers.blocks import (
    CHECK_BLOCK_BYTES,
    CheckedTrajectory,
    check_estimate_file,
)
from scoring.engine.readers.detect import (
    detect_format,
    read,
    read_estimate,
    read_ground_truth,
)
from scoring.engine.readers.formats import (
    read_associations,
    read_corners,
    read_features,
    read_gps,
    read_groundtruth,
    read_landmarks,
    read_rec,
    read_relations,
    read_segments,
    read_trajectory,
    read_tum,
)
from scoring.engine.readers.layouts import (
    ASSOCIATIONS_LAYOUT,
    ESTIMATE_FORMATS,
    GPS_MAX_STD_M,
    GROUND_TRUTH_FORMATS,
    GROUNDTRUTH_LAYOUT,
    KIDNAPS_LAYOUT,
    LANDMARKS_LAYOUT,
    LAYOUTS,
    MAX_LINE_BYTES,
    QUATERNION_NORM_TOLERANCE,
    REC_LAYOUT,
    REC_MAX_FIRST_TIMESTAMP_S,
    REC_SPAN_TOLERANCE_S,
    RELATIONS_LAYOUT,
    SEGMENTS_LAYOUTS,
    TRAJECTORY_LAYOUT,
    TUM_LAYOUT,
    UNIX_TIME_RANGE_S,
    Format,
    Layout,
    Source,
    expected_columns,
)
from scoring.engine.readers.table import (
    Table,
    read_table,
)

__all__ = [
    "ASSOCIATIONS_LAYOUT",
    "CHECK_BLOCK_BYTES",
    "ESTIMATE_FORMATS",
    "GPS_MAX_STD_M",
    "GROUNDTRUTH_LAYOUT",
    "GROUND_TRUTH_FORMATS",
    "KIDNAPS_LAYOUT",
    "LANDMARKS_LAYOUT",
    "LAYOUTS",
    "MAX_LINE_BYTES",
    "QUATERNION_NORM_TOLERANCE",
    "REC_LAYOUT",
    "REC_MAX_FIRST_TIMESTAMP_S",
    "REC_SPAN_TOLERANCE_S",
    "RELATIONS_LAYOUT",
    "SEGMENTS_LAYOUTS",
    "TRAJECTORY_LAYOUT",
    "TUM_LAYOUT",
    "UNIX_TIME_RANGE_S",
    "CheckedTrajectory",
    "Format",
    "Layout",
    "Source",
    "Table",
    "check_estimate_file",
    "detect_format",
    "expected_columns",
    "read",
    "read_associations",
    "read_corners",
    "read_estimate",
    "read_features",
    "read_gps",
    "read_ground_truth",
    "read_groundtruth",
    "read_landmarks",
    "read_rec",
    "read_relations",
    "read_segments",
    "read_table",
    "read_trajectory",
    "read_tum",
]
