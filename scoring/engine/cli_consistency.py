"""`python -m scoring consistency`: D4.1's consistency check of a multi-robot dataset.

The verdict is a result, so the command exits 0 whether or not the dataset is consistent; a
bad file or value exits 2 as every subcommand does (`scoring.engine.cli`).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from dataclasses import dataclass

from scoring.engine.consistency_defaults import (
    DEFAULT_CELL_M,
    DEFAULT_RANGE_M,
    DEFAULT_SEARCH_S,
    DEFAULT_STEP_S,
    DEFAULT_WINDOW_S,
)
from scoring.engine.errors import MeasureError


@dataclass(frozen=True)
class ComponentArgument:
    """One `--component NAME=GT_FILE[@SHIFT_S]`."""

    name: str
    path: str
    shift_s: float


def component_argument(text: str) -> ComponentArgument:
    """Parse `NAME=GT_FILE[@SHIFT_S]`; the shift is what follows the last `@` (a file whose
    name holds `@` is given with its shift: `a=x@y.csv@0`)."""
    name, sep, rest = text.partition("=")
    if not sep or not name.strip() or not rest:
        raise argparse.ArgumentTypeError(f"expected NAME=GT_FILE[@SHIFT_S], got {text!r}")
    path, at, shift_text = rest.rpartition("@")
    if not at:
        return ComponentArgument(name=name.strip(), path=rest, shift_s=0.0)
    try:
        shift = float(shift_text)
    except ValueError:
        shift = math.nan
    if not path or not math.isfinite(shift):
        raise argparse.ArgumentTypeError(
            f"the shift after @ must be a finite number of seconds, got {text!r}"
        )
    return ComponentArgument(name=name.strip(), path=path, shift_s=shift)


def add_consistency_command(
    commands: argparse._SubParsersAction, *, positive: Callable[[str], float]
) -> None:
    p = commands.add_parser(
        "consistency", help="D4.1's consistency check of a multi-robot dataset (curators)"
    )
    p.add_argument(
        "--component",
        required=True,
        action="append",
        type=component_argument,
        metavar="NAME=GT_FILE[@SHIFT_S]",
        help="a component dataset: its poseGT in any supported format and where its first "
        "pose falls on the common timeline (seconds, default 0: all start together); repeat, "
        "two or more",
    )
    p.add_argument(
        "--range",
        type=positive,
        default=DEFAULT_RANGE_M,
        metavar="M",
        help="sensing range in metres: robots closer than this see each other "
        f"(default {DEFAULT_RANGE_M:g}, the laser's)",
    )
    p.add_argument(
        "--window",
        type=positive,
        default=DEFAULT_WINDOW_S,
        metavar="S",
        help="window in seconds: passages at most this far apart count as simultaneous "
        f"(default {DEFAULT_WINDOW_S:g})",
    )
    p.add_argument(
        "--cell",
        type=positive,
        default=DEFAULT_CELL_M,
        metavar="M",
        help=f"grid cell in metres (default {DEFAULT_CELL_M:g}; the range errs by at most two "
        "cell diagonals)",
    )
    p.add_argument(
        "--suggest-shifts",
        action="store_true",
        help=f"search each component's closest consistent shift within ±{DEFAULT_SEARCH_S:g} s "
        f"in {DEFAULT_STEP_S:g} s steps, the earliest component fixed",
    )
    p.set_defaults(handler=run_consistency)


def run_consistency(args: argparse.Namespace) -> dict[str, object]:
    # Imported here: every other subcommand would pay for them.
    from scoring.engine import readers as r
    from scoring.engine.consistency import Component, check_consistency
    from scoring.engine.consistency_shifts import suggest_shifts

    given: list[ComponentArgument] = args.component
    if len(given) < 2:
        raise MeasureError("a multi-robot dataset needs two --component or more")
    components = [
        Component(name=c.name, ground_truth=r.read_ground_truth(c.path), shift_s=c.shift_s)
        for c in given
    ]
    parameters = {"range_m": args.range, "window_s": args.window, "cell_m": args.cell}
    summary = check_consistency(components, **parameters).summary()
    summary["suggested_shifts"] = (
        suggest_shifts(components, **parameters) if args.suggest_shifts else None
    )
    return summary
