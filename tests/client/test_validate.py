"""`rawseeds-portal validate` without a server: the engine's readers on every data file,
`file:line: reason` for each bad one, every problem at once, exit code 2."""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

from rawseeds_client.cli import main
from rawseeds_client.validate import validate_folder
from scoring.engine import readers
from scoring.engine.errors import FormatError
from tests.client.conftest import ROOT, tar_gz

EXAMPLE = ROOT / "examples" / "demo-submission"


def engine_error(reader, content: bytes, name: str) -> str:
    """What the scoring engine says of a bad file: the text validate must print."""
    with pytest.raises(FormatError) as caught:
        reader(content, name=name)
    return str(caught.value)


def run_client(*args: str, **env: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "rawseeds_client", *args],
        cwd=ROOT,
        capture_output=True,
        text=True,
        env={**os.environ, **env},
        timeout=120,
    )


def test_the_example_folder_is_valid(capsys):
    validation = validate_folder(EXAMPLE)
    assert validation.problems == []
    assert len(validation.manifest.sle_runs) == 10
    assert main(["validate", str(EXAMPLE)]) == 0
    out = capsys.readouterr().out
    assert out.startswith(f"{EXAMPLE}: ready to submit: 10 items and 10 SLE runs")


def _close(a: object, b: object) -> bool:
    if isinstance(a, dict) and isinstance(b, dict):
        return a.keys() == b.keys() and all(_close(a[key], b[key]) for key in a)
    if isinstance(a, list) and isinstance(b, list):
        return len(a) == len(b) and all(map(_close, a, b))
    if isinstance(a, float) and isinstance(b, float):
        return a == pytest.approx(b, rel=1e-9, abs=1e-12)
    return a == b


def test_the_committed_example_is_what_the_script_writes():
    spec = importlib.util.spec_from_file_location(
        "make_demo_submission", ROOT / "examples" / "make_demo_submission.py"
    )
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    expected = script.demo_submission_files()
    committed = {
        path.relative_to(EXAMPLE).as_posix(): path.read_bytes()
        for path in sorted(EXAMPLE.rglob("*"))
        if path.is_file()
    }
    assert sorted(committed) == sorted(expected), "run examples/make_demo_submission.py"
    # The manifest's RT is computed in floating point: the last digits differ between CPUs
    # (BLAS kernels), so its numbers are compared to 1e-9, and every other byte exactly.
    stale = [
        name
        for name in expected
        if committed[name] != expected[name]
        and not (
            name == "manifest.toml"
            and _close(
                tomllib.loads(committed[name].decode()), tomllib.loads(expected[name].decode())
            )
        )
    ]
    assert stale == [], f"stale (run examples/make_demo_submission.py): {stale}"
    assert sum(len(content) for content in committed.values()) < 2_000_000


def test_token_ids_are_valid_and_checked_against_the_features(folder, capsys):
    features = b"door_101 1.0 2.0\nL3 3.5 2.0\nc12 3.5 -1.0\n104 1.0 -1.0\n"
    root = folder(**{"features.txt": features, "associations.txt": b"1 door_101\n2 L3\n3 c12\n"})
    assert validate_folder(root).problems == []
    assert main(["validate", str(root)]) == 0
    capsys.readouterr()
    root = folder(**{"features.txt": features, "associations.txt": b"1 door_101\n2 door_2\n"})
    assert [p.reason for p in validate_folder(root).problems] == [
        f"rec_id door_2 is not in {root}/features.txt"
    ]


@pytest.mark.parametrize(
    ("relative", "content", "reader"),
    [
        (
            "trajectory.csv",
            b"1.0, 0.0, 0.0, 0.0\n2.0, 0.1, 0.0, 0.0\n3.0, 0.2, zero, 0.0\n",
            readers.read_estimate,
        ),
        ("trajectory.csv", b"1.0, 0.0, 0.0, 0.0\n0.5, 0.1, 0.0, 0.0\n", readers.read_estimate),
        ("features.txt", b"1 0.0 0.0\n2 1.0 0.0\n1 2.0 0.0\n", readers.read_landmarks),
        ("associations.txt", b"1 101\n2 r\x012\n", readers.read_associations),
        ("trajectory.csv", b"0.1 1235560000.0 0 0\n0.2 1235560000.5 0 0\n", readers.read_estimate),
        ("trajectory.csv", b"1235560000.0 0 0\n1235560000.5 0.1 0\n", readers.read_estimate),
        ("rec.csv", b"1235560000.0 0.1\n1235560001.0 0.2\n", readers.read_rec),
        ("rec.csv", b"\xff\xfe1\x002\x00", readers.read_rec),
        ("sle/26a-1.csv", b"1.0 0.0 0.0\n", readers.read_estimate),
        ("sle/26a-1.csv", b"", readers.read_estimate),
    ],
)
def test_a_bad_data_file_is_reported_as_the_engine_reports_it(
    folder, capsys, relative, content, reader
):
    root = folder(**{relative.replace("/", "__"): content})
    name = f"{root}/{relative}"
    expected = engine_error(reader, content, name)
    assert expected.startswith(f"{name}:")
    assert [str(p) for p in validate_folder(root).problems] == [expected]
    assert main(["validate", str(root)]) == 2
    assert capsys.readouterr().err == f"{expected}\n1 problem\n"


@pytest.mark.parametrize(
    ("relative", "content", "reason"),
    [
        ("algorithm.md", b"", ":1: the file is empty"),
        ("algorithm.md", b"  \n\n", ":1: the document is empty"),
        ("rt.md", b"\x89PNG\r\n\x1a\n\x00\x00", ":1: not a PDF and not plain text"),
        ("rt.md", "# RT\n".encode("utf-16"), ":1: not a PDF and not plain text"),
        ("rt.md", b"line one\nline two \xe9\n", ":2: not a PDF and not UTF-8 text"),
        ("rt.md", b"%PDF-1.4\n1 0 obj\n", ":1: a PDF must end with %%EOF"),
        ("output.tar.gz", b"just text\n", ":1: not a zip or tar archive"),
        ("output.tar.gz", tar_gz()[:40], ":1: not a readable tar archive"),
        ("code.tar.gz", b"PK\x05\x06" + b"\x00" * 18, ":1: the archive is empty"),
        ("localization.md", b"", ":1: the file is empty"),
    ],
)
def test_documents_and_archives(folder, relative, content, reason):
    root = folder(**{relative: content})
    (problem,) = [str(p) for p in validate_folder(root).problems]
    assert problem.startswith(f"{root}/{relative}{reason}")


def test_good_pdf_and_zip_pass(folder):
    import io
    import zipfile

    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        archive.writestr("src/slam.c", "int main(void) { return 0; }\n")
    pdf = b"%PDF-1.4\n1 0 obj << >> endobj\ntrailer << >>\n%%EOF\n"
    root = folder(**{"code.tar.gz": buffer.getvalue(), "rt.md": pdf})
    assert validate_folder(root).problems == []


def test_associations_naming_unknown_features_are_all_reported(folder):
    root = folder(**{"associations.txt": b"# gt_id rec_id\n1 101\n2 999\n3 103\n4 998\n"})
    assert [str(p) for p in validate_folder(root).problems] == [
        f"{root}/associations.txt:3: rec_id 999 is not in {root}/features.txt",
        f"{root}/associations.txt:5: rec_id 998 is not in {root}/features.txt",
    ]


def test_every_problem_at_once_on_stderr_with_exit_code_2(folder, tmp_path):
    bad_trajectory = b"1.0, 0.0, 0.0, 0.0\n2.0, 0.0, 0.0\n"
    bad_rec = b"1.0 0.5\n2.0 x\n"
    bad_run = b"5.0 0 0 0\n4.0 0 0 0\n"
    root = folder(
        **{
            "trajectory.csv": bad_trajectory,
            "rec.csv": bad_rec,
            "sle/26a-1.csv": bad_run,
            "output-format.md": b"",
            "output.tar.gz": b"not an archive",
        }
    )
    manifest = (root / "manifest.toml").read_text().replace('bp = "laser"', 'bp = "lidar"')
    (root / "manifest.toml").write_text(manifest)
    expected = [
        f"{root}/manifest.toml:3: bp 'lidar' is not a Benchmark Problem (laser, monocular, "
        "stereo, trinocular, omnidirectional, sonar, multisensor, mapping, localization, "
        "multirobot-slam, multirobot-mapping)",
        f"{root}/output.tar.gz:1: not a zip or tar archive (.zip, .tar, .tar.gz, .tar.bz2, "
        ".tar.xz)",
        f"{root}/output-format.md:1: the file is empty",
        engine_error(readers.read_estimate, bad_trajectory, f"{root}/trajectory.csv"),
        engine_error(readers.read_rec, bad_rec, f"{root}/rec.csv"),
        engine_error(readers.read_estimate, bad_run, f"{root}/sle/26a-1.csv"),
    ]
    assert [str(p) for p in validate_folder(root).problems] == expected

    # As a command: the same lines on stderr, nothing on stdout, exit code 2, and neither
    # Django nor the portal imported (the client runs with requests and the engine alone).
    config = tmp_path / "config.toml"
    code = (
        "import sys\n"
        "from rawseeds_client.cli import main\n"
        "status = main(sys.argv[1:])\n"
        "portal = ('django', 'rest_framework', 'portal', 'catalog', 'groundtruth', "
        "'submissions')\n"
        "loaded = [m for m in sys.modules if m.split('.')[0] in portal or "
        "(m.startswith('scoring.') and not m.startswith('scoring.engine'))]\n"
        "assert not loaded, loaded\n"
        "raise SystemExit(status)\n"
    )
    for command in ("validate", "submit"):
        done = subprocess.run(
            [sys.executable, "-c", code, command, str(root)],
            cwd=ROOT,
            capture_output=True,
            text=True,
            env={**os.environ, "RAWSEEDS_PORTAL_CONFIG": str(config)},
            timeout=120,
        )
        assert done.returncode == 2, done.stderr
        assert done.stdout == ""
        lines = done.stderr.splitlines()
        assert lines[: len(expected)] == expected
        assert lines[len(expected)] == "6 problems"
        if command == "submit":  # refused before any upload: it never needed the config
            assert lines[-1].startswith("not submitted: fix the problems above")
    assert not config.exists()


def test_an_unreadable_manifest_is_the_only_problem(folder):
    root = folder("title = \n")
    done = run_client("validate", str(root))
    assert done.returncode == 2
    assert done.stderr.splitlines()[0].startswith(f"{root}/manifest.toml:1: not valid TOML: ")
    assert done.stderr.splitlines()[1] == "1 problem"


def test_usage_errors_exit_2():
    done = run_client("validate")
    assert done.returncode == 2 and "FOLDER" in done.stderr
    done = run_client("publish", "twelve")
    assert done.returncode == 2 and "a BS id is a number" in done.stderr


def test_the_readme_example_validates_as_a_whole(folder):
    root = folder()
    validation = validate_folder(root)
    assert validation.problems == []
    assert json.loads(json.dumps(validation.manifest.details()))["mapping_gt_version"] == 1
    assert validation.records == {
        "features.txt": 4,
        "associations.txt": 4,
        "trajectory.csv": 40,
        "rec.csv": 30,
        "sle/26a-1.csv": 20,
    }


def test_validation_never_needs_the_folder_to_be_the_working_directory(folder, monkeypatch):
    root = folder()
    monkeypatch.chdir(root.parent)
    relative = Path(root.name)
    assert validate_folder(relative).problems == []


@pytest.mark.parametrize("name", ["demo-mapping", "demo-localization"])
def test_the_further_bp_examples_are_valid_and_what_the_script_writes(name):
    spec = importlib.util.spec_from_file_location(
        "make_demo_submission", ROOT / "examples" / "make_demo_submission.py"
    )
    script = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(script)
    folder = ROOT / "examples" / name
    expected = script.further_bp_files(name)
    committed = {p.name: p.read_bytes() for p in folder.iterdir() if p.is_file()}
    assert sorted(committed) == sorted(expected), "run examples/make_demo_submission.py"
    assert [n for n in expected if n != "manifest.toml" and committed[n] != expected[n]] == []
    validation = validate_folder(folder)
    assert validation.problems == []
    manifest = validation.manifest
    if name == "demo-mapping":  # the map is the product: no trajectory, no REC
        assert manifest.bp == "mapping"
        assert {"features", "associations"} <= manifest.files.keys()
        assert not {"trajectory", "rec"} & manifest.files.keys()
    else:  # in the mappingGT drawings: items 10-12 not applicable
        assert manifest.details()["given_map"] == "mapping-gt"
        assert {"trajectory", "rec"} <= manifest.files.keys()
        assert not {"features", "associations"} & manifest.files.keys()
