"""Results files (`rawseeds-score … --save-results FILE.zip`): a score kept whole, to compare
later (`rawseeds-score compare`), as evo's `--save_results` does for `evo_res`.

A results file is a zip of:
- `results.json`: the JSON the command printed, as it printed it;
- `settings.json`: the command line, the engine version, the input files' sha256, the time;
- `measures/<measure>/summary.json`: each measure's block of that JSON;
- `measures/<measure>/<array>.npy`: its per-item arrays (`scoring.engine.outputs`), exact
  float64 (text ids as unicode), written without pickle.

Reading one is bounded before anything is unpacked: the file's size, the member count, each
member's name (only the names above), the unpacked total and the compression ratio (the
portal's archive checks, `scoring.engine.uploads.check_archive`), and arrays are read with
`allow_pickle=False`. Figures: docs/reliability.md.
"""

from __future__ import annotations

import hashlib
import io
import json
import re
import zipfile
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

import numpy as np

from scoring.engine.errors import FormatError
from scoring.engine.outputs import MEASURES, MeasureOutput, json_default
from scoring.engine.uploads import check_archive

FORMAT = "rawseeds-results"
FORMAT_VERSION = 1
MAX_RESULTS_FILE_BYTES = 64 * 1024 * 1024
MAX_RESULTS_UNPACKED_BYTES = 256 * 1024 * 1024
MAX_RESULTS_MEMBERS = 64
_NAME = re.compile(
    r"\A(?:results\.json|settings\.json"
    r"|measures/(?P<measure>[a-z]{2,4})/(?:summary\.json|(?P<array>[a-z0-9_]{1,40})\.npy))\Z"
)
_JSON_ERRORS = (ValueError, RecursionError)


class ResultsError(FormatError):
    """A results file that cannot be read back (its name; no line: it is a zip)."""


@dataclass(frozen=True)
class SavedResults:
    """A results file read back: what was printed, how it was made, and each measure."""

    name: str
    printed: Mapping[str, object]
    settings: Mapping[str, object]
    measures: Mapping[str, MeasureOutput]


def file_digests(paths: Mapping[str, str]) -> dict[str, dict[str, object]]:
    """{option: {path, sha256, bytes}} of the input files a command read."""
    digests = {}
    for option, path in paths.items():
        data = Path(path).read_bytes()
        digest = hashlib.sha256(data).hexdigest()
        digests[option] = {"path": path, "sha256": digest, "bytes": len(data)}
    return digests


def save_results(
    path: str | Path,
    *,
    printed: Mapping[str, object],
    outputs: Sequence[MeasureOutput],
    settings: Mapping[str, object],
) -> None:
    """Write a results file (written whole to a temporary name, then renamed into place)."""
    target = Path(path)
    partial = target.with_name(target.name + ".partial")
    header = {"format": FORMAT, "format_version": FORMAT_VERSION, **settings}
    header["measures"] = [output.measure for output in outputs]
    header["created_utc"] = datetime.now(UTC).isoformat(timespec="seconds")
    # Level 1, the fastest: float arrays hardly compress at any level.
    with zipfile.ZipFile(partial, "w", zipfile.ZIP_DEFLATED, compresslevel=1) as archive:
        archive.writestr("results.json", _json(printed))
        archive.writestr("settings.json", _json(header))
        for output in outputs:
            folder = f"measures/{output.measure}"
            archive.writestr(f"{folder}/summary.json", _json(output.summary))
            for key, array in output.arrays.items():
                buffer = io.BytesIO()
                np.save(buffer, _plain(np.asarray(array)), allow_pickle=False)
                archive.writestr(f"{folder}/{key}.npy", buffer.getvalue())
    partial.replace(target)


def _json(value: object) -> str:
    return json.dumps(value, indent=2, default=json_default, allow_nan=False) + "\n"


def _plain(array: np.ndarray) -> np.ndarray:
    """Text ids (object arrays) as unicode: an object array would need pickle."""
    return array.astype(str) if array.dtype.kind == "O" else array


def load_results(path: str | Path) -> SavedResults:
    """Read a results file back; a file that is not one, or breaks a bound, is refused with
    its name and the reason (ResultsError)."""
    name = str(path)
    with open(path, "rb") as source:
        source.seek(0, io.SEEK_END)
        if source.tell() > MAX_RESULTS_FILE_BYTES:
            raise ResultsError(f"more than {MAX_RESULTS_FILE_BYTES} bytes", file=name)
        source.seek(0)
        if source.read(4) not in (b"PK\x03\x04", b"PK\x05\x06"):
            raise ResultsError("not a results file (not a zip archive)", file=name)
        try:
            check_archive(source, name, max_unpacked=MAX_RESULTS_UNPACKED_BYTES)
        except FormatError as error:
            raise ResultsError(f"not a results file: {error.reason}", file=name) from None
        with zipfile.ZipFile(source) as archive:
            members = _members(archive, name)
            return _read(archive, members, name)


def _members(archive: zipfile.ZipFile, name: str) -> dict[str, zipfile.ZipInfo]:
    infos = archive.infolist()
    if len(infos) > MAX_RESULTS_MEMBERS:
        raise ResultsError(f"more than {MAX_RESULTS_MEMBERS} members", file=name)
    members: dict[str, zipfile.ZipInfo] = {}
    for info in infos:
        found = _NAME.match(info.filename)
        if found is None or (found["measure"] and found["measure"] not in MEASURES):
            raise ResultsError(f"unexpected member {info.filename[:80]!r}", file=name)
        if info.filename in members:
            raise ResultsError(f"member {info.filename!r} appears twice", file=name)
        members[info.filename] = info
    for needed in ("results.json", "settings.json"):
        if needed not in members:
            raise ResultsError(f"no {needed}: not a results file", file=name)
    return members


def _read(archive: zipfile.ZipFile, members: Mapping[str, object], name: str) -> SavedResults:
    printed = _read_json(archive, "results.json", name)
    settings = _read_json(archive, "settings.json", name)
    if settings.get("format") != FORMAT:
        raise ResultsError("settings.json does not name the rawseeds-results format", file=name)
    if settings.get("format_version") != FORMAT_VERSION:
        version = settings.get("format_version")
        reason = f"format version {version!r}: this rawseeds-score reads {FORMAT_VERSION}"
        raise ResultsError(reason, file=name)
    measures = {}
    for measure in MEASURES:
        folder = f"measures/{measure}/"
        if f"{folder}summary.json" not in members:
            continue
        arrays = {
            member[len(folder) : -len(".npy")]: _read_array(archive, member, name)
            for member in members
            if member.startswith(folder) and member.endswith(".npy")
        }
        _check_rows(arrays, folder, name)
        summary = _read_json(archive, f"{folder}summary.json", name)
        measures[measure] = MeasureOutput(measure, summary, arrays)
    return SavedResults(name, printed, settings, measures)


def _read_json(archive: zipfile.ZipFile, member: str, name: str) -> dict[str, object]:
    try:
        value = json.loads(archive.read(member).decode("utf-8"))
    except (*_JSON_ERRORS, UnicodeDecodeError):
        raise ResultsError(f"{member} is not readable JSON", file=name) from None
    if not isinstance(value, dict):
        raise ResultsError(f"{member} is not a JSON object", file=name)
    return value


def _read_array(archive: zipfile.ZipFile, member: str, name: str) -> np.ndarray:
    try:
        array = np.load(io.BytesIO(archive.read(member)), allow_pickle=False)
    except (ValueError, OSError, EOFError):
        raise ResultsError(f"{member} is not a readable .npy array", file=name) from None
    if array.dtype.kind not in "fiuU" or array.ndim not in (1, 2):
        raise ResultsError(f"{member} holds {array.dtype} of {array.ndim} dimensions", file=name)
    if array.ndim == 2 and array.shape[1] != 2:
        raise ResultsError(f"{member} has {array.shape[1]} columns, not 2 (x, y)", file=name)
    return array


def _check_rows(arrays: Mapping[str, np.ndarray], folder: str, name: str) -> None:
    """A measure's arrays all have one row per scored item."""
    rows = {key: len(array) for key, array in arrays.items()}
    if len(set(rows.values())) > 1:
        raise ResultsError(f"{folder}: arrays of different lengths {rows}", file=name)
