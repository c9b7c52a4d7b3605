"""`python -m scoring`: score a Benchmark Solution's files offline, exactly as the portal does.

Each subcommand prints one JSON object on stdout and exits 0. Any problem with the input goes
to stderr as `file:line: reason` and exits 2, so scripts can tell bad input from a crash.
"""

from __future__ import annotations

import argparse
import functools
import json
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from scoring.engine import ENGINE_VERSION, cli_outputs, forked
from scoring.engine import readers as r
from scoring.engine.align import RT, ScaleMode, fit_corners
from scoring.engine.ate import ate
from scoring.engine.cli_all import add_all_command
from scoring.engine.cli_compare import add_compare_command
from scoring.engine.cli_consistency import add_consistency_command
from scoring.engine.cli_outputs import add_output_options, keep, keeps, wants_plot
from scoring.engine.data import Trajectory
from scoring.engine.errors import MeasureError, ScoringError
from scoring.engine.gps import GPSConvention, gps_frame
from scoring.engine.me import me
from scoring.engine.outputs import (
    MeasureOutput,
    ate_output,
    json_default,
    me_output,
    rec_arrays,
    rpe_arrays,
    sle_arrays,
)
from scoring.engine.rec import rec
from scoring.engine.rpe import relations_from_ground_truth, rpe
from scoring.engine.sle import LocalizationRun, sle

EXIT_BAD_INPUT = 2
SCORING_COMMANDS = ("ate", "rpe", "me", "sle", "rec", "all")


class _UsageError(ScoringError):
    """A command-line value that cannot be used (reported like a file error, exit 2)."""


def _floats(text: str, count: int, what: str) -> tuple[float, ...]:
    try:
        values = tuple(float(part) for part in text.split(","))
    except ValueError:
        raise _UsageError(f"{what} must be {count} comma-separated numbers, got {text!r}") from None
    if len(values) != count or not all(np.isfinite(values)):
        raise _UsageError(f"{what} must be {count} comma-separated finite numbers, got {text!r}")
    return values


def _rt(text: str) -> RT:
    try:
        return RT.parse(text)
    except ValueError as error:
        raise _UsageError(f"--rt: {error}") from None


def _scale(args: argparse.Namespace) -> ScaleMode:
    return ScaleMode.UNKNOWN if args.unknown_scale else ScaleMode.KNOWN


def _format(text: str) -> r.Format:
    return r.Format(text)


# A file that several measures of `all` read is parsed once; the engine's arrays are read-only,
# so sharing them is safe.
@functools.lru_cache(maxsize=4)
def _ground_truth(
    path: str, fmt: r.Format, gps_convention: GPSConvention = GPSConvention.PORTAL
) -> Trajectory:
    return r.read_ground_truth(path, fmt, gps_convention=gps_convention)


@functools.lru_cache(maxsize=4)
def _estimate(path: str, fmt: r.Format) -> Trajectory:
    read = _read_ahead.pop((path, fmt), None)
    estimate = read() if read is not None else None
    return estimate if estimate is not None else r.read_estimate(path, fmt)


# The estimates a forked child is reading (`forked`): `_estimate` takes its result.
_read_ahead: dict[tuple[str, r.Format], Callable[[], Trajectory | None]] = {}


def _ground_truth_and_estimate(args: argparse.Namespace) -> tuple[Trajectory, Trajectory]:
    """The poseGT and the estimate, the estimate read by a forked child meanwhile when it is
    large (two cores: the two parses at once); errors as read one after the other, the
    poseGT's first."""
    key = (args.est, args.est_format)
    if key not in _read_ahead and _estimate.cache_info().currsize == 0:
        _read_ahead[key] = forked.start(lambda: r.read_estimate(*key), args.est)
    try:
        gt = _ground_truth(args.gt, args.gt_format, args.gps_convention)
    finally:
        est = _estimate(*key)  # waits for the child, whatever the poseGT
    return gt, est


def _write_columns(
    path: str, header: str, columns: Sequence[np.ndarray], formats: Sequence[str]
) -> None:
    """Write per-item values; timestamps keep their microseconds, values get nanometres; id
    columns (text) as written."""
    table = np.empty((len(columns[0]), len(columns)), dtype=object)
    for index, column in enumerate(columns):
        array = np.asarray(column)
        table[:, index] = array if array.dtype.kind in "UO" else array.astype(np.float64)
    np.savetxt(path, table, fmt=list(formats), delimiter=" ", header=header, comments="# ")


def _cmd_ate(args: argparse.Namespace) -> dict[str, object]:
    if args.rt is not None and args.align is not None:
        raise _UsageError("give either --rt or --align, not both")
    if args.rt is not None and args.align_interval is not None:
        raise _UsageError("--align-interval applies to --align trajectory, not to --rt")
    rt = _rt(args.rt) if args.rt is not None else None
    if rt is not None and args.unknown_scale:
        raise _UsageError(
            "--unknown-scale fits the scale: use --align trajectory, or give it in --rt"
        )
    interval = None
    if args.align_interval is not None:
        interval = _floats(args.align_interval, 2, "--align-interval")
    gt, est = _ground_truth_and_estimate(args)
    gt = gps_frame(gt, est, args.gps_convention)
    result = ate(est, gt, rt=rt, fit_interval=interval, scale=_scale(args), max_gap=args.max_gap)
    if args.errors_out:
        _write_columns(
            args.errors_out, "timestamp d_j", [result.t, result.errors], ["%.6f", "%.9f"]
        )
    summary = result.summary()
    summary["gt_source"] = gt.kind
    if gt.kind == "gps":
        summary["gps_convention"] = args.gps_convention.value
    keep(args, ate_output(result, gt, summary))
    return summary


def _cmd_rpe(args: argparse.Namespace) -> dict[str, object]:
    est = _estimate(args.est, args.est_format)
    if args.relations is not None:
        relations = r.read_relations(args.relations)
    else:
        relations = relations_from_ground_truth(_ground_truth(args.gt, args.gt_format))
    result = rpe(est, relations, scale=args.scale, max_gap=args.max_gap)
    if args.errors_out:
        _write_columns(
            args.errors_out,
            "t1 t2 translation_error rotation_error",
            [result.t1, result.t2, result.translation_errors, result.rotation_errors],
            ["%.6f", "%.6f", "%.9f", "%.9f"],
        )
    summary = result.summary()
    keep(args, MeasureOutput("rpe", summary, rpe_arrays(result)))
    return summary


def _map_inputs(args: argparse.Namespace) -> tuple[object, object, object]:
    return (
        r.read_landmarks(args.features),
        r.read_landmarks(args.corners),
        r.read_associations(args.associations),
    )


def _cmd_me(args: argparse.Namespace) -> dict[str, object]:
    features, corners, associations = _map_inputs(args)
    result = me(features, corners, associations, scale=_scale(args))
    if args.errors_out:
        _write_columns(
            args.errors_out,
            "gt_id_a gt_id_b d_gt d normalized",
            [result.gt_a, result.gt_b, result.d_gt, result.d, result.normalized_values],
            ["%s", "%s", "%.9f", "%.9f", "%.12f"],
        )
    summary = result.summary()
    if keeps(args):  # the output's per-pair ids are made only for a plot or a results file
        rt = _map_rt(args, features, corners, associations) if wants_plot(args) else None
        output = me_output(
            result, summary, features=features, corners=corners, associations=associations, rt=rt
        )
        keep(args, output)
    return summary


def _map_rt(args: argparse.Namespace, features, corners, associations) -> RT | None:
    """The map chart moves the features with a fit to the corners (ME itself needs none);
    a fit that cannot be made leaves the chart out, not the score."""
    try:
        return fit_corners(features, corners, associations, scale=_scale(args)).rt
    except MeasureError:
        return None


def _cmd_align(args: argparse.Namespace) -> dict[str, object]:
    features, corners, associations = _map_inputs(args)
    fit = fit_corners(features, corners, associations, scale=_scale(args))
    summary = fit.to_dict()
    summary["residuals"] = [
        {"gt_id": str(g), "rec_id": str(f), "residual": float(d)}
        for g, f, d in zip(associations.gt_ids, associations.rec_ids, fit.residuals, strict=True)
    ]
    return summary


def _parse_run(text: str) -> tuple[float, str]:
    kidnap, sep, path = text.partition(":")
    if not sep or not path:
        raise _UsageError(f"--run must be T_KIDNAP:FILE, got {text!r}")
    return _floats(kidnap, 1, "the kidnap timestamp of --run")[0], path


def _cmd_sle(args: argparse.Namespace) -> dict[str, object]:
    rt = _rt(args.rt)
    gt = r.read_ground_truth(args.gt, args.gt_format)
    runs = []
    for text in args.run:
        kidnap, path = _parse_run(text)
        runs.append(
            LocalizationRun(kidnap=kidnap, trajectory=r.read_estimate(path), ground_truth=gt)
        )
    result = sle(runs, rt=rt, runs_expected=args.expected_runs, max_gap=args.max_gap)
    summary = result.summary()
    keep(args, MeasureOutput("sle", summary, sle_arrays(result)))
    return summary


def _cmd_rec(args: argparse.Namespace) -> dict[str, object]:
    log = r.read_rec(args.rec, dataset_start=args.dataset_start, dataset_end=args.dataset_end)
    result = rec(log)
    summary = result.summary()
    keep(args, MeasureOutput("rec", summary, rec_arrays(result)))
    return summary


def _cmd_corners(args: argparse.Namespace) -> dict[str, object]:
    from scoring.engine.maps import corners_from_segments, corners_text

    segments = r.read_segments(args.segments)
    # Only the bounds given: the others stay the engine's (the portal's) defaults.
    bounds = {
        name: value
        for name, value in (("max_segments", args.max_segments), ("max_corners", args.max_corners))
        if value is not None
    }
    result = corners_from_segments(
        segments, tolerance=args.tolerance, min_angle_deg=args.min_angle, **bounds
    )
    if args.out:
        Path(args.out).write_text(corners_text(result.corners))
    return result.summary()


def _positive(text: str) -> float:
    value = float(text)
    if not np.isfinite(value) or value <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive number, got {text!r}")
    return value


def _count(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a whole number, got {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {text!r}")
    return value


def _parser() -> argparse.ArgumentParser:
    # The same parser answers as the engine wheel's command and as `python -m scoring`.
    command = Path(sys.argv[0]).name
    parser = argparse.ArgumentParser(
        prog=command if command == "rawseeds-score" else "python -m scoring",
        description="Score RAWSEEDS Benchmark Solution files with the portal's engine (D4.1).",
    )
    parser.add_argument("--version", action="version", version=f"scoring engine {ENGINE_VERSION}")
    commands = parser.add_subparsers(dest="command", required=True)
    _ate_arguments(commands.add_parser("ate", help="Absolute Trajectory Error (mandatory)"))
    _rpe_arguments(commands.add_parser("rpe", help="Relative Pose Error (recommended)"))
    _me_arguments(commands.add_parser("me", help="Mapping Error (recommended)"))
    _sle_arguments(commands.add_parser("sle", help="Self-Localization Error (recommended)"))
    _rec_arguments(commands.add_parser("rec", help="Rough Estimate of Complexity (mandatory)"))
    _align_arguments(commands.add_parser("align", help="fit RT of features to corners (helper)"))
    _corners_arguments(
        commands.add_parser("corners", help="derive corners from a segment map (helper)")
    )
    add_consistency_command(commands, positive=_positive)
    add_all_command(commands, handlers=_HANDLERS, add_ate=_ate_options, positive=_positive)
    add_compare_command(commands)
    # --plot and --save-results: on every subcommand that scores, `all` among them.
    for name in SCORING_COMMANDS:
        if name in commands.choices:
            add_output_options(commands.choices[name])
    return parser


def _add_format(command: argparse.ArgumentParser, flag: str, metavar: str = "FORMAT") -> None:
    command.add_argument(
        flag, type=_format, default=r.Format.AUTO, choices=r.Format, metavar=metavar
    )


def _add_max_gap(command: argparse.ArgumentParser) -> None:
    command.add_argument(
        "--max-gap",
        type=_positive,
        metavar="S",
        help="do not interpolate across estimate gaps longer than S seconds "
        "(default: bridge all, as the RAWSEEDS toolkit)",
    )


def _add_map(command: argparse.ArgumentParser) -> None:
    command.add_argument("--corners", required=True, help="mappingGT corners `id x y`")
    command.add_argument("--features", required=True, help="BS features `id x y` (item 10)")
    command.add_argument("--associations", required=True, help="`gt_id rec_id` pairs (item 11)")
    command.add_argument(
        "--unknown-scale", action="store_true", help="fit the scale (monocular BSs)"
    )


def _ate_arguments(p: argparse.ArgumentParser) -> None:
    _ate_options(p, required=True)
    p.add_argument("--errors-out", metavar="FILE", help="write per-instant `timestamp d_j`")
    p.set_defaults(handler=_cmd_ate)


def _ate_options(p: argparse.ArgumentParser, *, required: bool = False) -> None:
    """The inputs and options of ATE, shared by `ate` and `all`."""
    p.add_argument("--gt", required=required, help="poseGT in any supported format")
    p.add_argument("--est", required=required, help="BS trajectory `timestamp x y theta` or TUM")
    _add_format(p, "--gt-format", metavar="{" + ",".join(f.value for f in r.Format) + "}")
    _add_format(p, "--est-format")
    p.add_argument("--rt", metavar="X,Y,THETA[,SCALE]", help="the BS's RT to the GT frame")
    p.add_argument(
        "--align",
        choices=["trajectory"],
        help="fit RT to the poseGT (the default when --rt is not given)",
    )
    p.add_argument("--align-interval", metavar="T0,T1", help="fit over GT timestamps in [T0, T1]")
    p.add_argument("--unknown-scale", action="store_true", help="fit a scale too (monocular)")
    p.add_argument(
        "--gps-convention",
        type=GPSConvention,
        default=GPSConvention.PORTAL,
        choices=GPSConvention,
        metavar="{portal,toolkit}",
        help="RTK-GPS poseGT: portal (default: stamped at $GPGGA, origin at the file's first "
        "kept fix) or toolkit (as the RAWSEEDS toolkit: stamped at $GPGST, origin at the "
        "first kept fix inside the estimate's time span)",
    )
    _add_max_gap(p)


def _rpe_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--est", required=True)
    _add_format(p, "--est-format")
    source = p.add_mutually_exclusive_group(required=True)
    source.add_argument("--relations", help="relations `t1 t2 x y z roll pitch yaw`")
    source.add_argument("--gt", help="poseGT: every consecutive pair is a relation")
    _add_format(p, "--gt-format")
    p.add_argument(
        "--scale",
        type=_positive,
        default=1.0,
        help="scale applied to the estimate's translations (monocular BSs)",
    )
    _add_max_gap(p)
    p.add_argument("--errors-out", metavar="FILE", help="write per-relation errors")
    p.set_defaults(handler=_cmd_rpe)


def _me_arguments(p: argparse.ArgumentParser) -> None:
    _add_map(p)
    p.add_argument("--errors-out", metavar="FILE", help="write per-pair values")
    p.set_defaults(handler=_cmd_me)


def _sle_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--gt", required=True, help="poseGT of the localization dataset")
    _add_format(p, "--gt-format")
    p.add_argument(
        "--rt",
        required=True,
        metavar="X,Y,THETA[,SCALE]",
        help="the BS's RT (map frame → GT frame)",
    )
    p.add_argument(
        "--run",
        required=True,
        action="append",
        metavar="T_KIDNAP:FILE",
        help="a localization run from a kidnap timestamp (repeat)",
    )
    p.add_argument(
        "--expected-runs",
        type=int,
        metavar="N",
        help="how many runs the BP instance expects (10 per localization dataset)",
    )
    _add_max_gap(p)
    p.set_defaults(handler=_cmd_sle)


def _rec_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--rec", required=True, help="`timestamp running_time`, once per second")
    p.add_argument(
        "--dataset-start",
        type=float,
        metavar="T0",
        help="the dataset's start (Unix s): a log in the dataset's Unix time is converted to "
        "seconds from T0, as the portal does",
    )
    p.add_argument(
        "--dataset-end",
        type=float,
        metavar="T1",
        help="the dataset's end (Unix s): a Unix-time log must end by then",
    )
    p.set_defaults(handler=_cmd_rec)


def _align_arguments(p: argparse.ArgumentParser) -> None:
    _add_map(p)
    p.set_defaults(handler=_cmd_align)


def _corners_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--segments", required=True, help="`x1 y1 x2 y2` or `x1 y1 z1 x2 y2 z2`")
    p.add_argument(
        "--tolerance",
        type=_positive,
        default=0.5,
        help="max distance (m) between end points of adjacent segments",
    )
    p.add_argument(
        "--min-angle",
        type=_positive,
        default=20.0,
        help="min angle (degrees) between two segments meeting at a corner",
    )
    p.add_argument(
        "--max-segments",
        type=_count,
        metavar="N",
        help="refuse maps of more than N segments (default 10000, as the portal)",
    )
    p.add_argument(
        "--max-corners",
        type=_count,
        metavar="N",
        help="refuse maps that make more than N corners (default 5000, as the portal)",
    )
    p.add_argument("--out", metavar="FILE", help="write the corners as `id x y`")
    p.set_defaults(handler=_cmd_corners)


# The single subcommands `all` runs, by the name of their JSON block.
_HANDLERS = {"ate": _cmd_ate, "rpe": _cmd_rpe, "me": _cmd_me, "rec": _cmd_rec}


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    args = _parser().parse_args(argv)
    try:
        cli_outputs.prepare(args)
        result = args.handler(args)
        cli_outputs.finish(args, result, argv)
    except ScoringError as error:
        print(str(error), file=sys.stderr)
        return EXIT_BAD_INPUT
    except OSError as error:
        print(f"{error.filename or '?'}: cannot read: {error.strerror}", file=sys.stderr)
        return EXIT_BAD_INPUT
    finally:
        # The files are shared within one command only: a file may change between two calls
        # of main() in one process (tests, a caller's loop).
        _ground_truth.cache_clear()
        _estimate.cache_clear()
        _read_ahead.clear()
    try:
        if isinstance(result, str):  # a table (`compare`), printed as it is
            sys.stdout.write(result)
        else:
            json.dump(result, sys.stdout, indent=2, default=json_default, allow_nan=False)
            sys.stdout.write("\n")
        sys.stdout.flush()
    except BrokenPipeError:
        sys.stderr.close()  # the reader went away (`| head`): nothing left to say
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
