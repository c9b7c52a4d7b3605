"""`rawseeds-score compare A.zip B.zip …`: one row per saved result with the engine's own
numbers, as text, CSV and LaTeX; the overlay plot; exit 2 on what cannot be compared."""

from __future__ import annotations

import csv
import io
import json
import re

import numpy as np
import pytest

from scoring.engine import readers
from scoring.engine.ate import ate
from scoring.engine.cli import main
from scoring.engine.cli_compare import MAX_COMPARED

BICOCCA = "Bicocca_2009-02-25b"


@pytest.fixture(scope="module")
def saved(rawseeds, tmp_path_factory):
    """Two results against one poseGT: GraphSLAM's estimate, and that estimate with 5 cm
    of seeded noise on x and y; with the ATE each should have, computed by the engine."""
    folder = tmp_path_factory.mktemp("compare")
    gt = rawseeds / BICOCCA / f"{BICOCCA}-GT-extended.csv"
    est = rawseeds / BICOCCA / "GraphSLAM Laser.csv"
    table = np.loadtxt(est, delimiter=",", ndmin=2)
    table[:, 1:3] += np.random.default_rng(7).normal(0.0, 0.05, (len(table), 2))
    noisy = folder / "noisy_laser.csv"
    np.savetxt(noisy, table, fmt="%.6f", delimiter=",")
    paths, expected = [], []
    for name, estimate in (("graphslam.zip", est), ("noisy_laser.zip", noisy)):
        target = folder / name
        code = main(["ate", "--gt", str(gt), "--est", str(estimate), "--save-results", str(target)])
        assert code == 0
        paths.append(str(target))
        expected.append(ate(readers.read_estimate(estimate), readers.read_ground_truth(gt)))
    return paths, expected


def test_csv_has_a_row_per_result_with_the_engines_numbers(saved, capsys):
    capsys.readouterr()
    paths, expected = saved
    assert main(["compare", *paths, "--format", "csv"]) == 0
    rows = list(csv.DictReader(io.StringIO(capsys.readouterr().out)))
    assert [row["results"] for row in rows] == ["graphslam.zip", "noisy_laser.zip"]
    for row, result in zip(rows, expected, strict=True):
        stats = result.translation
        assert int(row["ATE n"]) == stats.n == len(result.errors)
        assert float(row["ATE mean (m)"]) == stats.mean == pytest.approx(result.errors.mean())
        assert float(row["ATE rmse (m)"]) == pytest.approx(np.sqrt(np.mean(result.errors**2)))
        assert float(row["ATE max (m)"]) == result.errors.max()
        assert float(row["ATE median (m)"]) == pytest.approx(np.median(result.errors))
    # Noise on the estimate makes the ATE worse; the published 0.3858 m stays GraphSLAM's.
    assert float(rows[0]["ATE mean (m)"]) == pytest.approx(0.3858, abs=5e-5)
    assert float(rows[1]["ATE mean (m)"]) > float(rows[0]["ATE mean (m)"])


def test_text_and_latex_show_both_rows(saved, capsys):
    capsys.readouterr()
    paths, expected = saved
    assert main(["compare", *paths]) == 0
    out, err = capsys.readouterr()
    assert err == ""  # one poseGT file: no note that they differ
    text = out.splitlines()
    assert text[0].split()[:3] == ["results", "ATE", "n"]
    assert text[2].split()[:2] == ["graphslam.zip", str(expected[0].translation.n)]
    assert text[2].split()[2] == f"{expected[0].translation.mean:.6g}"
    assert text[3].split()[2] == f"{expected[1].translation.mean:.6g}"
    assert main(["compare", *paths, "--format", "latex"]) == 0
    latex = capsys.readouterr().out
    assert "\\begin{tabular}{lrrrrrr}\n" in latex and "\\bottomrule" in latex  # 1 + 6 columns
    row = next(line for line in latex.splitlines() if line.startswith("noisy"))
    assert row.startswith("noisy\\_laser.zip & ")
    assert f"& {expected[1].translation.mean:.6g} &" in row and row.endswith(" \\\\")


def test_the_overlay_plot_draws_each_result_over_one_posegt(saved, tmp_path, capsys):
    paths, _ = saved
    target = tmp_path / "compare.html"
    assert main(["compare", *paths, "--plot", str(target)]) == 0
    capsys.readouterr()
    page = target.read_text(encoding="utf-8")
    block = re.search(r'<script type="application/json" id="figures">(.*?)</script>', page, re.S)
    figures = json.loads(block.group(1))
    trajectories = figures["chart-1-trajectories"]["data"]
    assert [trace["meta"] for trace in trajectories] == ["poseGT", "bs", "bs"]
    assert [t["name"] for t in trajectories[1:]] == ["graphslam.zip", "noisy_laser.zip"]
    assert trajectories[0]["name"] == f"poseGT {BICOCCA}-GT-extended.csv"
    assert len(figures["chart-2-ate-errors"]["data"]) == 2


def test_results_against_other_ground_truth_are_noted(saved, rawseeds, tmp_path, capsys):
    paths, _ = saved
    other = tmp_path / "against-groundtruth.zip"
    gt = rawseeds / BICOCCA / f"{BICOCCA}-GROUNDTRUTH.csv"
    est = rawseeds / BICOCCA / "GraphSLAM Laser.csv"
    assert main(["ate", "--gt", str(gt), "--est", str(est), "--save-results", str(other)]) == 0
    capsys.readouterr()
    assert main(["compare", paths[0], str(other)]) == 0
    err = capsys.readouterr().err
    assert err == "note: these results were scored against different ground-truth files\n"


def test_what_cannot_be_compared_exits_2(saved, tmp_path, capsys):
    paths, _ = saved
    assert main(["compare", *([paths[0]] * (MAX_COMPARED + 1))]) == 2
    assert f"at most {MAX_COMPARED} results files" in capsys.readouterr().err
    assert main(["compare", *paths, "--measure", "rpe"]) == 2
    assert "none of the measures asked for" in capsys.readouterr().err
    assert main(["compare", paths[0], str(tmp_path / "missing.zip")]) == 2
    assert "missing.zip: cannot read" in capsys.readouterr().err
    with pytest.raises(SystemExit) as usage:
        main(["compare", *paths, "--format", "xlsx"])
    assert usage.value.code == 2
