"""`rawseeds-score compare A.zip B.zip …`: saved results side by side, as evo's `evo_res`.

It prints one row per results file (`--save-results`) and one column per figure of each
measure they hold (`--format text|csv|latex`), and with `--plot FILE.html` overlays their
trajectories over the poseGT and their ATE errors over time (the portal's comparison charts).
At most MAX_COMPARED files, each read within the bounds of `scoring.engine.results`.
"""

from __future__ import annotations

import argparse
import io
import sys
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from scoring.engine import ENGINE_VERSION
from scoring.engine.errors import ScoringError
from scoring.engine.outputs import MEASURES

if TYPE_CHECKING:  # `rawseeds-score ate` imports this module: zip reading loads on use
    from scoring.engine.results import SavedResults

MAX_COMPARED = 8  # the portal's comparison holds as many, one colour each

# Each measure's columns: (label, path into its summary block).
COLUMNS: dict[str, tuple[tuple[str, tuple[str, ...]], ...]] = {
    "ate": (
        ("ATE n", ("translation", "n")),
        ("ATE mean (m)", ("translation", "mean")),
        ("ATE std (m)", ("translation", "std")),
        ("ATE rmse (m)", ("translation", "rmse")),
        ("ATE median (m)", ("translation", "median")),
        ("ATE max (m)", ("translation", "max")),
    ),
    "rpe": (
        ("RPE trans mean (m)", ("translation", "mean")),
        ("RPE trans rmse (m)", ("translation", "rmse")),
        ("RPE rot mean (rad)", ("rotation", "mean")),
        ("RPE rot rmse (rad)", ("rotation", "rmse")),
    ),
    "me": (
        ("ME mean", ("normalized", "mean")),
        ("ME std", ("normalized", "std")),
        ("ME pairs", ("pairs",)),
    ),
    "sle": (
        ("SLE mean (m)", ("translation", "mean")),
        ("SLE std (m)", ("translation", "std")),
        ("SLE runs", ("runs_provided",)),
    ),
    "rec": (
        ("REC total (s)", ("total_s",)),
        ("REC real-time factor", ("realtime_factor",)),
        ("REC growth b", ("growth_exponent",)),
        ("REC shape", ("shape",)),
    ),
}


class CompareError(ScoringError):
    """A comparison that cannot be made (exit 2)."""


@dataclass(frozen=True)
class Table:
    """The comparison: a header and one row per results file (None where a file lacks it)."""

    header: tuple[str, ...]
    rows: tuple[tuple[str, tuple[object, ...]], ...]


def add_compare_command(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser("compare", help="saved results side by side (as evo_res)")
    p.add_argument("results", nargs="+", metavar="RESULTS.zip", help="files of --save-results")
    p.add_argument("--format", choices=("text", "csv", "latex"), default="text")
    p.add_argument(
        "--measure",
        action="append",
        choices=MEASURES,
        help="only these measures' columns (repeat; default: every measure the files hold)",
    )
    p.add_argument(
        "--plot", metavar="FILE", help="overlay the trajectories and ATE errors: FILE.html"
    )
    p.set_defaults(handler=compare_command)


def compare_command(args: argparse.Namespace) -> str:
    if len(args.results) > MAX_COMPARED:
        raise CompareError(f"compare takes at most {MAX_COMPARED} results files")
    from scoring.engine.results import load_results

    saved = [load_results(path) for path in args.results]
    names = _names([s.name for s in saved])
    table = compare_table(saved, names, measures=args.measure)
    sources = {_gt_digest(s) for s in saved} - {None}  # None: scored without --gt (rpe)
    if len(sources) > 1:
        note = "note: these results were scored against different ground-truth files"
        print(note, file=sys.stderr)
    if args.plot:
        _plot(args.plot, saved, names, table)
    return FORMATTERS[args.format](table)


def _names(paths: Sequence[str]) -> list[str]:
    """Each file's name, or its path where two files share a name."""
    short = [Path(p).name for p in paths]
    return [s if short.count(s) == 1 else p for s, p in zip(short, paths, strict=True)]


def compare_table(
    saved: Sequence[SavedResults], names: Sequence[str], *, measures: Sequence[str] | None = None
) -> Table:
    """The figures of each measure any file holds (or those asked), one row per file."""
    held = [m for m in MEASURES if any(m in s.measures for s in saved)]
    chosen = [m for m in held if measures is None or m in measures]
    if not chosen:
        raise CompareError("these results hold none of the measures asked for")
    columns = [(m, label, path) for m in chosen for label, path in COLUMNS[m]]
    rows = []
    for name, result in zip(names, saved, strict=True):
        values = []
        for measure, _, path in columns:
            output = result.measures.get(measure)
            values.append(_lookup(output.summary, path) if output is not None else None)
        rows.append((name, tuple(values)))
    return Table(("results", *(label for _, label, _ in columns)), tuple(rows))


def _lookup(block: Mapping[str, object], path: tuple[str, ...]) -> object:
    value: object = block
    for key in path:
        if not isinstance(value, Mapping):
            return None
        value = value.get(key)
    return value if isinstance(value, int | float | str) else None


def _cell(value: object, *, exact: bool = False) -> str:
    if value is None:
        return ""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return str(value)
    if isinstance(value, int):
        return str(value)
    return repr(float(value)) if exact else f"{value:.6g}"


def format_text(table: Table) -> str:
    cells = [list(table.header)] + [
        [name, *((_cell(v) or "—") for v in values)] for name, values in table.rows
    ]
    widths = [max(len(row[i]) for row in cells) for i in range(len(table.header))]
    lines = []
    for index, row in enumerate(cells):
        first = row[0].ljust(widths[0])
        rest = [cell.rjust(width) for cell, width in zip(row[1:], widths[1:], strict=True)]
        lines.append("  ".join([first, *rest]).rstrip())
        if index == 0:
            lines.append("  ".join("-" * w for w in widths))
    return "\n".join(lines) + "\n"


def format_csv(table: Table) -> str:
    import csv

    out = io.StringIO()
    writer = csv.writer(out, lineterminator="\n")
    writer.writerow(table.header)
    for name, values in table.rows:
        writer.writerow([name, *(_cell(v, exact=True) for v in values)])
    return out.getvalue()


def format_latex(table: Table) -> str:
    from scoring.engine.latex import latex_text

    spec = "l" + "r" * (len(table.header) - 1)
    lines = [
        f"% rawseeds-score compare (engine {ENGINE_VERSION}); needs \\usepackage{{booktabs}}",
        f"\\begin{{tabular}}{{{spec}}}",
        "\\toprule",
        " & ".join(latex_text(h) for h in table.header) + " \\\\",
        "\\midrule",
    ]
    for name, values in table.rows:
        cells = [latex_text(name), *(latex_text(_cell(v)) or "--" for v in values)]
        lines.append(" & ".join(cells) + " \\\\")
    lines += ["\\bottomrule", "\\end{tabular}"]
    return "\n".join(lines) + "\n"


FORMATTERS = {"text": format_text, "csv": format_csv, "latex": format_latex}


def _gt_input(result: SavedResults) -> Mapping[str, object]:
    """What the results' settings say of the poseGT file (`--gt`): path, sha256, bytes."""
    inputs = result.settings.get("inputs")
    gt = inputs.get("gt") if isinstance(inputs, Mapping) else None
    return gt if isinstance(gt, Mapping) else {}


def _gt_digest(result: SavedResults) -> object:
    return _gt_input(result).get("sha256")


@dataclass(frozen=True)
class _Line:
    """One compared result on the overlay charts (figures.ComparedLine)."""

    name: str
    color: str
    arrays: Mapping[str, np.ndarray]
    pose_key: object
    pose_label: str


def _plot(path: str, saved: Sequence[SavedResults], names: Sequence[str], table: Table) -> None:
    from scoring.engine.plotfile import check_plot_target, write_plot

    check_plot_target(path)
    from scoring.engine import figures

    palette = figures.COMPARE_PALETTE
    lines = [
        _line(name, result, palette[index % len(palette)])
        for index, (name, result) in enumerate(zip(names, saved, strict=True))
        if "estimate_xy" in getattr(result.measures.get("ate"), "arrays", {})
    ]
    if not lines:
        raise CompareError("none of these results holds ATE's arrays: nothing to overlay")
    drawn = [
        figures.Drawn(
            "Trajectories over the poseGT, after RT",
            figures.trajectory_figure(lines),
            "trajectories",
            "each estimate is drawn at the poseGT timestamps it was scored at",
            figures.MAP_HEIGHT_PX,
        ),
        figures.Drawn("ATE error over time", figures.error_figure(lines), "ate-errors"),
    ]
    labels = table.header[1:]
    printed = {name: dict(zip(labels, values, strict=True)) for name, values in table.rows}
    title = f"rawseeds-score compare: {len(saved)} results"
    subtitle = "the portal's comparison charts, one line per results file"
    write_plot(path, drawn, title=title, subtitle=subtitle, printed=printed)


def _line(name: str, result: SavedResults, color: str) -> _Line:
    import html  # lazily: `rawseeds-score ate` imports this module

    gt_file = Path(str(_gt_input(result).get("path", ""))).name
    return _Line(
        name=html.escape(name, quote=False),  # plotly.js reads a few tags in legend names
        color=color,
        arrays=result.measures["ate"].arrays,
        pose_key=_gt_digest(result),
        pose_label=f"poseGT {gt_file}".strip(),
    )
