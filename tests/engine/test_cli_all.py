"""`python -m scoring all`: each block is what the single subcommand prints for the same files."""

import json
import subprocess
import sys

import pytest

from scoring.engine.cli import main

BICOCCA = "Bicocca_2009-02-25b"


def cli(capsys, *args: str) -> tuple[int, dict, str, str]:
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, (json.loads(out) if code == 0 else {}), out, err


@pytest.fixture
def files(tmp_path):
    def write(name: str, text: str) -> str:
        path = tmp_path / name
        path.write_text(text)
        return str(path)

    return write


def test_all_on_bicocca_equals_ate_and_rpe(capsys, rawseeds):
    folder = rawseeds / BICOCCA
    gt = str(folder / f"{BICOCCA}-GT-extended.csv")
    est = str(folder / "GraphSLAM Laser.csv")
    relations = str(folder / f"{BICOCCA}.relations")
    code, together, _, _ = cli(capsys, "all", "--gt", gt, "--est", est, "--relations", relations)
    assert code == 0 and list(together) == ["ate", "rpe"]
    _, alone, _, _ = cli(capsys, "ate", "--gt", gt, "--est", est)
    assert together["ate"] == alone
    _, alone, _, _ = cli(capsys, "rpe", "--est", est, "--relations", relations)
    assert together["rpe"] == alone
    # Without relations, RPE takes the poseGT's consecutive pairs, as `rpe --gt` does.
    code, together, _, _ = cli(capsys, "all", "--gt", gt, "--est", est)
    _, alone, _, _ = cli(capsys, "rpe", "--est", est, "--gt", gt)
    assert code == 0 and together["rpe"] == alone
    assert together["rpe"]["relations_used"] == 6579


def test_all_on_synthetic_files_equals_every_single_command(capsys, files):
    gt = files("gt.csv", "0,0,0,0\n1,1,0,0.1\n2,2,0.5,0.2\n3,3,1,0.2\n4,4,1,0.3\n")
    est = files("est.csv", "0,0,0,0\n1,0.9,0.1,0.1\n2,2.1,0.4,0.25\n3,3,1.1,0.2\n4,4.2,1,0.3\n")
    corners = files("corners.txt", "id x y\n1 0 0\n2 3 0\n3 0 4\n")
    features = files("features.txt", "10 0 0\n20 3.3 0\n30 0 4\n")
    associations = files("associations.txt", "1 10\n2 20\n3 30\n")
    rec = files("rec.csv", "1 0.5\n2 1.0\n3 1.5\n4 2.0\n")
    map_files = ["--features", features, "--associations", associations]
    code, together, _, _ = cli(
        capsys,
        *("all", "--gt", gt, "--est", est, "--unknown-scale", "--scale", "1.5"),
        *(*map_files, "--mapping-gt", corners, "--rec", rec),
    )
    assert code == 0 and list(together) == ["ate", "rpe", "me", "rec"]
    singles = {
        "ate": ("ate", "--gt", gt, "--est", est, "--unknown-scale"),
        "rpe": ("rpe", "--est", est, "--gt", gt, "--scale", "1.5"),
        "me": ("me", "--corners", corners, *map_files, "--unknown-scale"),
        "rec": ("rec", "--rec", rec),
    }
    for measure, argv in singles.items():
        code, alone, _, _ = cli(capsys, *argv)
        assert code == 0 and together[measure] == alone, measure
    # One measure alone: only its block.
    code, together, _, _ = cli(capsys, "all", "--rec", rec)
    assert code == 0 and list(together) == ["rec"]


def test_all_refuses_bad_input_with_file_line_reason_and_prints_nothing(capsys, files):
    gt = files("gt.csv", "0,0,0,0\n1,1,0,0\n2,2,0,0\n")
    bad = files("est.csv", "0,0,0,0\n1,1,0,0\n2,2,x,0\n")
    rec = files("rec.csv", "1 0.5\n2 1.0\n")
    code, _, out, err = cli(capsys, "all", "--gt", gt, "--est", bad, "--rec", rec)
    assert code == 2 and out == ""
    assert err.startswith("est.csv:3: field 3 is not a number: 'x' (the y column)")
    code, _, out, err = cli(capsys, "all", "--features", rec)
    assert code == 2 and out == "" and "--mapping-gt" in err
    code, _, out, err = cli(capsys, "all")
    assert code == 2 and out == "" and err.startswith("nothing to score")


def test_all_as_a_process_reads_each_file_once_and_exits_2_on_bad_input(files):
    gt = files("gt.csv", "0,0,0,0\n1,1,0,0\n2,2,0,0\n3,3,0,0\n")
    est = files("est.csv", "0 0 0 0\n1 1 0 0\n2 2 0 0\n3 3 0\n")
    process = subprocess.run(
        [sys.executable, "-m", "scoring", "all", "--gt", gt, "--est", est],
        capture_output=True,
        text=True,
        check=False,
    )
    assert process.returncode == 2 and process.stdout == ""
    assert process.stderr.startswith(
        "est.csv:4: expected 4 columns (timestamp, x, y, theta), found 3"
    )
