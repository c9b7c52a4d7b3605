"""scoring/charts.py: the figure builders every page with a plot draws with, apart from views."""

from __future__ import annotations

import ast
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


def test_no_module_imports_a_view_module_but_the_urls():
    # Figures, view-models and helpers are imported from where they live, never from a view.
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
                if module.split(".")[0] in APPS and _is_view_module(module) and module != own:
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
