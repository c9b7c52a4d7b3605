"""`--save-results FILE.zip`: what was printed, the per-item arrays and the settings, read back
exactly; a file that is not one (hostile, a bomb, a wrong member) refused with its reason."""

from __future__ import annotations

import hashlib
import io
import json
import zipfile

import numpy as np
import pytest

from scoring.engine import ENGINE_VERSION, readers, results
from scoring.engine.ate import ate
from scoring.engine.cli import main
from scoring.engine.me import me
from scoring.engine.results import ResultsError, load_results

BICOCCA = "Bicocca_2009-02-25b"


def test_ate_results_round_trip_equal_the_printed_json_and_the_engine_arrays(
    rawseeds, tmp_path, capsys
):
    gt = rawseeds / BICOCCA / f"{BICOCCA}-GT-extended.csv"
    est = rawseeds / BICOCCA / "GraphSLAM Laser.csv"
    target = tmp_path / "graphslam.zip"
    argv = ["ate", "--gt", str(gt), "--est", str(est), "--save-results", str(target)]
    assert main(argv) == 0
    printed = json.loads(capsys.readouterr().out)
    saved = load_results(target)
    assert saved.printed == printed
    assert saved.measures["ate"].summary == printed
    expected = ate(readers.read_estimate(est), readers.read_ground_truth(gt))
    arrays = saved.measures["ate"].arrays
    for key in ("t", "errors", "estimate_xy", "ground_truth_xy", "rotation_errors"):
        np.testing.assert_array_equal(arrays[key], getattr(expected, key))  # exact: .npy
    settings = saved.settings
    assert settings["command"] == ["rawseeds-score", *argv]
    assert settings["engine_version"] == ENGINE_VERSION and settings["measures"] == ["ate"]
    assert settings["inputs"]["gt"]["sha256"] == hashlib.sha256(gt.read_bytes()).hexdigest()
    assert settings["inputs"]["est"]["path"] == str(est)


def test_me_results_keep_the_ids_as_text(tmp_path, capsys):
    def write(name: str, text: str) -> str:
        (tmp_path / name).write_text(text)
        return str(tmp_path / name)

    corners = write("corners.txt", "c1 0 0\nc2 4 0\nc3 4 3\n")
    features = write("features.txt", "f1 0 0\nf2 4.4 0\nf3 4 3\n")
    pairs = write("pairs.txt", "c1 f1\nc2 f2\nc3 f3\n")
    target = tmp_path / "me.zip"
    argv = ["me", "--corners", corners, "--features", features, "--associations", pairs]
    assert main([*argv, "--save-results", str(target)]) == 0
    printed = json.loads(capsys.readouterr().out)
    saved = load_results(target).measures["me"]
    assert saved.summary == printed
    expected = me(
        readers.read_landmarks(features),
        readers.read_landmarks(corners),
        readers.read_associations(pairs),
    )
    assert saved.arrays["gt_a"].tolist() == expected.gt_a.tolist() == ["c1", "c1", "c2"]
    np.testing.assert_array_equal(saved.arrays["normalized"], expected.normalized_values)
    # D = 4.4 between f1 and f2, D_GT = 4: N = 0.1 (hand-computed).
    assert saved.arrays["normalized"][0] == pytest.approx(0.1)


def test_save_results_needs_a_zip_name_and_a_folder(tmp_path, capsys):
    rec = tmp_path / "rec.txt"
    rec.write_text("1 0.5\n2 1.1\n3 1.8\n")
    assert main(["rec", "--rec", str(rec), "--save-results", str(tmp_path / "r.json")]) == 2
    assert "r.json: --save-results writes a .zip file" in capsys.readouterr().err
    missing = tmp_path / "nowhere" / "r.zip"
    assert main(["rec", "--rec", str(rec), "--save-results", str(missing)]) == 2
    assert f"{missing}: cannot write: its folder does not exist" in capsys.readouterr().err


# --------------------------------------------------------------------------------------------
# Files that are not results files


def _zip(path, members: dict[str, bytes]) -> str:
    with zipfile.ZipFile(path, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for name, data in members.items():
            archive.writestr(name, data)
    return str(path)


def _valid_members() -> dict[str, bytes]:
    settings = {"format": results.FORMAT, "format_version": results.FORMAT_VERSION}
    return {"results.json": b"{}", "settings.json": json.dumps(settings).encode()}


def _npy(array: np.ndarray, allow_pickle: bool = False) -> bytes:
    buffer = io.BytesIO()
    np.save(buffer, array, allow_pickle=allow_pickle)
    return buffer.getvalue()


HOSTILE = {
    "a member climbs out": {"../results.json": b"{}"},
    "an unexpected member": {"notes.txt": b"hello"},
    "an unknown measure": {"measures/xyz/summary.json": b"{}"},
    "no settings": {"results.json": b"{}"},
    "a nested archive": {"measures/ate/t.npy": b"PK\x03\x04" + bytes(40)},
    "a pickled array": {
        "measures/ate/summary.json": b"{}",
        "measures/ate/t.npy": _npy(np.array([{"a": 1}], dtype=object), allow_pickle=True),
    },
    "arrays of different lengths": {
        "measures/ate/summary.json": b"{}",
        "measures/ate/t.npy": _npy(np.zeros(3)),
        "measures/ate/errors.npy": _npy(np.zeros(4)),
    },
    "not JSON": {"results.json": b"{", "settings.json": b"{}"},
    "another format": {"settings.json": json.dumps({"format": "evo"}).encode()},
    "a later format version": {
        "settings.json": json.dumps({"format": results.FORMAT, "format_version": 99}).encode()
    },
    "a bomb": {"results.json": b" " * (6 * 1024 * 1024)},
}
REASONS = {
    "a member climbs out": "climbs out of the archive",
    "an unexpected member": "unexpected member 'notes.txt'",
    "an unknown measure": "unexpected member 'measures/xyz/summary.json'",
    "no settings": "no settings.json: not a results file",
    "a nested archive": "is an archive: nested archives are not accepted",
    "a pickled array": "measures/ate/t.npy is not a readable .npy array",
    "arrays of different lengths": "measures/ate/: arrays of different lengths",
    "not JSON": "results.json is not readable JSON",
    "another format": "settings.json does not name the rawseeds-results format",
    "a later format version": "format version 99: this rawseeds-score reads 1",
    "a bomb": "unpacks to more than 200× its size (a bomb?)",
}


@pytest.mark.parametrize("case", sorted(HOSTILE))
def test_a_hostile_results_file_is_refused_with_its_reason_and_exit_2(case, tmp_path, capsys):
    members = {**_valid_members(), **HOSTILE[case]}
    if case == "no settings":
        members.pop("settings.json")
    path = _zip(tmp_path / "hostile.zip", members)
    with pytest.raises(ResultsError) as refused:
        load_results(path)
    assert str(refused.value).startswith(f"{path}: ")
    assert REASONS[case] in str(refused.value)
    assert main(["compare", path]) == 2
    assert REASONS[case] in capsys.readouterr().err


def test_the_bounds_count_members_and_bytes_before_reading(tmp_path, monkeypatch):
    many = {f"measures/ate/a{i}.npy": _npy(np.zeros(1)) for i in range(results.MAX_RESULTS_MEMBERS)}
    path = _zip(tmp_path / "many.zip", {**_valid_members(), **many})
    with pytest.raises(ResultsError, match=f"more than {results.MAX_RESULTS_MEMBERS} members"):
        load_results(path)
    monkeypatch.setattr(results, "MAX_RESULTS_FILE_BYTES", 100)
    with pytest.raises(ResultsError, match="more than 100 bytes"):
        load_results(path)
    text = tmp_path / "results.zip"
    text.write_text("timestamp x y theta\n")
    with pytest.raises(ResultsError, match="not a results file \\(not a zip archive\\)"):
        load_results(text)


def test_two_members_of_one_name_are_refused(tmp_path):
    path = tmp_path / "twice.zip"
    with zipfile.ZipFile(path, "w") as archive:
        for name, data in _valid_members().items():
            archive.writestr(name, data)
        with pytest.warns(UserWarning, match="Duplicate name"):
            archive.writestr("results.json", b"{}")
    with pytest.raises(ResultsError, match=r"'results\.json' appears twice"):
        load_results(path)
