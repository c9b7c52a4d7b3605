"""`python -m scoring`: JSON on stdout and exit 0, or `file:line: reason` on stderr and exit 2."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from scoring.engine import readers
from scoring.engine.ate import ate
from scoring.engine.cli import main
from scoring.engine.stats import STATS_KEYS

BICOCCA = "Bicocca_2009-02-25b"


def run(*args: str) -> tuple[int, dict, str]:
    process = subprocess.run(
        [sys.executable, "-m", "scoring", *args], capture_output=True, text=True, check=False
    )
    payload = json.loads(process.stdout) if process.returncode == 0 else {}
    return process.returncode, payload, process.stderr


def cli(capsys, *args: str) -> tuple[int, dict, str]:
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, (json.loads(out) if code == 0 else {}), err


@pytest.fixture
def files(tmp_path):
    def write(name: str, text: str) -> str:
        path = tmp_path / name
        path.write_text(text)
        return str(path)

    return write


def test_ate_prints_what_the_engine_computes_and_writes_per_instant_errors(rawseeds, tmp_path):
    gt = rawseeds / BICOCCA / f"{BICOCCA}-GT-extended.csv"
    est = rawseeds / BICOCCA / "GraphSLAM Laser.csv"
    errors_out = tmp_path / "ate.txt"
    code, printed, _ = run(
        "ate", "--gt", str(gt), "--est", str(est), "--errors-out", str(errors_out)
    )
    assert code == 0
    expected = ate(readers.read_estimate(est), readers.read_ground_truth(gt))
    assert printed["translation"] == pytest.approx(expected.translation.to_dict())
    assert printed["rt"] == pytest.approx(expected.rt.to_dict())
    assert set(printed) >= {"translation", "rotation", "rt", "coverage"}
    assert tuple(printed["translation"]) == STATS_KEYS
    assert tuple(printed["rotation"]) == STATS_KEYS
    assert printed["gt_source"] == "trajectory"
    table = np.loadtxt(errors_out)
    np.testing.assert_allclose(table[:, 0], expected.t, atol=1e-6)
    np.testing.assert_allclose(table[:, 1], expected.errors, atol=1e-9)


def test_ate_with_a_given_rt_and_an_interval(capsys, files):
    gt = files("gt.csv", "0,0,0,0\n1,1,0,0\n2,2,0,0\n3,3,0,0\n")
    est = files("est.csv", "0,0,0,0\n1,0,1,0\n2,0,2,0\n3,0,3,0\n")
    code, printed, _ = cli(
        capsys, "ate", "--gt", gt, "--est", est, "--rt", "0,0,-1.5707963267948966"
    )
    assert code == 0 and printed["translation"]["max"] == pytest.approx(0.0, abs=1e-12)
    assert printed["rt"]["scale"] == 1.0
    code, printed, _ = cli(
        capsys, "ate", "--gt", gt, "--est", est, "--align", "trajectory", "--align-interval", "0,2"
    )
    assert code == 0 and printed["alignment"]["interval"] == [0.0, 2.0]
    assert printed["alignment"]["pairs"] == 3


def test_unknown_scale_is_reported_as_the_factor_applied_to_the_bs(capsys, files):
    gt = files("gt.csv", "0,0,0,0\n1,2,0,0\n2,4,2,0\n3,4,4,0\n")
    est = files("est.csv", "0,0,0,0\n1,1,0,0\n2,2,1,0\n3,2,2,0\n")
    code, printed, _ = cli(capsys, "ate", "--gt", gt, "--est", est, "--unknown-scale")
    assert code == 0
    assert printed["rt"]["scale"] == pytest.approx(2.0)
    assert printed["translation"]["max"] == pytest.approx(0.0, abs=1e-9)


def test_rpe_with_relations_and_with_gt(capsys, rawseeds):
    est = str(rawseeds / BICOCCA / "GraphSLAM Laser.csv")
    relations = str(rawseeds / BICOCCA / f"{BICOCCA}.relations")
    code, printed, _ = cli(capsys, "rpe", "--est", est, "--relations", relations)
    assert code == 0
    for block in ("translation", "rotation"):
        assert tuple(printed[block]) == (*STATS_KEYS, "mean_sq", "mean_abs")
    assert printed["relations_used"] > 9000
    gt = str(rawseeds / BICOCCA / f"{BICOCCA}-GT-extended.csv")
    code, printed, _ = cli(capsys, "rpe", "--est", est, "--gt", gt)
    assert code == 0 and printed["relations_used"] == 6579  # every consecutive pair


def test_me_align_and_rec(capsys, files):
    corners = files("corners.txt", "# mappingGT\nid x y\n1 0 0\n2 3 0\n3 0 4\n")
    features = files("features.txt", "10 0 0\n20 3.3 0\n30 0 4\n")
    associations = files("associations.txt", "1 10\n2 20\n3 30\n")
    code, printed, _ = cli(
        capsys, "me", "--corners", corners, "--features", features, "--associations", associations
    )
    assert code == 0
    assert set(printed) >= {"normalized", "pairs", "scale"}
    assert printed["pairs"] == 3 and printed["scale"] == 1.0
    assert printed["normalized"]["max"] == pytest.approx(0.1)
    code, printed, _ = cli(
        capsys,
        "align",
        "--corners",
        corners,
        "--features",
        features,
        "--associations",
        associations,
    )
    assert code == 0
    assert [row["gt_id"] for row in printed["residuals"]] == ["1", "2", "3"]
    assert printed["mirrored_better"] is False
    rec = files("rec.csv", "1 0.5\n2 1.0\n3 1.5\n4 2.0\n")
    code, printed, _ = cli(capsys, "rec", "--rec", rec)
    assert code == 0
    assert set(printed) >= {"total_s", "realtime_factor", "growth_exponent", "shape"}
    assert printed["realtime_factor"] == pytest.approx(0.5)
    assert printed["shape"] == "linear"


def test_sle_with_two_runs(capsys, files):
    gt = files("gt.csv", "".join(f"{t},{t},0,0\n" for t in range(10)))
    run_a = files("a.csv", "".join(f"{t},{t},0.1,0\n" for t in range(2, 10)))
    run_b = files("b:odd name.csv", "".join(f"{t},{t},0.3,0\n" for t in range(5, 10)))
    code, printed, _ = cli(
        capsys,
        "sle",
        "--gt",
        gt,
        "--rt",
        "0,0,0",
        "--run",
        f"2:{run_a}",
        "--run",
        f"5.0:{run_b}",
        "--expected-runs",
        "10",
    )
    assert code == 0
    assert [run["scored"] for run in printed["runs"]] == [8, 5]
    assert printed["translation"]["mean"] == pytest.approx((8 * 0.1 + 5 * 0.3) / 13)
    assert printed["runs_share"] == pytest.approx(0.2)


def test_bad_file_is_reported_with_file_line_and_reason_and_exit_2(files):
    gt = files("gt.csv", "0,0,0,0\n1,1,0,0\n")
    est = files("est.csv", "# header comment\n0,0,0,0\n1,abc,0,0\n")
    code, _, err = run("ate", "--gt", gt, "--est", est)
    assert code == 2
    assert err.strip() == "est.csv:3: field 2 is not a number: 'abc' (the x column)"


def test_measure_errors_and_bad_options_also_exit_2(capsys, files):
    gt = files("gt.csv", "0,0,0,0\n1,1,0,0\n")
    late = files("late.csv", "5,0,0,0\n6,1,0,0\n")
    code, _, err = cli(capsys, "ate", "--gt", gt, "--est", late, "--rt", "0,0,0")
    assert code == 2 and err.startswith("late.csv: no ground-truth timestamp")
    code, _, err = cli(capsys, "ate", "--gt", gt, "--est", gt, "--rt", "1,2")
    assert code == 2 and "--rt" in err
    code, _, err = cli(
        capsys, "ate", "--gt", gt, "--est", gt, "--rt", "0,0,0", "--align", "trajectory"
    )
    assert code == 2 and "either --rt or --align" in err
    code, _, err = cli(capsys, "rec", "--rec", str(files("x", "1 1\n")) + ".missing")
    assert code == 2 and "cannot read" in err


def test_corners_from_a_segment_map_round_trip_to_a_corner_file(capsys, files, tmp_path):
    # A 6 m × 4 m room drawn as four 3D wall segments (z is dropped: projected on the floor).
    walls = files(
        "walls.txt",
        "0 0 1.2 6 0 0.1\n6 0.1 0 6 4 2\n6 4 0 0 4 0\n0 4 3 0 0.1 0\n",
    )
    out = tmp_path / "corners.txt"
    code, printed, _ = cli(capsys, "corners", "--segments", walls, "--out", str(out))
    assert code == 0 and printed["n"] == 4
    corners = readers.read_landmarks(out)
    np.testing.assert_allclose(
        sorted(map(tuple, np.round(corners.xy, 9))), [(0, 0), (0, 4), (6, 0), (6, 4)], atol=1e-9
    )


def test_me_and_align_with_token_ids(capsys, files, tmp_path):
    corners = files("corners.txt", "id x y\nc1 0 0\nc2 3 0\nc3 0 4\n")
    features = files("features.txt", "door_1 0 0\nL2 3.3 0\n007 0 4\n")
    associations = files("associations.txt", "gt_id rec_id\nc1 door_1\nc2 L2\nc3 7.0\n")
    out = tmp_path / "me.txt"
    maps = ("--corners", corners, "--features", features, "--associations", associations)
    code, printed, err = cli(capsys, "me", *maps, "--errors-out", str(out))
    assert (code, err) == (0, "")
    assert printed["normalized"]["max"] == pytest.approx(0.1)
    assert [line.split()[:2] for line in out.read_text().splitlines()[1:]] == [
        ["c1", "c2"],
        ["c1", "c3"],
        ["c2", "c3"],
    ]
    code, printed, err = cli(capsys, "align", *maps)
    assert [(r["gt_id"], r["rec_id"]) for r in printed["residuals"]] == [
        ("c1", "door_1"),
        ("c2", "L2"),
        ("c3", "7"),
    ]


def test_a_trajectory_with_x_first_exits_2_naming_the_columns(capsys, files):
    gt = files("gt.csv", "1235640000.0 0 0 0\n1235640001.0 1 0 0\n")
    est = files("est.csv", "0.0 1235640000.0 0 0\n1.0 1235640001.0 0 0\n")
    code, _, err = cli(capsys, "ate", "--gt", gt, "--est", est)
    assert code == 2
    assert err.startswith("est.csv:1: field 1 does not look like a timestamp")


def _star(count: int) -> str:
    """`count` walls radiating from one point: every pair adjacent at its inner ends."""
    angle = np.linspace(0.0, 2 * np.pi, count, endpoint=False)
    unit = np.column_stack([np.cos(angle), np.sin(angle)])
    ends = np.hstack([0.5 * unit, 50.0 * unit])
    return "".join(f"{a:.6f} {b:.6f} {c:.6f} {d:.6f}\n" for a, b, c, d in ends)


def test_corners_refuses_too_many_corners_unless_the_bound_is_raised(capsys, files):
    walls = files("walls.txt", _star(150))
    options = ("corners", "--segments", walls, "--tolerance", "2", "--min-angle", "1")
    code, _, err = cli(capsys, *options)
    assert code == 2
    assert err.startswith("walls.txt: ") and "corners is above the limit of 5000" in err
    code, printed, _ = cli(capsys, *options, "--max-corners", "20000")
    assert code == 0 and printed["n"] > 5_000


def test_corners_refuses_a_huge_tolerance_with_the_file_and_reason(capsys, files):
    walls = files("walls.txt", _star(4))
    code, _, err = cli(capsys, "corners", "--segments", walls, "--tolerance", "1000000")
    assert code == 2
    assert err.strip() == "walls.txt: the tolerance 1e+06 m is above the limit of 10 m"


def test_the_corners_help_states_the_engines_bounds(capsys):
    from scoring.engine.maps import MAX_CORNERS, MAX_SEGMENTS

    with pytest.raises(SystemExit):
        main(["corners", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert f"default {MAX_SEGMENTS}, as the portal" in text
    assert f"default {MAX_CORNERS}, as the portal" in text


_THREADS_SEEN = """
import os
import scoring.__main__ as command
try:
    command.main(["--version"])
except SystemExit:
    pass
print(os.environ.get("OPENBLAS_NUM_THREADS"), len(os.listdir("/proc/self/task")))
"""


@pytest.mark.parametrize(("preset", "expected"), [(None, "1"), ("2", "2")])
def test_the_command_runs_numpy_on_one_blas_thread_unless_the_caller_says(preset, expected):
    """The command's matrices are 3×3: OpenBLAS's thread a core only cost it time. A
    caller's own OPENBLAS_NUM_THREADS stands."""
    env = {
        k: v for k, v in os.environ.items() if k not in ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")
    }
    if preset is not None:
        env["OPENBLAS_NUM_THREADS"] = preset
    shown = (
        subprocess.run(
            [sys.executable, "-c", _THREADS_SEEN],
            capture_output=True,
            text=True,
            env=env,
            check=True,
        )
        .stdout.splitlines()[-1]
        .split()
    )  # after the version line
    assert shown[0] == expected
    if preset is None:
        assert shown[1] == "1"  # numpy imported, and no thread beside the main one


def test_the_console_script_is_the_one_blas_thread_entry():
    from importlib.metadata import entry_points

    (script,) = entry_points(group="console_scripts", name="rawseeds-score")
    assert script.value == "scoring.__main__:main"
