"""Synthetic RAWSEEDS-like data: a building, its poseGT, Benchmark Solutions, and their files.

Everything here is deterministic: each generator takes a `seed` and draws from
`np.random.default_rng(seed)` only, so a test, `benchmarks/scoring.py` and the portal's demo
benchmark all get the same data from the same seed, on any machine.

The pieces, in the order a dataset is built:

- `FloorPlan` and `floor_plan_corners`: a building of parallel corridors with rectangular rooms
  on both sides, joined at both ends by a hall; its corners are the mappingGT.
- `ground_truth_path`: a smooth robot path through the plan's corridors (laps of a closed loop,
  each a little different), sampled like a poseGT; optionally with gaps (`cut_gaps`) like the
  indoor GROUNDTRUTH files have.
- `simulated_estimate`: a BS trajectory in its own frame (first pose at 0, 0, 0), sampled at its
  own rate, with the true RT, for three kinds of algorithm (`EstimateKind`).
- `features_for`: a BS map (features and associations) for a corner list and an RT.
- `rec_log`: a REC running-time log with a known growth exponent.
- Writers for every file format the readers accept, fast enough for a one-hour dataset, and
  `generate_dataset`, which writes a whole dataset into a folder.

The true answers (RT, scale, noise levels) are returned beside the data so that tests can check
the measures against them. Lengths are metres, angles radians, times seconds.

The modules, one job each: `plan` (the building), `paths` (the poseGT and its gaps),
`estimates` (simulated BS trajectories), `maps` (a BS map), `rec` (a REC log), `writers`
(the file formats), `dataset` (a whole dataset); `sampling` holds what paths and estimates
share (timestamps, smooth noise). Everything is importable from here.
"""

from scoring.engine.synthetic.dataset import DatasetFiles, generate_dataset
from scoring.engine.synthetic.estimates import (
    DR_HEADING_BIAS_RAD_PER_M,
    DR_SCALE_ERROR,
    ESTIMATE_NOISE,
    MONOCULAR_SCALE_RANGE,
    NOISE_BOUND,
    NOISE_CORRELATION_S,
    NOISE_TAPER_S,
    EstimateKind,
    NoiseModel,
    SimulatedEstimate,
    simulated_estimate,
)
from scoring.engine.synthetic.maps import FEATURE_ID_BASE, features_for
from scoring.engine.synthetic.paths import (
    CORNER_SMOOTHING_M,
    CRUISE_SPEED_MS,
    DEFAULT_START_TIME,
    GAP_SHARE,
    MAX_SPEED_MS,
    MIN_SPEED_MS,
    PATH_STEP_M,
    TURN_SLOWDOWN_M,
    U_TURN_RADIUS_M,
    cut_gaps,
    ground_truth_path,
)
from scoring.engine.synthetic.plan import DEFAULT_PLAN, FloorPlan, floor_plan_corners
from scoring.engine.synthetic.rec import rec_log
from scoring.engine.synthetic.sampling import TIMESTAMP_JITTER
from scoring.engine.synthetic.writers import (
    DEFAULT_GT_STD,
    PathLike,
    write_associations,
    write_groundtruth_csv,
    write_landmarks,
    write_rec,
    write_relations,
    write_trajectory,
    write_tum,
)

__all__ = [
    "CORNER_SMOOTHING_M",
    "CRUISE_SPEED_MS",
    "DEFAULT_GT_STD",
    "DEFAULT_PLAN",
    "DEFAULT_START_TIME",
    "DR_HEADING_BIAS_RAD_PER_M",
    "DR_SCALE_ERROR",
    "ESTIMATE_NOISE",
    "FEATURE_ID_BASE",
    "GAP_SHARE",
    "MAX_SPEED_MS",
    "MIN_SPEED_MS",
    "MONOCULAR_SCALE_RANGE",
    "NOISE_BOUND",
    "NOISE_CORRELATION_S",
    "NOISE_TAPER_S",
    "PATH_STEP_M",
    "TIMESTAMP_JITTER",
    "TURN_SLOWDOWN_M",
    "U_TURN_RADIUS_M",
    "DatasetFiles",
    "EstimateKind",
    "FloorPlan",
    "NoiseModel",
    "PathLike",
    "SimulatedEstimate",
    "cut_gaps",
    "features_for",
    "floor_plan_corners",
    "generate_dataset",
    "ground_truth_path",
    "rec_log",
    "simulated_estimate",
    "write_associations",
    "write_groundtruth_csv",
    "write_landmarks",
    "write_rec",
    "write_relations",
    "write_trajectory",
    "write_tum",
]
