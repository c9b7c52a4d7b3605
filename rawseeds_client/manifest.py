"""`manifest.toml`: what a submission folder holds, read and checked without a server.

The manifest names the BS's facts (items 1–4 and 9 of D4.1, the RT choice of item 15) and
the file of every uploaded item. `read_manifest` reports every problem it finds, each as
`manifest.toml:line: reason`, and still returns what it could read, so that `validate` can go
on to check the data files the manifest does name.

Decisions:
- `features_derived` (item 12 applies) and `trajectory_interpolated` (item 14 applies) may be
  set; left out, each is true exactly when its document (`feature_procedure`,
  `interpolation`) is given. Set to true, the document is required.
- `mapping_gt_version` (item 9) goes with the features and associations (items 10, 11): all
  three or none.
- What is required follows the BP: the trajectory (item 13) and the REC file for every BP but
  `mapping`, whose trajectory is mandatory only where the location has no corner list and
  whose REC is informative (the portal's rule; `validate` asks the portal for the instance's
  resolved `mandatory_measures` when it can, `PortalFacts`). `bp = "localization"` names its
  map: `given_map = "mapping-gt"` (the mappingGT drawings, their version as
  `mapping_gt_version`; items 10-12 are then not applicable and must be left out) or `"own"`
  (the BS's map as item 10; with item 11, ME is computed).
- Paths are relative to the folder, written with `/`, and must stay inside it: no `..`, no
  absolute path, no symbolic link that leads out.
- A file is shown as FOLDER/path, each part of it as the portal shows a file name
  (`scoring.engine.uploads.safe_display_name`: no control or bidi characters, at most 120
  characters), so that a name cannot garble the terminal or pass for another; a value the
  manifest gives is quoted with its control characters escaped, cut at 120 characters.

The reads of the TOML's values, each problem at its line, are manifest_reader.py's.
"""

from __future__ import annotations

import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path

from rawseeds_client.manifest_reader import ManifestReader, Person, Problem, shown_path
from rawseeds_client.manifest_robots import MULTIROBOT_BPS, Robot, read_robots

MANIFEST = "manifest.toml"

BENCHMARK_PROBLEMS = (
    "laser",
    "monocular",
    "stereo",
    "trinocular",
    "omnidirectional",
    "sonar",
    "multisensor",
    "mapping",
    "localization",
    *MULTIROBOT_BPS,
)
RT_SOURCES = ("value", "fit-trajectory", "fit-corners")

# Every uploadable item: its D4.1 number (for messages) and its kind.
ITEMS: dict[str, tuple[str, str]] = {
    "algorithm": ("item 5", "document"),
    "source_code": ("item 6", "archive"),
    "full_output": ("item 7", "archive"),
    "output_format": ("item 8", "document"),
    "features": ("item 10", "data"),
    "associations": ("item 11", "data"),
    "feature_procedure": ("item 12", "document"),
    "trajectory": ("item 13", "data"),
    "interpolation": ("item 14", "document"),
    "rt_explanation": ("item 15", "document"),
    "rec": ("the REC file", "data"),
}
REQUIRED_ITEMS = (
    "algorithm",
    "full_output",
    "output_format",
    "trajectory",
    "rt_explanation",
    "rec",
)
# The BPs whose rule leaves required items to the dataset (mapping: the trajectory where the
# location has no corner list) or makes them informative (mapping's REC): not required here.
NOT_ALWAYS_REQUIRED = {"mapping": ("trajectory", "rec")}
# The BPs solved in a given map (the portal's catalog.rawseeds.GIVEN_MAP_BPS) and its choices.
GIVEN_MAP_BPS = ("localization",)
GIVEN_MAPS = ("mapping-gt", "own")
MAP_ITEMS = ("features", "associations", "feature_procedure")
SLE_ALGORITHM_ITEM = "sle_algorithm"  # the API's field for [sle].algorithm

_TOP_KEYS = (
    "title",
    "authors",
    "bp",
    "dataset",
    "sensors",
    "scale_known",
    "features_derived",
    "trajectory_interpolated",
    "mapping_gt_version",
    "given_map",
    "contact",
    "rt",
    "files",
    "sle",
    "robots",
)
_CONTACT_KEYS = ("corresponding", "faculty")


_RT_KEYS = ("source", "x", "y", "theta")
_SLE_KEYS = ("algorithm", "runs")
_RUN_KEYS = ("dataset", "kidnap", "trajectory")


TITLE_MAX = 200


@dataclass(frozen=True)
class RTChoice:
    """Item 15: how RT(1st pose → GT frame) is determined; x, y, theta only for `value`."""

    source: str
    x: float | None = None
    y: float | None = None
    theta: float | None = None


@dataclass(frozen=True)
class SLERun:
    dataset: str
    kidnap: float
    trajectory: str  # relative to the folder


@dataclass
class Manifest:
    """What the manifest says; `files` holds only the items whose path is usable."""

    folder: Path
    title: str = ""
    authors: list[str] = field(default_factory=list)
    bp: str = ""
    dataset: str = ""
    sensors: list[str] = field(default_factory=list)
    scale_known: bool = True
    features_derived: bool = False
    trajectory_interpolated: bool = False
    mapping_gt_version: int | None = None
    given_map: str = ""
    corresponding: Person | None = None
    faculty: Person | None = None
    rt: RTChoice | None = None
    files: dict[str, str] = field(default_factory=dict)  # item → path relative to the folder
    sle_algorithm: str | None = None
    sle_runs: list[SLERun] = field(default_factory=list)
    robots: list[Robot] = field(default_factory=list)  # a multi-robot BS: one per component

    @property
    def multirobot(self) -> bool:
        return self.bp in MULTIROBOT_BPS

    def path(self, relative: str) -> Path:
        return self.folder / relative

    def display(self, relative: str) -> str:
        """A folder's file as the user would type it (FOLDER/relative), shown safely."""
        return shown_path(self.folder / relative)

    def details(self) -> dict[str, object]:
        """The API's `details` field."""
        rt = self.rt or RTChoice("fit-trajectory")
        details = {
            "title": self.title,
            "authors": list(self.authors),
            "corresponding": (
                {"name": self.corresponding.name, "email": self.corresponding.email}
                if self.corresponding
                else None
            ),
            "faculty": (
                {"name": self.faculty.name, "email": self.faculty.email} if self.faculty else None
            ),
            "bp": self.bp,
            "dataset": self.dataset,
            "sensors": list(self.sensors),
            "scale_known": self.scale_known,
            "features_derived": self.features_derived,
            "trajectory_interpolated": self.trajectory_interpolated,
            "rt": {"source": rt.source, "x": rt.x, "y": rt.y, "theta": rt.theta},
            "mapping_gt_version": self.mapping_gt_version,
            "draft": False,
        }
        if self.given_map:  # only a self-localization BS names it
            details["given_map"] = self.given_map
        return details

    def uploads(self) -> list[tuple[str, str]]:
        """(API field, path relative to the folder) of every file to upload, items first,
        then the SLE algorithm and the runs as `sle_run_0`, `sle_run_1`, …"""
        fields = [(item, self.files[item]) for item in ITEMS if item in self.files]
        if self.sle_algorithm is not None:
            fields.append((SLE_ALGORITHM_ITEM, self.sle_algorithm))
        fields += [(f"sle_run_{n}", run.trajectory) for n, run in enumerate(self.sle_runs)]
        fields += [(f"robot_{n}", robot.trajectory) for n, robot in enumerate(self.robots)]
        return fields

    def robots_field(self) -> list[dict[str, object]]:
        """The API's `robots` field, in the order of the `robot_N` files."""
        return [robot.field() for robot in self.robots]

    def sle_runs_field(self) -> list[dict[str, object]]:
        """The API's `sle_runs` field, in the order of the `sle_run_N` files."""
        return [{"dataset": run.dataset, "kidnap": run.kidnap} for run in self.sle_runs]


def read_manifest(folder: str | Path) -> tuple[Manifest | None, list[Problem]]:
    """Read and check `folder/manifest.toml`: (what it says, every problem found).

    The manifest is None only when it cannot be read at all (missing, not TOML).
    """
    folder = Path(folder)
    path = folder / MANIFEST
    display = shown_path(path)
    if not folder.is_dir():
        return None, [Problem(shown_path(folder), None, "not a folder")]
    try:
        text = path.read_bytes().decode("utf-8")
    except FileNotFoundError:
        return None, [Problem(display, None, f"no {MANIFEST}: every submission folder needs one")]
    except UnicodeDecodeError as error:
        return None, [Problem(display, None, f"not UTF-8 text ({error.reason})")]
    except OSError as error:
        return None, [Problem(display, None, f"cannot read: {error.strerror}")]
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        return None, [_toml_problem(display, error, text)]
    reader = ManifestReader(folder, text, display)
    manifest = _read(reader, data, folder)
    return manifest, reader.problems


def _toml_problem(display: str, error: tomllib.TOMLDecodeError, text: str) -> Problem:
    # tomllib says "Invalid value (at line 3, column 9)".
    message = str(error)
    match = re.search(r"\s*\(at line (\d+), column \d+\)\s*$", message)
    if match:
        return Problem(display, int(match[1]), f"not valid TOML: {message[: match.start()]}")
    match = re.search(r"\s*\(at end of document\)\s*$", message)
    if match:
        last = max(1, len(text.splitlines()))
        return Problem(display, last, f"not valid TOML: {message[: match.start()]} at the end")
    return Problem(display, 1, f"not valid TOML: {message}")


def _read(reader: ManifestReader, data: dict, folder: Path) -> Manifest:
    m = Manifest(folder=folder)
    reader.unknown_keys(data, _TOP_KEYS, "")
    m.title = reader.string(data, "title", "", required=True) or ""
    if len(m.title) > TITLE_MAX:
        reader.problem("title", f"title (item 1) is longer than {TITLE_MAX} characters")
    m.authors = reader.strings(data, "authors", "item 2, the authors in order")
    bp = reader.string(data, "bp", "", required=True)
    if bp is not None and bp not in BENCHMARK_PROBLEMS:
        reader.problem(
            "bp", f"bp {bp!r} is not a Benchmark Problem ({', '.join(BENCHMARK_PROBLEMS)})"
        )
    m.bp = bp or ""
    m.dataset = reader.string(data, "dataset", "", required=True) or ""
    m.sensors = reader.strings(data, "sensors", "the sensor streams the BS used")
    scale_known = reader.boolean(data, "scale_known")
    m.scale_known = True if scale_known is None else scale_known
    version = data.get("mapping_gt_version")
    if version is not None and (
        isinstance(version, bool) or not isinstance(version, int) or version < 1
    ):
        reader.problem(
            "mapping_gt_version", "mapping_gt_version (item 9) must be a version number (1, 2, …)"
        )
        version = None
    m.mapping_gt_version = version
    m.given_map = _read_given_map(reader, data, m.bp)

    contact = reader.table(data, "contact", "", required=True)
    if contact is not None:
        reader.unknown_keys(contact, _CONTACT_KEYS, "contact")
        m.corresponding = reader.person(contact, "corresponding", required=True)
        m.faculty = reader.person(contact, "faculty", required=False)

    # A multi-robot BS gives each robot's item 15 with its trajectory ([[robots]]).
    m.rt = _read_rt(reader, data, scale_known=m.scale_known, required=not m.multirobot)
    m.robots = read_robots(reader, data, bp=m.bp)

    files = reader.table(data, "files", "", required=True)
    given: set[str] = set()
    if files is not None:
        reader.unknown_keys(files, ITEMS, "files")
        for item in ITEMS:
            if item in files:
                given.add(item)
                relative = reader.path(files[item], f"files.{item}")
                if relative is not None:
                    m.files[item] = relative
    _check_items(reader, data, m, given, files is not None)
    _read_sle(reader, data, m)
    return m


def _read_given_map(reader: ManifestReader, data: dict, bp: str) -> str:
    """The map a self-localization BS localized in; no other BP names one."""
    given_map = reader.string(data, "given_map", "", required=False)
    if given_map is None:
        if bp in GIVEN_MAP_BPS and "given_map" not in data:
            reader.problem(
                "bp",
                f'bp = "{bp}" names the map the robot localized in: given_map = "mapping-gt" '
                '(the mappingGT drawings) or "own" (a map the BS supplies)',
            )
        return ""
    if given_map not in GIVEN_MAPS:
        reader.problem(
            "given_map", f"given_map {given_map!r} is not one of {', '.join(GIVEN_MAPS)}"
        )
        return ""
    if bp not in GIVEN_MAP_BPS:
        reader.problem("given_map", f'bp = "{bp}" is not solved in a given map: omit given_map')
        return ""
    return given_map


def _read_rt(
    reader: ManifestReader, data: dict, *, scale_known: bool, required: bool = True
) -> RTChoice | None:
    rt = reader.table(data, "rt", "", required=required)
    if rt is None:
        return None
    reader.unknown_keys(rt, _RT_KEYS, "rt")
    source = reader.string(rt, "source", "rt", required=True)
    if source is None:
        return None
    if source not in RT_SOURCES:
        reader.problem("rt.source", f"rt.source {source!r} is not one of {', '.join(RT_SOURCES)}")
        return None
    values = {key: reader.number(rt, key, "rt") for key in ("x", "y", "theta")}
    if source == "value":
        missing = [key for key in values if key not in rt]
        if missing:
            reader.problem(
                "rt",
                f"an RT given as a value (item 15) needs x, y and theta: "
                f"{', '.join('rt.' + key for key in missing)} missing",
            )
        if not scale_known:
            reader.problem(
                "rt.source",
                "scale_known = false: the scale is fitted, so the RT "
                'must be too (rt.source = "fit-trajectory" or "fit-corners")',
            )
        return RTChoice(source, **values)
    extra = [key for key in values if key in rt]
    if extra:
        reader.problem(
            f"rt.{extra[0]}",
            f'rt.{", rt.".join(extra)} only go with rt.source = "value" (this RT is {source})',
        )
    return RTChoice(source)


def _check_items(
    reader: ManifestReader, data: dict, m: Manifest, given: set[str], have_files: bool
) -> None:
    if have_files:
        for item in REQUIRED_ITEMS:
            if item == "trajectory" and m.multirobot:
                continue  # one per robot, in [[robots]]
            if item not in given and item not in NOT_ALWAYS_REQUIRED.get(m.bp, ()):
                number = ITEMS[item][0]
                reader.problem("files", f"files.{item} ({number}) is required")
    _check_map_items(reader, data, m, given)
    _read_documented_choices(reader, data, m, given)


def _check_map_items(reader: ManifestReader, data: dict, m: Manifest, given: set[str]) -> None:
    """Items 9, 10 and 11 go together, and an RT fitted to the corners needs them; with the
    mappingGT drawings as the given map, item 9 alone."""
    if m.given_map == "mapping-gt":
        _check_mappinggt_map(reader, data, m, given)
        return
    features, associations = "features" in given, "associations" in given
    if features and not associations:
        reader.problem(
            "files.features", "files.associations (item 11) goes with the features (item 10)"
        )
    if associations and not features:
        reader.problem(
            "files.associations", "files.features (item 10) goes with the associations (item 11)"
        )
    if (
        (features or associations)
        and m.mapping_gt_version is None
        and "mapping_gt_version" not in data
    ):
        reader.problem(
            "files.features",
            "mapping_gt_version (item 9) is required with the "
            "features: the mappingGT corner list the associations refer to",
        )
    if not (features or associations) and m.mapping_gt_version is not None:
        reader.problem(
            "mapping_gt_version",
            "mapping_gt_version (item 9) goes with features and "
            "associations: omit it when there are none",
        )
    if m.rt is not None and m.rt.source == "fit-corners" and not (features and associations):
        reader.problem(
            "rt.source", "an RT fitted to the corners needs files.features and files.associations"
        )


def _check_mappinggt_map(reader: ManifestReader, data: dict, m: Manifest, given: set[str]) -> None:
    """The mappingGT drawings as the map: their version named, items 10-12 left out."""
    for item in MAP_ITEMS:
        if item in given:
            reader.problem(
                f"files.{item}",
                f"files.{item} ({ITEMS[item][0]}) is not applicable: the mappingGT drawings "
                'are the map (given_map = "mapping-gt"), ME is not computed; leave it out',
            )
    if m.mapping_gt_version is None and "mapping_gt_version" not in data:
        reader.problem(
            "given_map",
            'given_map = "mapping-gt": mapping_gt_version (item 9) names the version that '
            "was the map",
        )
    if m.rt is not None and m.rt.source == "fit-corners":
        reader.problem(
            "rt.source",
            "an RT fitted to the corners needs items 10 and 11, not applicable with "
            'given_map = "mapping-gt"',
        )


def _read_documented_choices(
    reader: ManifestReader, data: dict, m: Manifest, given: set[str]
) -> None:
    """features_derived and trajectory_interpolated, each with its document (items 12, 14)."""
    derived = reader.boolean(data, "features_derived")
    procedure = "feature_procedure" in given
    m.features_derived = procedure if derived is None else derived
    if derived and not procedure:
        reader.problem(
            "features_derived",
            "features_derived = true: files.feature_procedure (item 12) is required",
        )
    if (derived or procedure) and "features" not in given:
        reader.problem(
            "features_derived" if derived else "files.feature_procedure",
            "item 12 says how the features were derived: give files.features (item 10)",
        )

    interpolated = reader.boolean(data, "trajectory_interpolated")
    document = "interpolation" in given
    m.trajectory_interpolated = document if interpolated is None else interpolated
    if interpolated and not document:
        reader.problem(
            "trajectory_interpolated",
            "trajectory_interpolated = true: files.interpolation (item 14) is required",
        )


def _read_sle(reader: ManifestReader, data: dict, m: Manifest) -> None:
    sle = reader.table(data, "sle", "", required=False)
    if sle is None:
        return
    reader.unknown_keys(sle, _SLE_KEYS, "sle")
    if "algorithm" in sle:
        m.sle_algorithm = reader.path(sle["algorithm"], "sle.algorithm")
    else:
        reader.problem(
            "sle", "sle.algorithm is missing: SLE runs need the localization algorithm's document"
        )
    runs = sle.get("runs")
    if runs is None:
        reader.problem("sle", "sle.runs is missing: give at least one localization run")
        return
    if not isinstance(runs, list) or not runs:
        reader.problem(
            "sle.runs", "sle.runs must be a non-empty list of { dataset, kidnap, trajectory }"
        )
        return
    seen: dict[tuple[str, float], int] = {}
    for index, run in enumerate(runs):
        _read_sle_run(reader, run, index, m, seen)


def _read_sle_run(
    reader: ManifestReader, run: object, index: int, m: Manifest, seen: dict[tuple[str, float], int]
) -> None:
    """Entry `index` of sle.runs; `seen` holds the index of every (dataset, kidnap) read so far."""
    where = f"sle.runs[{index}]"
    if not isinstance(run, dict):
        reader.problem(where, f"{where} must be a table {{ dataset, kidnap, trajectory }}")
        return
    reader.unknown_keys(run, _RUN_KEYS, where)
    dataset = reader.string(run, "dataset", where, required=True)
    if dataset is not None and dataset == m.dataset:
        reader.problem(
            f"{where}.dataset",
            f"{where}: localization runs come from the "
            f"location's other datasets, not from {shown_path(dataset)}, the dataset the "
            "map was built on (D4.1)",
        )
    kidnap = reader.number(run, "kidnap", where)
    if kidnap is None and "kidnap" not in run:
        reader.problem(
            where, f"{where}.kidnap is missing: the kidnap timestamp the run starts from"
        )
    trajectory = None
    if "trajectory" in run:
        trajectory = reader.path(run["trajectory"], f"{where}.trajectory")
    else:
        reader.problem(where, f"{where}.trajectory is missing")
    if dataset is None or kidnap is None:
        return
    if (dataset, kidnap) in seen:
        reader.problem(
            where,
            f"{where} repeats sle.runs[{seen[dataset, kidnap]}]: "
            f"{shown_path(dataset)} at {kidnap:.6f}",
        )
    seen.setdefault((dataset, kidnap), index)
    if trajectory is not None:
        m.sle_runs.append(SLERun(dataset, kidnap, trajectory))
