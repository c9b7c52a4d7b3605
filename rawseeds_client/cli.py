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
"""

from __future__ import annotations

import argparse
import getpass
import json
import os
import socket
import sys
import time
from collections.abc import Callable, Sequence
from typing import TextIO

from rawseeds_client import __version__
from rawseeds_client.api import ClientError, Portal
from rawseeds_client.config import (
    Config,
    ConfigError,
    config_path,
    load_config,
    load_config_if_any,
    save_config,
)
from rawseeds_client.manifest import Manifest
from rawseeds_client.validate import PortalFacts, Validation, validate_folder
from scoring.engine.text import visible

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_BAD_INPUT = 2
WAIT_TIMEOUT_S = 3600.0
POLL_FIRST_S = 1.0
POLL_MAX_S = 5.0
URL_ENV = "RAWSEEDS_PORTAL_URL"
MEASURES = ("ate", "rpe", "me", "sle", "rec")
# Keys of a score that say where it comes from, shown in its heading, not as figures.
_PROVENANCE = (
    "gt_source",
    "gt_source_name",
    "gt_versions",
    "engine_version",
    "score_id",
    "error",
    "arrays_url",
)
_STATS = ("mean", "std", "ci3_low", "ci3_high")
_FIRST = ("translation", "rotation", "normalized", "realtime_factor", "growth_exponent", "shape")
# What the portal says of a failed BS (its status `message`); said here too for a portal that
# does not send it.
FAILED_NEXT_STEP = (
    "It will not be retried; copy it into a new draft, fix the files and submit again."
)


class _Stop(Exception):
    """End the command with this message on stderr and this exit code."""

    def __init__(self, message: str, code: int):
        super().__init__(message)
        self.code = code


# --------------------------------------------------------------------------------------------
# Output


def _say(text: str) -> None:
    """A line on stdout; server text (titles, authors, messages) has its control and bidi
    characters shown as escapes (`\\x1b`), so that it cannot drive the terminal."""
    print(visible(text))


def _err(text: str) -> None:
    print(visible(text), file=sys.stderr)


def _json_out(value: object) -> None:
    json.dump(value, sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")


def _size(n: int) -> str:
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= scale:
            return f"{n / scale:.1f} {unit}"
    return f"{n} B"


class ProgressBar:
    """`uploading [#########---------]  45%  1.2 MB / 2.6 MB` on stderr.

    On a terminal it redraws in place (at most ten times a second); elsewhere (a log, a CI
    job) it writes only the finished line.
    """

    WIDTH = 30

    def __init__(self, stream: TextIO, label: str = "uploading"):
        self.stream = stream
        self.label = label
        self.tty = stream.isatty()
        self.drawn_at = 0.0
        self.finished = False

    def __call__(self, sent: int, total: int) -> None:
        if sent < total:
            self.finished = False  # a retried upload starts again
            now = time.monotonic()
            if self.tty and now - self.drawn_at >= 0.1:
                self.drawn_at = now
                self._draw(sent, total, "")
        elif not self.finished:
            self.finished = True
            self._draw(total, total, "\n")

    def close(self) -> None:
        """End a bar left half-drawn (an upload that failed), so that what follows starts on
        its own line."""
        if self.drawn_at and not self.finished:
            self.stream.write("\n")
            self.stream.flush()
            self.finished = True

    def _draw(self, sent: int, total: int, end: str) -> None:
        fraction = sent / total if total else 1.0
        filled = round(self.WIDTH * fraction)
        bar = "#" * filled + "-" * (self.WIDTH - filled)
        start = "\r" if self.tty else ""
        self.stream.write(
            f"{start}{self.label} [{bar}] {fraction:4.0%}  {_size(sent)} / {_size(total)}{end}"
        )
        self.stream.flush()


def _number(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def _is_stats(value: object) -> bool:
    return isinstance(value, dict) and all(key in value for key in _STATS)


def _stats_line(label: str, block: dict) -> str:
    return (
        f"  {label:<22} mean {_number(block['mean'])}  std {_number(block['std'])}  "
        f"3σ [{_number(block['ci3_low'])}, {_number(block['ci3_high'])}]"
        + (f"  rmse {_number(block['rmse'])}" if "rmse" in block else "")
        + (f"  n {block['n']}" if "n" in block else "")
    )


def _figures(label: str, value: object, lines: list[str]) -> None:
    if value is None:
        return
    if _is_stats(value):
        lines.append(_stats_line(label, value))
    elif isinstance(value, dict):
        if all(not isinstance(v, dict | list) for v in value.values()):
            pairs = "  ".join(f"{k} {_number(v)}" for k, v in value.items())
            lines.append(f"  {label:<22} {pairs}")
        else:
            for key, inner in value.items():
                _figures(f"{label}.{key}", inner, lines)
    elif isinstance(value, list):
        shown = f"{len(value)} entries (--json shows them)" if value else "none"
        lines.append(f"  {label:<22} {shown}")
    else:
        lines.append(f"  {label:<22} {_number(value)}")


def _versions_text(versions: object) -> str:
    """`GT Bicocca_2009-02-25b GT-extended poseGT v1`: the ground-truth versions a score was
    computed against, named as the API names them (`v1 (series 3)` from an older portal)."""
    if not isinstance(versions, list) or not versions:
        return ""
    texts = []
    for version in versions:
        if isinstance(version, dict) and version.get("label"):
            texts.append(str(version["label"]))
        elif isinstance(version, dict) and "number" in version:
            series = f" (series {version['series']})" if "series" in version else ""
            texts.append(f"v{version['number']}{series}")
        else:
            texts.append(str(version))
    return "GT " + ", ".join(texts)


def _score_entries(scores: dict, by_source: dict | None) -> list[tuple[str, object, bool]]:
    """(measure, score, is the headline of several) for every score to show: each measure's
    headline, then its scores against the other poseGT sources (the API's order)."""
    by_source = by_source if isinstance(by_source, dict) else {}
    known = set(scores) | set(by_source)
    entries = []
    for measure in [m for m in MEASURES if m in known] + sorted(known - set(MEASURES)):
        headline = scores.get(measure)
        others = by_source.get(measure) if isinstance(by_source.get(measure), dict) else {}
        headline_id = headline.get("score_id") if isinstance(headline, dict) else None
        others = [
            score
            for score in others.values()
            if not (isinstance(score, dict) and score.get("score_id") == headline_id)
        ]
        if headline is not None:
            entries.append((measure, headline, bool(others)))
        entries += [(measure, score, False) for score in others]
    return entries


def scores_text(scores: dict, by_source: dict | None = None) -> str:
    """The scores of a BS for people: one heading per measure and poseGT source (`ATE
    against GROUNDTRUTH (headline)`, then `ATE against GT-extended`), one line per figure."""
    lines: list[str] = []
    for measure, score, marked in _score_entries(scores, by_source):
        if not isinstance(score, dict):
            lines.append(f"{measure.upper()}: {score}")
            continue
        source = score.get("gt_source_name") or score.get("gt_source")
        where = [
            f"against {source}" + (" (headline)" if marked else "") if source else "",
            _versions_text(score.get("gt_versions")),
            f"engine {score['engine_version']}" if score.get("engine_version") else "",
        ]
        lines.append(f"{measure.upper()}  {'; '.join(w for w in where if w)}".rstrip())
        if score.get("error"):
            lines.append(f"  not scored: {score['error']}")
        figures = [key for key in score if key not in _PROVENANCE]
        for key in sorted(figures, key=lambda k: (not _has_stats(score[k]), _rank(k), k)):
            _figures(key, score[key], lines)
    return "\n".join(lines)


def _has_stats(value: object) -> bool:
    return _is_stats(value) or (
        isinstance(value, dict) and any(_is_stats(inner) for inner in value.values())
    )


def _rank(key: str) -> int:
    # The API's JSON keeps no key order (PostgreSQL's jsonb): D4.1's figures come first.
    return _FIRST.index(key) if key in _FIRST else len(_FIRST)


# --------------------------------------------------------------------------------------------
# Commands


def _portal() -> tuple[Portal, Config]:
    try:
        config = load_config()
    except ConfigError as error:
        raise _Stop(str(error), EXIT_BAD_INPUT) from None
    return Portal(config.url, config.token), config


def _public_portal(args: argparse.Namespace) -> Portal:
    """The portal for a public read: --url, $RAWSEEDS_PORTAL_URL or the login's URL; the
    stored token goes along (hidden BSs of one's own show) only to the portal it is for."""
    try:
        config = load_config_if_any()
    except ConfigError as error:
        if not (args.url or os.environ.get(URL_ENV)):
            raise _Stop(str(error), EXIT_BAD_INPUT) from None
        _err(f"warning: {error}; reading anonymously")
        config = None
    url = (args.url or os.environ.get(URL_ENV) or (config.url if config else "")).rstrip("/")
    if not url:
        raise _Stop(
            f"give the portal's address: --url URL (or ${URL_ENV}, or `rawseeds-portal "
            "login` once)",
            EXIT_BAD_INPUT,
        )
    if not url.startswith(("http://", "https://")):
        raise _Stop(f"--url {url!r}: give the portal's address, http(s)://…", EXIT_BAD_INPUT)
    token = config.token if config and config.url.rstrip("/") == url else None
    return Portal(url, token, public=True, warn=lambda text: _err(f"warning: {text}"))


def _read_secret(what: str) -> str:
    secret = sys.stdin.readline().rstrip("\r\n")
    if not secret:
        raise _Stop(f"no {what} on standard input", EXIT_BAD_INPUT)
    return secret


def cmd_login(args: argparse.Namespace) -> int:
    url = args.url.rstrip("/")
    if not url.startswith(("http://", "https://")):
        raise _Stop(f"--url {args.url!r}: give the portal's address, http(s)://…", EXIT_BAD_INPUT)
    if args.token_stdin:
        token = _read_secret("token")
        portal = Portal(url, token)
        portal.json("GET", "/api/v1/auth/tokens/")  # is the token good? (401 if not)
        how = "the token given"
    else:
        if not args.username:
            raise _Stop("login: --username is required (or give --token-stdin)", EXIT_BAD_INPUT)
        if args.password_stdin:
            password = _read_secret("password")
        elif sys.stdin.isatty():
            password = getpass.getpass(f"password of {args.username} at {url}: ")
        else:
            raise _Stop("login: give --password-stdin or --token-stdin", EXIT_BAD_INPUT)
        created = Portal(url).token_create(
            username=args.username, password=password, name=args.name
        )
        token = created.get("token") if isinstance(created, dict) else None
        if not isinstance(token, str) or not token:
            raise _Stop("the portal answered without a token", EXIT_FAILED)
        how = f"a new token {created.get('name', args.name)!r}"
    path = save_config(Config(url=url, token=token))
    _say(f"logged in to {url} with {how}; stored in {path}")
    return EXIT_OK


def _report(validation: Validation) -> None:
    for problem in validation.problems:
        _err(str(problem))
    count = len(validation.problems)
    _err(f"{count} problem{'s' if count != 1 else ''}")


SKIPPED_TIME_CHECKS = (
    "skipped the checks against the dataset's time span (trajectory, poseGT overlap, REC in "
    "Unix time, ground truth of the BP instance): {why}; the portal makes them on submit"
)


def _facts(url: str | None, skipped: list[str]) -> Callable[[Manifest], PortalFacts | None]:
    """Ask the portal's public catalog about the manifest's dataset; `skipped` hears why not."""

    def lookup(manifest: Manifest) -> PortalFacts | None:
        if not url:
            why = "no portal URL (give --url, or run `rawseeds-portal login`)"
            skipped.append(SKIPPED_TIME_CHECKS.format(why=why))
            return None
        try:
            # Anonymous: the catalog is public, and a stale token must not stop a check.
            detail = Portal(url).dataset(manifest.dataset)
            return PortalFacts.from_dataset(detail, bp=manifest.bp)
        except (ClientError, KeyError, TypeError, ValueError) as error:
            skipped.append(SKIPPED_TIME_CHECKS.format(why=f"{url}: {error}"))
            return None

    return lookup


def _configured_url() -> str | None:
    try:
        return load_config().url
    except ConfigError:
        return None


def cmd_validate(args: argparse.Namespace) -> int:
    skipped: list[str] = []
    url = args.url or _configured_url()
    validation = validate_folder(args.folder, facts=_facts(url, skipped))
    if not validation.ok:
        _report(validation)
        return EXIT_BAD_INPUT
    _say(_ready_text(validation, args.folder))
    for note in skipped:  # "ready" is then only as far as this machine can tell
        _say(note)
    return EXIT_OK


def _ready_text(validation: Validation, folder: str) -> str:
    manifest = validation.manifest
    assert manifest is not None
    read = [
        f"{item} {validation.records[relative]}"
        for item, relative in manifest.files.items()
        if relative in validation.records
    ]
    runs = len(manifest.sle_runs)
    text = f"{folder}: ready to submit: {len(manifest.files)} items"
    if runs:
        text += f" and {runs} SLE run{'s' if runs != 1 else ''}"
    return text + (f" (records read: {', '.join(read)})" if read else "")


def cmd_submit(args: argparse.Namespace) -> int:
    # --no-validate still reads the manifest: without it there is nothing to send.
    # The time-span checks are left to the server here: its submit makes them, same words.
    validation = validate_folder(args.folder, contents=not args.no_validate)
    if not validation.ok:
        _report(validation)
        _err("not submitted: fix the problems above (rawseeds-portal validate FOLDER)")
        return EXIT_BAD_INPUT
    manifest = validation.manifest
    assert manifest is not None
    portal, config = _portal()
    say = _err if args.json else _say
    progress = None if args.no_progress else ProgressBar(sys.stderr)
    uploads = manifest.uploads()
    try:
        created = portal.solution_create(
            details=manifest.details(),
            files=[(name, manifest.path(relative)) for name, relative in uploads],
            sle_runs=manifest.sle_runs_field(),
            progress=progress,
        )
    except ClientError as error:
        # A file the server refused: named as the user knows it, FOLDER/path, as validate does.
        local = dict(uploads).get(error.field or "")
        if error.file and local is not None:
            error.file = manifest.display(local)
        raise
    finally:
        if progress is not None:
            progress.close()
    solution_id = created.get("id")
    if not isinstance(solution_id, int):
        raise _Stop("the portal answered without the BS's id", EXIT_FAILED)
    page = created.get("page_url") or f"{config.url}/solutions/{solution_id}/"
    say(f"submitted BS {solution_id} ({created.get('status', 'queued')}): {page}")
    if not args.wait:
        if args.json:
            _json_out(created)
        return EXIT_OK
    status = _wait(portal, solution_id, timeout=args.timeout, say=say)
    if status.get("status") != "scored":
        raise _Stop(failed_text(solution_id, status), EXIT_FAILED)
    solution = portal.solution(solution_id)
    scores = solution.get("scores") or {}
    if args.json:
        _json_out(scores)
    else:
        _say(scores_text(scores, solution.get("scores_by_source")))
    return EXIT_OK


def cmd_show(args: argparse.Namespace) -> int:
    portal, _ = _portal()
    solution = portal.solution(args.id)
    if args.json:
        _json_out(solution)
        return EXIT_OK
    _say(f"BS {solution.get('id', args.id)}: {_field(solution, 'title')}")
    parts = (_field(solution, "bp"), _field(solution, "dataset"))
    where = " on ".join(part for part in parts if part)
    state = _field(solution, "status") + (", published" if solution.get("published") else "")
    _say(f"  {state}" + (f"; {where}" if where else ""))
    if solution.get("page_url"):
        _say(f"  {solution['page_url']}")
    if solution.get("status") == "failed":
        _say(f"  {failed_text(solution.get('id', args.id), solution)}")
    text = scores_text(solution.get("scores") or {}, solution.get("scores_by_source"))
    if text:
        _say(text)
    return EXIT_OK


def failed_text(solution_id: int, status: dict) -> str:
    """A failed BS in plain words: why, that no retry is coming, and the way forward."""
    # A status carries it as `message`, a whole BS as `failure_notice`.
    message = status.get("message") or status.get("failure_notice")
    if not isinstance(message, str) or not message:
        reason = str(status.get("failure") or "no reason was recorded").strip().rstrip(".")
        message = f"Scoring failed: {reason}. {FAILED_NEXT_STEP}"
    return f"BS {solution_id}: {message} (rawseeds-portal copy {solution_id})"


def cmd_status(args: argparse.Namespace) -> int:
    portal, _ = _portal()
    status = portal.solution_status(args.id)
    if args.json:
        _json_out(status)
    elif status.get("status") == "failed":
        _say(failed_text(args.id, status))
    else:
        state = status.get("status") or "?"
        if state == "scoring" and status.get("current_measure"):
            state += f" {status['current_measure']}"
        _say(f"BS {args.id}: {state}")
    return EXIT_FAILED if status.get("status") == "failed" else EXIT_OK


def cmd_copy(args: argparse.Namespace) -> int:
    portal, config = _portal()
    draft = portal.solution_copy(args.id)
    draft_id = draft.get("id")
    if not isinstance(draft_id, int):
        raise _Stop("the portal answered without the new draft's id", EXIT_FAILED)
    if args.json:
        _json_out(draft)
        return EXIT_OK
    page = draft.get("page_url") or f"{config.url}/solutions/{draft_id}/"
    _say(f"copied BS {args.id} into the new draft {draft_id}: {page}")
    return EXIT_OK


def _wait(portal: Portal, solution_id: int, *, timeout: float, say) -> dict:
    """Poll the BS's status until it is scored or failed; says every change."""
    deadline = time.monotonic() + timeout
    interval, shown = POLL_FIRST_S, None
    while True:
        status = portal.solution_status(solution_id)
        state = status.get("status")
        text = state if state != "scoring" else f"scoring {status.get('current_measure') or ''}"
        if text != shown:
            say(f"BS {solution_id}: {text.strip()}")
            shown = text
        if state in ("scored", "failed"):
            return status
        if state == "draft":
            raise _Stop(f"BS {solution_id} is a draft: it was not submitted", EXIT_FAILED)
        if time.monotonic() + interval > deadline:
            raise _Stop(
                f"BS {solution_id} is still {state} after {timeout:.0f} s; "
                "`rawseeds-portal list` shows it later",
                EXIT_FAILED,
            )
        time.sleep(interval)
        interval = min(interval * 1.5, POLL_MAX_S)


def _field(solution: dict, *keys: str) -> str:
    for key in keys:
        value = solution.get(key)
        if isinstance(value, dict):
            value = value.get("key") or value.get("name")
        if value not in (None, ""):
            return str(value)
    return ""


def cmd_list(args: argparse.Namespace) -> int:
    portal, _ = _portal()
    filters = {"status": args.status, "submitter": args.submitter, "q": args.q}
    solutions = portal.solutions(mine=not args.all, **filters)
    if args.json:
        _json_out(solutions)
        return EXIT_OK
    if not solutions:
        _say("no BS matches" if args.all or any(filters.values()) else "no BSs yet")
        return EXIT_OK
    rows = [("id", "status", "published", "bp", "dataset", "title")]
    for s in solutions:
        rows.append(
            (
                str(s.get("id", "")),
                _field(s, "status"),
                "yes" if s.get("published") else "no",
                _field(s, "bp", "bp_key"),
                _field(s, "dataset", "dataset_key"),
                _field(s, "title"),
            )
        )
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    for row in rows:
        cells = [cell.ljust(width) for cell, width in zip(row, widths, strict=True)]
        _say("  ".join(cells).rstrip())
    return EXIT_OK


def cmd_publish(args: argparse.Namespace) -> int:
    portal, _ = _portal()
    result = portal.solution_publish(args.id)
    if args.json:
        _json_out(result)
    else:
        _say(f"published BS {args.id}: it is in the score table")
    return EXIT_OK


def _print_rows(rows: list[tuple[str, ...]]) -> None:
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    for row in rows:
        cells = [cell.ljust(width) for cell, width in zip(row, widths, strict=True)]
        print("  ".join(cells).rstrip())


def cmd_bps(args: argparse.Namespace) -> int:
    bps = _public_portal(args).bps()
    if args.json:
        _json_out(bps)
        return EXIT_OK
    rows = [("key", "name", "instances", "mandatory", "sensor streams")]
    for bp in bps:
        rows.append(
            (
                _field(bp, "key"),
                _field(bp, "name"),
                _field(bp, "instance_count"),
                ", ".join(map(str, bp.get("mandatory_measures") or [])),
                ", ".join(map(str, bp.get("sensor_streams") or [])),
            )
        )
    _print_rows(rows)
    return EXIT_OK


def cmd_datasets(args: argparse.Namespace) -> int:
    datasets = _public_portal(args).datasets()
    if args.json:
        _json_out(datasets)
        return EXIT_OK
    rows = [("key", "location", "environment", "duration (s)", "poseGT sources")]
    for dataset in datasets:
        rows.append(
            (
                _field(dataset, "key"),
                _field(dataset, "location"),
                _field(dataset, "environment"),
                _field(dataset, "duration_s"),
                ", ".join(map(str, dataset.get("pose_sources") or [])),
            )
        )
    _print_rows(rows)
    return EXIT_OK


def cmd_table(args: argparse.Namespace) -> int:
    portal = _public_portal(args)
    group_by = [field for value in args.group_by for field in value.split(",") if field]
    if args.format == "json":
        _json_out(portal.table(group_by=group_by, source=args.source))
    else:
        sys.stdout.write(visible(portal.table_csv(group_by=group_by, source=args.source)))
    return EXIT_OK


# --------------------------------------------------------------------------------------------
# The parser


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

    p = commands.add_parser("publish", help="show a scored BS in the score table")
    p.add_argument("id", type=_positive_id, metavar="ID", help="the BS's id (see list)")
    p.add_argument("--json", action="store_true", help="the API's JSON")
    p.set_defaults(handler=cmd_publish)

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
    return parser


def _url_option(parser: argparse.ArgumentParser) -> None:
    parser.add_argument(
        "--url",
        help=f"the portal (default: ${URL_ENV}, else the one `login` stored); no login needed",
    )


def main(argv: Sequence[str] | None = None) -> int:
    args = _parser().parse_args(argv)
    try:
        return args.handler(args)
    except _Stop as stop:
        _err(str(stop))
        return stop.code
    except ClientError as error:
        _err(str(error))
        return EXIT_BAD_INPUT if error.bad_input else EXIT_FAILED
    except BrokenPipeError:
        sys.stderr.close()  # the reader went away (`| head`)
        return EXIT_OK
    except OSError as error:
        _err(f"{error.filename or '?'}: {error.strerror or error}")
        return EXIT_FAILED
    except KeyboardInterrupt:
        _err("interrupted")
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
