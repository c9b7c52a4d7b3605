"""scoring/charts.py: the figure builders every page with a plot draws with, apart from views."""

from __future__ import annotations

import ast
import base64
import json
from pathlib import Path

import numpy as np

from scoring import charts

ROOT = Path(__file__).resolve().parents[2]
APPS = ("catalog", "groundtruth", "portal", "scoring", "submissions")


def _imported(path: Path) -> set[str]:
    """Every module `path` imports, at module level or inside a function."""
    names = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names.update(alias.name for alias in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            names.add(node.module)
    return names


def _is_view_module(module: str) -> bool:
    parts = module.split(".")
    return "views" in parts[1:] or parts[-1] == "views"


def _views_package(module: str) -> str:
    """`app.views` for a module of an app's views package ("" for any other module)."""
    parts = module.split(".")
    return ".".join(parts[:2]) if len(parts) > 2 and parts[1] == "views" else ""


def test_no_module_imports_a_view_module_but_the_urls():
    # Figures, view-models and helpers are imported from where they live, never from a view;
    # the modules of one views package (a view and its steps) may import each other.
    offenders = []
    for app in APPS:
        for path in sorted((ROOT / app).rglob("*.py")):
            if (
                "migrations" in path.parts
                or path.name == "urls.py"
                or path.name.endswith("_urls.py")
            ):
                continue
            own = ".".join(path.relative_to(ROOT).with_suffix("").parts)
            for module in _imported(path):
                sibling = _views_package(own) != "" and module.startswith(_views_package(own))
                if module.split(".")[0] in APPS and _is_view_module(module) and module != own:
                    if sibling:
                        continue
                    offenders.append(f"{path.relative_to(ROOT)} imports {module}")
    assert offenders == []


def test_the_figure_builders_read_no_database_and_no_file():
    imported = _imported(ROOT / "scoring" / "charts.py")
    reads = [m for m in imported if m.endswith((".models", ".selectors", ".services", ".storage"))]
    assert reads == [] and not any(m.startswith("groundtruth") for m in imported)


def test_one_stride_thins_every_plotted_line():
    n = 123_457
    assert charts.every(n) == slice(None, None, 25)
    assert len(range(n)[charts.every(n)]) <= charts.MAX_POINTS
    assert len(range(n)[charts.every(n, charts.MAX_COMPARE_POINTS)]) <= charts.MAX_COMPARE_POINTS
    assert charts.every(10) == slice(None, None, 1)
    t = np.arange(10_000.0)
    lines = [charts.every(len(t)), charts.every(len(t), charts.MAX_COMPARE_POINTS)]
    assert [len(t[keep]) for keep in lines] == [5_000, 2_500]


def _figure_of(html: str) -> dict:
    spec = html.split('data-plotly-for="', 1)[1].split(">", 1)[1].rsplit("</script>", 1)[0]
    return json.loads(spec)


def _values(column: object) -> list:
    """A trace's column: a list, or plotly's typed array (`{"dtype", "bdata"}`)."""
    if isinstance(column, dict):
        return np.frombuffer(base64.b64decode(column["bdata"]), dtype=column["dtype"]).tolist()
    return list(column)


def test_the_consistency_chart_draws_each_path_its_conflicts_and_their_places():
    from scoring.engine.consistency import Component, check_consistency, consistency_chart
    from scoring.engine.data import Trajectory

    t = np.arange(101.0)
    a = Component("A", Trajectory(t=t, xy=np.column_stack([t + 0.5, np.full(101, 0.5)])))
    b = Component("B", Trajectory(t=t, xy=np.column_stack([100.5 - t, np.full(101, 0.5)])))
    result = check_consistency([a, b], range_m=10.0, window_s=10.0)
    chart = charts.consistency_chart(consistency_chart([a, b], result), div_id="mr")
    traces = _figure_of(chart.html)["data"]
    assert [trace["name"] for trace in traces] == [
        "A",
        "A in conflict",
        "B",
        "B in conflict",
        "conflict",
    ]
    assert len(_values(traces[0]["x"])) == 101
    assert _values(traces[1]["customdata"]) == list(np.arange(40.0, 61.0))  # 40 s to 60 s
    assert (_values(traces[4]["x"]), _values(traces[4]["y"]), traces[4]["text"]) == (
        [50.5],
        [0.5],
        ["A / B: 40.0–60.0 s"],
    )
    assert chart.note == "1 conflict(s)"
    clear = check_consistency([a, Component("B", b.ground_truth, 200.0)])
    assert charts.consistency_chart(consistency_chart([a, b], clear), div_id="x").note == (
        "no conflict: consistent"
    )
