"""`rawseeds-portal`: submit Benchmark Solutions to the RAWSEEDS Benchmark Portal from scripts.

    rawseeds-portal login --url URL --username NAME --password-stdin   (or --token-stdin)
    rawseeds-portal validate FOLDER [--url URL]
    rawseeds-portal submit FOLDER [--wait] [--json] [--no-validate]
    rawseeds-portal list [--json]
    rawseeds-portal status ID [--json]
    rawseeds-portal copy ID [--json]
    rawseeds-portal show ID [--json]
    rawseeds-portal publish ID
    rawseeds-portal table [--group-by FIELD] [--source SOURCE] [--format csv|json] [--url URL]
    rawseeds-portal bps [--json] [--url URL]
    rawseeds-portal datasets [--json] [--url URL]

`table`, `bps` and `datasets` are public reads: they need no login (give --url, or
$RAWSEEDS_PORTAL_URL, or log in once); a stored token the portal refuses is dropped for them
with a warning.

Exit codes: 0 done; 1 the server failed, or scoring did; 2 bad input (a bad folder, a
refused upload, not logged in). Problems go to stderr as `file:line: reason`, as
`python -m scoring` reports them; results go to stdout (with --json, nothing but JSON).

The commands are in commands.py, what they print in output.py; here the parser and `main`.
"""

from __future__ import annotations

import argparse
import socket
import sys
from collections.abc import Sequence

from rawseeds_client import __version__
from rawseeds_client.api import ClientError
from rawseeds_client.commands import (
    EXIT_BAD_INPUT,
    EXIT_FAILED,
    EXIT_OK,
    URL_ENV,
    WAIT_TIMEOUT_S,
    Stop,
    cmd_bps,
    cmd_cite,
    cmd_copy,
    cmd_datasets,
    cmd_list,
    cmd_login,
    cmd_publish,
    cmd_show,
    cmd_status,
    cmd_submit,
    cmd_table,
    cmd_validate,
)
from rawseeds_client.config import config_path
from rawseeds_client.output import stderr_line


def _positive_id(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a BS id is a number, not {text!r}") from None
    if value < 1:
        raise argparse.ArgumentTypeError(f"a BS id is positive, not {value}")
    return value


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="rawseeds-portal",
        description="Submit RAWSEEDS Benchmark Solutions and read the score table from scripts.",
        epilog=f"Configuration: {config_path()} (or $RAWSEEDS_PORTAL_CONFIG).",
    )
    parser.add_argument("--version", action="version", version=f"rawseeds-portal {__version__}")
    commands = parser.add_subparsers(dest="command", required=True, metavar="COMMAND")

    _add_login(commands)
    _add_folder_commands(commands)
    _add_solution_commands(commands)
    _add_public_reads(commands)
    return parser


def _add_login(commands: argparse._SubParsersAction) -> None:
    p = commands.add_parser("login", help="make an API token (or store one) for later commands")
    p.add_argument("--url", required=True, help="the portal, e.g. https://portal.example.org")
    p.add_argument("--username", help="your account on the portal")
    secret = p.add_mutually_exclusive_group()
    secret.add_argument(
        "--password-stdin", action="store_true", help="read the password from standard input"
    )
    secret.add_argument(
        "--token-stdin", action="store_true", help="store an existing token read from stdin"
    )
    p.add_argument(
        "--name",
        default=f"rawseeds-portal on {socket.gethostname()}"[:100],
        help="the new token's name, as your profile page lists it (default: this machine)",
    )
    p.set_defaults(handler=cmd_login)


def _add_folder_commands(commands: argparse._SubParsersAction) -> None:
    """validate and submit: a submission folder."""
    p = commands.add_parser("validate", help="check a submission folder here, before upload")
    p.add_argument("folder", metavar="FOLDER", help="a folder with manifest.toml")
    p.add_argument(
        "--url",
        help="the portal to ask for the dataset's time span (default: the one `login` stored)",
    )
    p.set_defaults(handler=cmd_validate)

    p = commands.add_parser("submit", help="validate, upload and (--wait) follow the scoring")
    p.add_argument("folder", metavar="FOLDER", help="a folder with manifest.toml")
    p.add_argument("--wait", action="store_true", help="follow the scoring; print the scores")
    p.add_argument(
        "--json",
        action="store_true",
        help="print JSON only: the scores as the API returns them (with --wait), else the BS",
    )
    p.add_argument(
        "--timeout",
        type=float,
        default=WAIT_TIMEOUT_S,
        metavar="S",
        help=f"stop waiting after S seconds (default {WAIT_TIMEOUT_S:.0f})",
    )
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument(
        "--no-validate",
        action="store_true",
        help="check only the manifest here and leave the files' contents to the server, which "
        "refuses a bad file with the same file:line: reason (exit 2)",
    )
    p.set_defaults(handler=cmd_submit)


def _add_solution_commands(commands: argparse._SubParsersAction) -> None:
    """list, status, copy, show, publish: the BSs on the portal."""
    p = commands.add_parser("list", help="your BSs and their states")
    p.add_argument("--json", action="store_true", help="the API's JSON")
    p.add_argument(
        "--all",
        action="store_true",
        help="every BS you may see, not only yours (reviewers: every submitted BS)",
    )
    p.add_argument(
        "--status",
        default="",
        help="only BSs in this state: draft, queued, scoring, scored, failed, hidden, published",
    )
    p.add_argument("--submitter", default="", help="with --all: only this user's (reviewers)")
    p.add_argument("--q", default="", metavar="TEXT", help="a text in the title or authors")
    p.set_defaults(handler=cmd_list)

    p = commands.add_parser("status", help="a BS's state; for a failed one, why (exit 1)")
    p.add_argument("id", type=_positive_id, metavar="ID", help="the BS's id (see list)")
    p.add_argument("--json", action="store_true", help="the API's JSON")
    p.set_defaults(handler=cmd_status)

    p = commands.add_parser(
        "copy", help="copy your failed or scored BS into a new draft (it stays as it is)"
    )
    p.add_argument("id", type=_positive_id, metavar="ID", help="the BS's id (see list)")
    p.add_argument("--json", action="store_true", help="the API's JSON of the new draft")
    p.set_defaults(handler=cmd_copy)
    p = commands.add_parser("show", help="a BS's state and its scores against every poseGT")
    p.add_argument("id", type=_positive_id, metavar="ID", help="the BS's id (see list)")
    p.add_argument("--json", action="store_true", help="the API's JSON")
    p.set_defaults(handler=cmd_show)
    p = commands.add_parser("cite", help="how to cite a published BS: BibTeX or one line")
    p.add_argument("id", type=_positive_id, metavar="ID", help="the BS's id (see list)")
    p.add_argument("--text", action="store_true", help="one line of plain text, not BibTeX")
    p.set_defaults(handler=cmd_cite)

    p = commands.add_parser("publish", help="show a scored BS in the score table")
    p.add_argument("id", type=_positive_id, metavar="ID", help="the BS's id (see list)")
    p.add_argument("--json", action="store_true", help="the API's JSON")
    p.set_defaults(handler=cmd_publish)


def _add_public_reads(commands: argparse._SubParsersAction) -> None:
    """table, bps, datasets: no login needed."""
    p = commands.add_parser("table", help="the score table, as CSV or JSON")
    p.add_argument(
        "--group-by",
        action="append",
        default=[],
        metavar="FIELD",
        help="group by dataset, location, bp, … (twice, or comma-separated, for two levels)",
    )
    p.add_argument(
        "--source",
        default="",
        metavar="SOURCE",
        help="the poseGT source of the ATE column: groundtruth, gps, extended (default: each "
        "dataset's headline); the CSV has every source's ATE mean as ate_<source> anyway",
    )
    p.add_argument("--format", choices=("csv", "json"), default="csv")
    _url_option(p)
    p.set_defaults(handler=cmd_table)

    p = commands.add_parser("bps", help="the Benchmark Problems (no login needed)")
    p.add_argument("--json", action="store_true", help="the API's JSON")
    _url_option(p)
    p.set_defaults(handler=cmd_bps)

    p = commands.add_parser("datasets", help="the datasets (no login needed)")
    p.add_argument("--json", action="store_true", help="the API's JSON")
    _url_option(p)
    p.set_defaults(handler=cmd_datasets)


def _url_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--url",
        help=f"the portal (default: ${URL_ENV}, else the one `login` stored); no login needed",
    )


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return args.handler(args)
    except Stop as stop:
        stderr_line(str(stop))
        return stop.code
    except ClientError as error:
        stderr_line(str(error))
        return EXIT_BAD_INPUT if error.bad_input else EXIT_FAILED
    except BrokenPipeError:
        sys.stderr.close()  # the reader went away (`| head`)
        return EXIT_OK
    except OSError as error:
        stderr_line(f"{error.filename or '?'}: {error.strerror or error}")
        return EXIT_FAILED
    except KeyboardInterrupt:
        stderr_line("interrupted")
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
