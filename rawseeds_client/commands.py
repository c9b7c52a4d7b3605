"""The commands of `rawseeds-portal` (cmd_*): each takes the parsed arguments and returns the
exit code, or raises Stop with its message."""

from __future__ import annotations

import argparse
import getpass
import os
import sys
import time
from collections.abc import Callable

from rawseeds_client.api import ClientError, Portal
from rawseeds_client.config import Config, ConfigError, load_config, load_config_if_any, save_config
from rawseeds_client.manifest import Manifest
from rawseeds_client.output import (
    ProgressBar,
    field_text,
    json_out,
    print_rows,
    scores_text,
    stderr_line,
    stdout_line,
)
from rawseeds_client.validate import PortalFacts, Validation, validate_folder
from scoring.engine.text import visible

EXIT_OK = 0
EXIT_FAILED = 1
EXIT_BAD_INPUT = 2
WAIT_TIMEOUT_S = 3600.0
POLL_FIRST_S = 1.0
POLL_MAX_S = 5.0
URL_ENV = "RAWSEEDS_PORTAL_URL"


# What the portal says of a failed BS (its status `message`); said here too for a portal that
# does not send it.
FAILED_NEXT_STEP = (
    "It will not be retried; copy it into a new draft, fix the files and submit again."
)


class Stop(Exception):
    """End the command with this message on stderr and this exit code."""

    def __init__(self, message: str, code: int):
        super().__init__(message)
        self.code = code


def _portal() -> tuple[Portal, Config]:
    try:
        config = load_config()
    except ConfigError as error:
        raise Stop(str(error), EXIT_BAD_INPUT) from None
    return Portal(config.url, config.token), config


def _public_portal(args: argparse.Namespace) -> Portal:
    """The portal for a public read: --url, $RAWSEEDS_PORTAL_URL or the login's URL; the
    stored token goes along (hidden BSs of one's own show) only to the portal it is for."""
    try:
        config = load_config_if_any()
    except ConfigError as error:
        if not (args.url or os.environ.get(URL_ENV)):
            raise Stop(str(error), EXIT_BAD_INPUT) from None
        stderr_line(f"warning: {error}; reading anonymously")
        config = None
    url = (args.url or os.environ.get(URL_ENV) or (config.url if config else "")).rstrip("/")
    if not url:
        raise Stop(
            f"give the portal's address: --url URL (or ${URL_ENV}, or `rawseeds-portal "
            "login` once)",
            EXIT_BAD_INPUT,
        )
    if not url.startswith(("http://", "https://")):
        raise Stop(f"--url {url!r}: give the portal's address, http(s)://…", EXIT_BAD_INPUT)
    token = config.token if config and config.url.rstrip("/") == url else None
    return Portal(url, token, public=True, warn=lambda text: stderr_line(f"warning: {text}"))


def _read_secret(what: str) -> str:
    secret = sys.stdin.readline().rstrip("\r\n")
    if not secret:
        raise Stop(f"no {what} on standard input", EXIT_BAD_INPUT)
    return secret


def cmd_login(args: argparse.Namespace) -> int:
    url = args.url.rstrip("/")
    if not url.startswith(("http://", "https://")):
        raise Stop(f"--url {args.url!r}: give the portal's address, http(s)://…", EXIT_BAD_INPUT)
    if args.token_stdin:
        token = _read_secret("token")
        portal = Portal(url, token)
        portal.json("GET", "/api/v1/auth/tokens/")  # is the token good? (401 if not)
        how = "the token given"
    else:
        if not args.username:
            raise Stop("login: --username is required (or give --token-stdin)", EXIT_BAD_INPUT)
        if args.password_stdin:
            password = _read_secret("password")
        elif sys.stdin.isatty():
            password = getpass.getpass(f"password of {args.username} at {url}: ")
        else:
            raise Stop("login: give --password-stdin or --token-stdin", EXIT_BAD_INPUT)
        created = Portal(url).token_create(
            username=args.username, password=password, name=args.name
        )
        token = created.get("token") if isinstance(created, dict) else None
        if not isinstance(token, str) or not token:
            raise Stop("the portal answered without a token", EXIT_FAILED)
        how = f"a new token {created.get('name', args.name)!r}"
    path = save_config(Config(url=url, token=token))
    stdout_line(f"logged in to {url} with {how}; stored in {path}")
    return EXIT_OK


def _report(validation: Validation) -> None:
    for problem in validation.problems:
        stderr_line(str(problem))
    count = len(validation.problems)
    stderr_line(f"{count} problem{'s' if count != 1 else ''}")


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
    stdout_line(_ready_text(validation, args.folder))
    for note in skipped:  # "ready" is then only as far as this machine can tell
        stdout_line(note)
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
        stderr_line("not submitted: fix the problems above (rawseeds-portal validate FOLDER)")
        return EXIT_BAD_INPUT
    manifest = validation.manifest
    assert manifest is not None
    portal, config = _portal()
    say = stderr_line if args.json else stdout_line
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
        raise Stop("the portal answered without the BS's id", EXIT_FAILED)
    page = created.get("page_url") or f"{config.url}/solutions/{solution_id}/"
    say(f"submitted BS {solution_id} ({created.get('status', 'queued')}): {page}")
    if not args.wait:
        if args.json:
            json_out(created)
        return EXIT_OK
    status = _wait(portal, solution_id, timeout=args.timeout, say=say)
    if status.get("status") != "scored":
        raise Stop(failed_text(solution_id, status), EXIT_FAILED)
    solution = portal.solution(solution_id)
    scores = solution.get("scores") or {}
    if args.json:
        json_out(scores)
    else:
        stdout_line(scores_text(scores, solution.get("scores_by_source")))
    return EXIT_OK


def cmd_show(args: argparse.Namespace) -> int:
    portal, _ = _portal()
    solution = portal.solution(args.id)
    if args.json:
        json_out(solution)
        return EXIT_OK
    stdout_line(f"BS {solution.get('id', args.id)}: {field_text(solution, 'title')}")
    parts = (field_text(solution, "bp"), field_text(solution, "dataset"))
    where = " on ".join(part for part in parts if part)
    state = field_text(solution, "status") + (", published" if solution.get("published") else "")
    stdout_line(f"  {state}" + (f"; {where}" if where else ""))
    if solution.get("page_url"):
        stdout_line(f"  {solution['page_url']}")
    if solution.get("status") == "failed":
        stdout_line(f"  {failed_text(solution.get('id', args.id), solution)}")
    text = scores_text(solution.get("scores") or {}, solution.get("scores_by_source"))
    if text:
        stdout_line(text)
    return EXIT_OK


def cmd_cite(args: argparse.Namespace) -> int:
    """The citation the BS page shows; a BS that is not published has none (exit 1)."""
    portal, _ = _portal()
    solution = portal.solution(args.id)
    citation = solution.get("citation")
    if not isinstance(citation, dict):
        stderr_line(f"BS {args.id} is not published: only a published BS can be cited")
        return EXIT_FAILED
    stdout_line(str(citation.get("text" if args.text else "bibtex", "")))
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
        json_out(status)
    elif status.get("status") == "failed":
        stdout_line(failed_text(args.id, status))
    else:
        state = status.get("status") or "?"
        if state == "scoring" and status.get("current_measure"):
            state += f" {status['current_measure']}"
        stdout_line(f"BS {args.id}: {state}")
    return EXIT_FAILED if status.get("status") == "failed" else EXIT_OK


def cmd_copy(args: argparse.Namespace) -> int:
    portal, config = _portal()
    draft = portal.solution_copy(args.id)
    draft_id = draft.get("id")
    if not isinstance(draft_id, int):
        raise Stop("the portal answered without the new draft's id", EXIT_FAILED)
    if args.json:
        json_out(draft)
        return EXIT_OK
    page = draft.get("page_url") or f"{config.url}/solutions/{draft_id}/"
    stdout_line(f"copied BS {args.id} into the new draft {draft_id}: {page}")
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
            raise Stop(f"BS {solution_id} is a draft: it was not submitted", EXIT_FAILED)
        if time.monotonic() + interval > deadline:
            raise Stop(
                f"BS {solution_id} is still {state} after {timeout:.0f} s; "
                "`rawseeds-portal list` shows it later",
                EXIT_FAILED,
            )
        time.sleep(interval)
        interval = min(interval * 1.5, POLL_MAX_S)


def cmd_list(args: argparse.Namespace) -> int:
    portal, _ = _portal()
    filters = {"status": args.status, "submitter": args.submitter, "q": args.q}
    solutions = portal.solutions(mine=not args.all, **filters)
    if args.json:
        json_out(solutions)
        return EXIT_OK
    if not solutions:
        stdout_line("no BS matches" if args.all or any(filters.values()) else "no BSs yet")
        return EXIT_OK
    rows = [("id", "status", "published", "bp", "dataset", "title")]
    for s in solutions:
        rows.append(
            (
                str(s.get("id", "")),
                field_text(s, "status"),
                "yes" if s.get("published") else "no",
                field_text(s, "bp", "bp_key"),
                field_text(s, "dataset", "dataset_key"),
                field_text(s, "title"),
            )
        )
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    for row in rows:
        cells = [cell.ljust(width) for cell, width in zip(row, widths, strict=True)]
        stdout_line("  ".join(cells).rstrip())
    return EXIT_OK


def cmd_publish(args: argparse.Namespace) -> int:
    portal, _ = _portal()
    result = portal.solution_publish(args.id)
    if args.json:
        json_out(result)
    else:
        stdout_line(f"published BS {args.id}: it is in the score table")
    return EXIT_OK


def cmd_bps(args: argparse.Namespace) -> int:
    bps = _public_portal(args).bps()
    if args.json:
        json_out(bps)
        return EXIT_OK
    rows = [("key", "name", "instances", "mandatory", "sensor streams")]
    for bp in bps:
        rows.append(
            (
                field_text(bp, "key"),
                field_text(bp, "name"),
                field_text(bp, "instance_count"),
                ", ".join(map(str, bp.get("mandatory_measures") or [])),
                ", ".join(map(str, bp.get("sensor_streams") or [])),
            )
        )
    print_rows(rows)
    return EXIT_OK


def cmd_datasets(args: argparse.Namespace) -> int:
    datasets = _public_portal(args).datasets()
    if args.json:
        json_out(datasets)
        return EXIT_OK
    rows = [("key", "location", "environment", "duration (s)", "poseGT sources")]
    for dataset in datasets:
        rows.append(
            (
                field_text(dataset, "key"),
                field_text(dataset, "location"),
                field_text(dataset, "environment"),
                field_text(dataset, "duration_s"),
                ", ".join(map(str, dataset.get("pose_sources") or [])),
            )
        )
    print_rows(rows)
    return EXIT_OK


def cmd_table(args: argparse.Namespace) -> int:
    portal = _public_portal(args)
    group_by = [field for value in args.group_by for field in value.split(",") if field]
    if args.format == "json":
        json_out(portal.table(group_by=group_by, source=args.source))
    else:
        sys.stdout.write(visible(portal.table_csv(group_by=group_by, source=args.source)))
    return EXIT_OK
