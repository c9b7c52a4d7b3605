"""The RAWSEEDS catalog itself: 2 locations, 11 sessions, 11 BPs (loaded by data migrations).

Session names come from ../shared/data/rawseeds/README.md. Environment types follow the
RAWSEEDS site's description of the sessions (Bicocca indoor; Bovisa outdoor and mixed);
curators correct details in the admin. Durations are unknown here and left empty.
"""

SENSOR_STREAMS = [
    # key, name, always available to every BP (D4.1: IMU and odometry)
    ("laser", "laser scanners (SICK, Hokuyo)", False),
    ("monocular", "monocular camera", False),
    ("stereo", "stereo camera", False),
    ("trinocular", "trinocular camera", False),
    ("omnidirectional", "omnidirectional camera", False),
    ("sonar", "sonar belt", False),
    ("gps", "RTK-GPS receiver", False),
    ("odometry", "wheel odometry", True),
    ("imu", "inertial measurement unit", True),
]

LOCATIONS = [
    ("bicocca", "Bicocca", "Università di Milano-Bicocca, indoor: offices, corridors, halls."),
    ("bovisa", "Bovisa", "Politecnico di Milano, Bovisa campus: outdoor and mixed areas."),
]

_ONBOARD = [
    "laser",
    "monocular",
    "stereo",
    "trinocular",
    "omnidirectional",
    "sonar",
    "odometry",
    "imu",
]

DATASETS = [
    # session name, location, environment, poseGT sources
    ("Bicocca_2009-02-25a", "bicocca", "indoor", ["groundtruth", "extended"]),
    ("Bicocca_2009-02-25b", "bicocca", "indoor", ["groundtruth", "extended"]),
    ("Bicocca_2009-02-26a", "bicocca", "indoor", ["groundtruth", "extended"]),
    ("Bicocca_2009-02-26b", "bicocca", "indoor", ["groundtruth", "extended"]),
    ("Bicocca_2009-02-27a", "bicocca", "indoor", ["groundtruth", "extended"]),
    ("Bovisa_2008-09-01", "bovisa", "outdoor", ["gps"]),
    ("Bovisa_2008-10-04", "bovisa", "outdoor", ["gps"]),
    ("Bovisa_2008-10-06", "bovisa", "mixed", ["gps"]),
    ("Bovisa_2008-10-07", "bovisa", "mixed", ["gps"]),
    ("Bovisa_2008-10-11a", "bovisa", "outdoor", ["gps"]),
    ("Bovisa_2008-10-11b", "bovisa", "mixed", ["gps"]),
]


def dataset_streams(location: str) -> list[str]:
    return _ONBOARD + (["gps"] if location == "bovisa" else [])


BENCHMARK_PROBLEMS = [
    # key, name, sensor streams besides IMU and odometry, "more than one sensor", description
    (
        "laser",
        "Laser SLAM",
        ["laser"],
        False,
        "SLAM from the laser scanner streams: accurate, long range, expensive and bulky.",
    ),
    (
        "monocular",
        "Monocular SLAM",
        ["monocular"],
        False,
        "SLAM from a single perspective low-cost camera; the scale is not observable.",
    ),
    (
        "stereo",
        "Stereo SLAM",
        ["stereo"],
        False,
        "SLAM from stereo vision: segments or points, 2D or 3D.",
    ),
    (
        "trinocular",
        "Trinocular SLAM",
        ["trinocular"],
        False,
        "SLAM from trinocular stereo vision: the third camera simplifies stereo matching.",
    ),
    (
        "omnidirectional",
        "Omnidirectional vision SLAM",
        ["omnidirectional"],
        False,
        "SLAM from an omnidirectional camera; 3D comes from the parallax of the motion.",
    ),
    ("sonar", "Sonar SLAM", ["sonar"], False, "SLAM from the sonar sensors."),
    (
        "multisensor",
        "Multisensor SLAM",
        [],
        True,
        "SLAM from more than one sensor stream at the same time: reliability and accuracy of "
        "complex sensor suites.",
    ),
]

# D4.1's further single-robot BPs ("Further BPs"): mapping (offline) and self-localization,
# on every session that has the SLAM BPs, from any sensor stream. Kept apart from
# BENCHMARK_PROBLEMS (migration 0002) and loaded by migration 0005. Mandatory entries may hold
# a condition on the location's corner list (`BenchmarkProblem.mandatory_measures`).
FURTHER_BENCHMARK_PROBLEMS = [
    # key, name, mandatory measures, recommended measures, description
    (
        "mapping",
        "Mapping",
        ["me?corners", "ate?no-corners"],
        ["ate", "rpe", "sle"],
        "Build a map of the environment offline: unlike SLAM there is no requirement of online "
        "execution, so the algorithm may use the whole set of sensor data of the dataset, "
        "trading being online for accuracy (smoothing away the noise, reducing the effects of "
        "non-linearities). The map is the product: ME against the location's mappingGT is "
        "mandatory where the location has a corner list, and ATE where it has none. REC is "
        "informative, not mandatory; ATE, RPE (when a trajectory is given) and SLE (when "
        "localization runs are given) are recommended. Any sensor stream may be used.",
    ),
    (
        "localization",
        "Self-localization",
        ["ate", "rec"],
        ["rpe", "sle"],
        "Localize the robot in a given map of the working space (the mappingGT drawings of the "
        "location, or a map the BS supplies): the core component of a navigation system. The "
        "BS gives the localization trajectory in the map's frame, with its RT to the GT frame "
        "(item 15), and the REC file: ATE against the dataset's poseGT and REC are mandatory "
        "(localization runs online); RPE and SLE (kidnapped-robot runs, when given) are "
        "recommended. Items that make no sense here, such as the associations when the "
        "mappingGT is the map, are not applicable. Any sensor stream may be used.",
    ),
]

# The BPs solved in a map given to the algorithm (D4.1's self-localization BP): the BS says
# which map it was, the mappingGT drawings of the location or its own (items 9-11 follow).
GIVEN_MAP_BPS = frozenset({"localization"})

# The multi-robot BPs of D4.1 ("Further BPs"): cooperative SLAM and mapping on a multi-robot
# dataset (component datasets of one location, shifted in time so that the explorations
# appear simultaneous). Their instances are made with each multi-robot dataset, never for a
# session. Kept apart from BENCHMARK_PROBLEMS, which migration 0002 reads to make an instance
# of every BP on every session.
MULTIROBOT_BENCHMARK_PROBLEMS = [
    # key, name, mandatory measures, recommended measures, description
    (
        "multirobot-slam",
        "Multi-robot SLAM",
        ["ate", "rec"],
        ["me", "sle", "rpe"],
        "Cooperative SLAM: several robots explore one location at the same time, each with its "
        "own sensor streams, online. A multi-robot dataset is made of component datasets of "
        "one location, shifted in time so that the explorations appear simultaneous and "
        "checked against D4.1's condition (no robot passes a region another robot observes at "
        "an overlapping time). A BS gives one trajectory per component and one merged map. "
        "Mandatory: ATE (per robot and pooled) and REC; recommended: ME of the merged map, SLE "
        "and RPE.",
    ),
    (
        "multirobot-mapping",
        "Multi-robot mapping",
        ["me?corners", "ate?no-corners"],
        ["ate", "rpe", "sle", "rec"],
        "Cooperative mapping: the same multi-robot datasets as multi-robot SLAM, without the "
        "requirement of online execution (the whole of every robot's sensor data may be used). "
        "The merged map is the product: ME against the location's mappingGT is mandatory "
        "where the location has a corner list, and ATE (per robot and pooled) where it has "
        "none; the others, and REC, are recommended.",
    ),
]
