"""`rawseeds-score … --plot FILE`: the BS page's charts in one offline HTML file, static images
where kaleido is installed, and a clear message (exit 2, before scoring) when a part is missing.
The page is opened in Chromium by tests/browser/test_offline_plot_in_browser.py."""

from __future__ import annotations

import base64
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from scoring.engine import readers
from scoring.engine.ate import ate
from scoring.engine.cli import main
from scoring.engine.thinning import column_extremes

BICOCCA = "Bicocca_2009-02-25b"


def _figures(page: str) -> dict[str, dict]:
    block = re.search(r'<script type="application/json" id="figures">(.*?)</script>', page, re.S)
    assert block is not None
    return json.loads(block.group(1))


def _values(column: object) -> np.ndarray:
    """A trace's column: a list, or plotly's typed array (`{"dtype", "bdata"}`)."""
    if isinstance(column, dict):
        return np.frombuffer(base64.b64decode(column["bdata"]), dtype=column["dtype"])
    return np.asarray(column, dtype=np.float64)


@pytest.fixture
def bicocca(rawseeds):
    folder = rawseeds / BICOCCA
    return folder / f"{BICOCCA}-GT-extended.csv", folder / "GraphSLAM Laser.csv"


def test_ate_plot_is_one_page_with_plotly_inlined_and_the_bs_page_charts(bicocca, tmp_path, capsys):
    gt, est = bicocca
    target = tmp_path / "ate.html"
    assert main(["ate", "--gt", str(gt), "--est", str(est), "--plot", str(target)]) == 0
    printed = json.loads(capsys.readouterr().out)
    page = target.read_text(encoding="utf-8")
    # Self-contained: plotly.js inside, no script or stylesheet fetched from anywhere.
    assert "Plotly.newPlot" in page and len(page) > 3_000_000
    assert not re.search(r"<script[^>]+src=|<link[^>]+href=", page)
    figures = _figures(page)
    assert list(figures) == ["chart-1-trajectory", "chart-2-ate-errors"]
    trajectory = figures["chart-1-trajectory"]["data"]
    assert [trace["name"] for trace in trajectory] == [gt.name, "estimate after RT"]
    # The errors drawn are the engine's, thinned as the BS page thins them (each pixel
    # column's extremes), in float32.
    expected = ate(readers.read_estimate(est), readers.read_ground_truth(gt))
    drawn = _values(figures["chart-2-ate-errors"]["data"][0]["y"])
    kept = column_extremes(expected.t, expected.errors)
    np.testing.assert_allclose(
        drawn[~np.isnan(drawn)], expected.errors[kept].astype(np.float32), rtol=0, atol=0
    )
    assert f"{printed['translation']['mean']}" in page  # the printed figures, under the charts


def test_each_measure_draws_its_charts(tmp_path, capsys):
    def write(name: str, text: str) -> str:
        (tmp_path / name).write_text(text)
        return str(tmp_path / name)

    corners = write("corners.txt", "a 0 0\nb 4 0\nc 4 3\nd 0 3\n")
    features = write("features.txt", "1 0.1 0\n2 4 0.1\n3 4.1 3\n4 0 2.9\n")
    pairs = write("pairs.txt", "a 1\nb 2\nc 3\nd 4\n")
    rec_log = write("rec.txt", "".join(f"{t} {0.5 * t**1.2:.6f}\n" for t in range(1, 30)))
    gt = write("gt.txt", "".join(f"{t} {t} {t % 3} 0\n" for t in range(10)))
    runs = write("run.txt", "".join(f"{t} {t + 0.1} {t % 3} 0\n" for t in range(4, 10)))
    cases = {
        "me": (["--corners", corners, "--features", features, "--associations", pairs], 2),
        "rec": (["--rec", rec_log], 1),
        "rpe": (["--gt", gt, "--est", runs], 1),
        "sle": (["--gt", gt, "--rt", "0,0,0", "--run", f"4:{runs}"], 1),
    }
    for command, (arguments, charts) in cases.items():
        target = tmp_path / f"{command}.html"
        assert main([command, *arguments, "--plot", str(target)]) == 0, command
        capsys.readouterr()
        assert len(_figures(target.read_text(encoding="utf-8"))) == charts, command


def test_without_plotly_the_message_names_the_extra_and_nothing_is_scored(
    bicocca, tmp_path, capsys, monkeypatch
):
    monkeypatch.setitem(sys.modules, "plotly", None)  # `import plotly` fails, as uninstalled
    gt, est = bicocca
    target = tmp_path / "ate.html"
    assert main(["ate", "--gt", str(gt), "--est", str(est), "--plot", str(target)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and not target.exists()
    assert "pip install 'rawseeds-scoring[plot]'" in err


@pytest.mark.parametrize("suffix", [".png", ".svg", ".pdf"])
def test_a_static_image_without_kaleido_says_how_to_get_it(
    bicocca, tmp_path, capsys, monkeypatch, suffix
):
    monkeypatch.setitem(sys.modules, "kaleido", None)  # whether or not it is installed here
    gt, est = bicocca
    target = tmp_path / f"ate{suffix}"
    assert main(["ate", "--gt", str(gt), "--est", str(est), "--plot", str(target)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and not target.exists()
    assert f"{target}: --plot {suffix} needs a static-image backend" in err
    assert "pip install kaleido" in err and "FILE.html" in err


def test_an_unknown_suffix_or_folder_is_refused_with_exit_2(bicocca, tmp_path, capsys):
    gt, est = bicocca
    assert main(["ate", "--gt", str(gt), "--est", str(est), "--plot", str(tmp_path / "a.jpg")])
    assert "--plot writes .html, .htm, .png, .svg, .pdf; got .jpg" in capsys.readouterr().err
    missing = tmp_path / "no" / "such" / "a.html"
    assert main(["ate", "--gt", str(gt), "--est", str(est), "--plot", str(missing)]) == 2
    assert f"{missing}: cannot write" in capsys.readouterr().err


def test_the_command_line_imports_plotly_only_for_a_plot(bicocca):
    # `python -m scoring ate` is timed whole (benchmarks/scoring.py): plotly costs about a
    # second, scipy a quarter, the consistency check and numpy.ma (np.median's NaN check)
    # about 10 ms each, logging 8 ms; ATE needs none of them.
    gt, est = bicocca
    unneeded = ["plotly", "scipy", "pyproj", "numpy.ma", "scoring.engine.consistency", "logging"]
    probe = (
        "import sys; from scoring.engine.cli import main; "
        f"code = main(['ate', '--gt', {str(gt)!r}, '--est', {str(est)!r}]); "
        f"assert code == 0; loaded = [m for m in {unneeded!r} if m in sys.modules]; "
        "assert not loaded, loaded"
    )
    run = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True)
    assert run.returncode == 0, run.stderr


def test_static_images_are_one_file_per_chart_named_as_evo_does(
    bicocca, tmp_path, capsys, monkeypatch
):
    # A stand-in for kaleido (not installed here): what is tested is our naming and our
    # handling of the backend's failure, not the backend.
    import types

    import plotly.graph_objects as go

    written: list[tuple[str, int, int]] = []

    def write_image(figure, path, width, height):
        written.append((path, width, height))
        if "fail" in path:
            raise ValueError("Chrome not found")
        Path(path).write_bytes(b"\x89PNG")

    monkeypatch.setitem(sys.modules, "kaleido", types.ModuleType("kaleido"))
    monkeypatch.setattr(go.Figure, "write_image", write_image)
    gt, est = bicocca
    assert main(["ate", "--gt", str(gt), "--est", str(est), "--plot", str(tmp_path / "a.png")]) == 0
    capsys.readouterr()
    names = [Path(path).name for path, _, _ in written]
    assert names == ["a-trajectory.png", "a-ate-errors.png"]
    assert [height for _, _, height in written] == [520, 380]
    target = tmp_path / "fail.png"
    assert main(["ate", "--gt", str(gt), "--est", str(est), "--plot", str(target)]) == 2
    err = capsys.readouterr().err
    assert f"{tmp_path / 'fail-trajectory.png'}: the static-image backend failed: Chrome" in err
