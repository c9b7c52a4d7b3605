"""`--plot FILE` and `--save-results FILE.zip`, offered by every scoring subcommand.

A subcommand's handler keeps each measure it computed (`keep(args, output)`); once it has
printed nothing yet and returned its JSON, `finish` writes the plot and the results file from
what was kept. A subcommand that scores several measures (`all`) keeps one output per measure
and gets both options with no code of its own. `prepare` runs before the handler, so a plot
that could not be written (no plotly, no image backend, a bad suffix) is refused before any
scoring, with exit 2.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping, Sequence
from pathlib import Path

from scoring.engine import ENGINE_VERSION
from scoring.engine.errors import ScoringError
from scoring.engine.outputs import MeasureOutput
from scoring.engine.plotfile import check_plot_target

# Options naming files the command writes, not inputs to record in the results' settings.
_WRITTEN = ("plot", "save_results", "errors_out", "out")


class OutputError(ScoringError):
    """An output file that cannot be written (exit 2, like bad input)."""


def add_output_options(command: argparse.ArgumentParser) -> None:
    command.add_argument(
        "--plot",
        metavar="FILE",
        help="write the BS page's charts: FILE.html (one offline page; needs the plot extra, "
        "pip install 'rawseeds-scoring[plot]') or FILE.png/.svg/.pdf (needs kaleido too)",
    )
    command.add_argument(
        "--save-results",
        metavar="FILE.zip",
        help="keep the JSON, the per-item errors and the settings, for `compare`",
    )


def keeps(args: argparse.Namespace) -> bool:
    """Whether a measure's output is kept: a plot or a results file was asked for."""
    return bool(getattr(args, "plot", None) or getattr(args, "save_results", None))


def keep(args: argparse.Namespace, output: MeasureOutput) -> None:
    """Keep a measure's output for the plot and the results file (when either is asked)."""
    if keeps(args):
        args.outputs.append(output)


def wants_plot(args: argparse.Namespace) -> bool:
    return bool(getattr(args, "plot", None))


def prepare(args: argparse.Namespace) -> None:
    """Refuse outputs that could not be written, before the handler scores anything."""
    args.outputs = []
    if getattr(args, "plot", None):
        check_plot_target(args.plot)
    target = getattr(args, "save_results", None)
    if target:
        if Path(target).suffix.lower() != ".zip":
            raise OutputError("--save-results writes a .zip file", file=target)
        if not Path(target).resolve().parent.is_dir():
            raise OutputError("cannot write: its folder does not exist", file=target)


def finish(args: argparse.Namespace, printed: object, argv: Sequence[str]) -> list[Path]:
    """Write what `--plot` and `--save-results` asked for; the files written."""
    outputs = getattr(args, "outputs", [])
    if not isinstance(printed, Mapping) or not outputs:
        return []
    written = []
    if getattr(args, "plot", None):
        from scoring.engine.plotfile import drawn_for, write_plot

        title = f"rawseeds-score {args.command}: {_estimate_name(args)}"
        written += write_plot(args.plot, drawn_for(outputs), title=title, printed=printed)
    if getattr(args, "save_results", None):
        from scoring.engine.results import file_digests, save_results

        settings = {
            "command": ["rawseeds-score", *argv],
            "subcommand": args.command,
            "engine_version": ENGINE_VERSION,
            "inputs": file_digests(_inputs(args)),
        }
        try:
            save_results(args.save_results, printed=printed, outputs=outputs, settings=settings)
        except OSError as error:
            raise OutputError(f"cannot write: {error.strerror}", file=args.save_results) from None
        written.append(Path(args.save_results))
    return written


def _inputs(args: argparse.Namespace) -> dict[str, str]:
    """The options that named an input file, and the file."""
    found = {}
    for option, value in sorted(vars(args).items()):
        if option in _WRITTEN:
            continue
        if isinstance(value, str) and Path(value).is_file():
            found[option] = value
        elif isinstance(value, list):  # repeated options: `--run T_KIDNAP:FILE`
            for index, text in enumerate(v for v in value if isinstance(v, str)):
                path = text.partition(":")[2] or text
                if Path(path).is_file():
                    found[f"{option}[{index}]"] = path
    return found


def _estimate_name(args: argparse.Namespace) -> str:
    for option in ("est", "features", "rec"):
        value = getattr(args, option, None)
        if isinstance(value, str):
            return Path(value).name
    return args.command
