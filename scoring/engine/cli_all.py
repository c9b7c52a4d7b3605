"""`python -m scoring all`: every measure the given files allow, in one process.

What a worker does for one BS, and what a researcher wants after a run: ATE from `--gt` and
`--est`, RPE from `--est` and `--relations` (or the poseGT's consecutive pairs), ME from
`--features`, `--associations` and `--mapping-gt`, REC from `--rec`. It prints one JSON object
whose blocks (`ate`, `rpe`, `me`, `rec`) are exactly what the single subcommands print, since
each block is made by that subcommand's own handler; a file given to several measures is read
once. Any bad file or value exits 2 with `file:line: reason`, and nothing is printed.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Mapping

from scoring.engine.errors import ScoringError

Handler = Callable[[argparse.Namespace], dict[str, object]]


class AllUsageError(ScoringError):
    """`all` was given no set of files that makes a measure."""


def _wants_ate(args: argparse.Namespace) -> bool:
    return args.gt is not None and args.est is not None


def _wants_rpe(args: argparse.Namespace) -> bool:
    return args.est is not None and (args.relations is not None or args.gt is not None)


def _wants_me(args: argparse.Namespace) -> bool:
    given = [args.features, args.associations, args.corners]
    if any(path is not None for path in given) and not all(path is not None for path in given):
        raise AllUsageError("ME needs --features, --associations and --mapping-gt together")
    return all(path is not None for path in given)


def _wants_rec(args: argparse.Namespace) -> bool:
    return args.rec is not None


# The measures in the order they are computed and printed, each with what makes it possible.
PLAN: tuple[tuple[str, Callable[[argparse.Namespace], bool]], ...] = (
    ("ate", _wants_ate),
    ("rpe", _wants_rpe),
    ("me", _wants_me),
    ("rec", _wants_rec),
)


def add_all_command(
    commands: argparse._SubParsersAction,
    *,
    handlers: Mapping[str, Handler],
    add_ate: Callable[[argparse.ArgumentParser], None],
    positive: Callable[[str], float],
) -> None:
    """Register `all`; `handlers` are the single subcommands' (by measure name), `add_ate`
    adds the ATE arguments (`--gt`, `--est`, formats, `--rt`, `--align…`, `--unknown-scale`,
    `--max-gap`), which `all` shares with `ate`."""
    p = commands.add_parser("all", help="every measure the given files allow, one JSON object")
    add_ate(p)  # --gt and --est not required: `all` may score a map or a REC log alone
    p.add_argument("--relations", help="RPE from relations `t1 t2 x y z roll pitch yaw`")
    p.add_argument(
        "--scale",
        type=positive,
        default=1.0,
        help="RPE: scale applied to the estimate's translations (monocular BSs)",
    )
    p.add_argument("--features", help="ME: BS features `id x y` (item 10)")
    p.add_argument("--associations", help="ME: `gt_id rec_id` pairs (item 11)")
    p.add_argument("--mapping-gt", "--corners", dest="corners", help="ME: corners `id x y`")
    p.add_argument("--rec", help="REC: `timestamp running_time`, once per second")
    p.add_argument("--dataset-start", type=float, metavar="T0", help="REC: as `rec`")
    p.add_argument("--dataset-end", type=float, metavar="T1", help="REC: as `rec`")
    # The handlers write per-item files on request; `all` prints the summaries only.
    p.set_defaults(handler=lambda args: run_all(args, handlers), errors_out=None)


def run_all(args: argparse.Namespace, handlers: Mapping[str, Handler]) -> dict[str, object]:
    """{measure: its single subcommand's JSON block} for every measure the files allow."""
    wanted = [name for name, wants in PLAN if wants(args)]
    if not wanted:
        raise AllUsageError(
            "nothing to score: give --gt and --est (ATE, RPE), --est and --relations (RPE), "
            "--features, --associations and --mapping-gt (ME), or --rec (REC)"
        )
    return {name: handlers[name](args) for name in wanted}
