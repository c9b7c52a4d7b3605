"""`python -m portal.run [--host H] [--port P]`: the web server and one Celery worker, together.

This is what `make run` ends in. The embedded default needs no other service, so one command
in the foreground is the whole portal: Django's development server and a Celery worker with
the scheduler embedded (`--beat`): the periodic sweep of stuck BSs must run even here, since
the filesystem broker loses the task a killed worker held, and the sweep is what re-queues it.

Both are child processes in the launcher's process group, so a Ctrl-C in the terminal reaches
all three. The launcher also stops them itself, so a signal sent to it alone (SIGINT, SIGTERM,
SIGHUP) or the exit of either child stops the other: nothing is left running.

Exit status: 0 when stopped on request (a signal) and both children ended within the grace
period; 1 when a child exited on its own (the other is stopped and the reason is printed) or
had to be killed with SIGKILL.
"""

import argparse
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

BASE_DIR = Path(__file__).resolve().parents[1]
# From SIGTERM to SIGKILL. An idle worker's warm shutdown takes about 7 s (the embedded beat and
# the filesystem transport stop on their next poll); a task still running after that is killed
# with the worker, and the sweep of stuck BSs (at worker start and periodically) re-queues it.
GRACE_S = 15.0
POLL_S = 0.2


def say(message: str) -> None:
    print(f"portal.run: {message}", flush=True)


def commands(host: str, port: int, var_dir: Path) -> dict[str, list[str]]:
    """The two children, started with this interpreter so they use the same virtualenv."""
    addr = f"[{host}]" if ":" in host else host
    return {
        # --noreload: one process to watch and stop (the autoreloader serves from a grandchild
        # and restarts it on every edit).
        "web": [sys.executable, "manage.py", "runserver", f"{addr}:{port}", "--noreload"],
        "worker": [
            sys.executable, "-m", "celery", "-A", "portal", "worker",
            "--beat", "--concurrency", "1", "--loglevel", "INFO",
            # beat's state file, otherwise ./celerybeat-schedule in the working directory
            "--schedule", str(var_dir / "celerybeat-schedule"),
        ],
    }  # fmt: skip


def stop(children: dict[str, subprocess.Popen]) -> bool:
    """SIGTERM every child still running, then SIGKILL what is left after GRACE_S.

    SIGTERM, not SIGINT: after a Ctrl-C the terminal has already sent SIGINT to the whole
    group, and a second SIGINT turns Celery's warm shutdown into a cold one. SIGTERM asks
    Celery for a warm shutdown however many times it comes. Returns False if SIGKILL was needed.
    """
    for child in children.values():
        if child.poll() is None:
            child.terminate()
    deadline = time.monotonic() + GRACE_S
    clean = True
    for name, child in children.items():
        try:
            child.wait(timeout=max(0.0, deadline - time.monotonic()))
        except subprocess.TimeoutExpired:
            say(f"{name} did not stop within {GRACE_S:.0f} s: SIGKILL")
            child.kill()
            child.wait()
            clean = False
    return clean


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(
        prog="python -m portal.run", description="The web server and one Celery worker, together."
    )
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on (%(default)s)")
    parser.add_argument("--port", type=int, default=8000, help="port to listen on (%(default)s)")
    args = parser.parse_args(argv)

    # The children inherit this environment: the embedded default unless told otherwise, and
    # unbuffered output so the two logs interleave as they happen.
    os.environ.setdefault("DJANGO_SETTINGS_MODULE", "portal.settings.base")
    os.environ.setdefault("PYTHONUNBUFFERED", "1")
    from django.conf import settings  # reads the settings only: no django.setup() needed

    # Handlers first, so that a signal arriving while the children start is not lost.
    received: list[int] = []
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
        signal.signal(sig, lambda signum, frame: received.append(signum))

    children: dict[str, subprocess.Popen] = {}
    for name, command in commands(args.host, args.port, Path(settings.VAR_DIR)).items():
        # start_new_session=False (the default): the children stay in this process group.
        children[name] = subprocess.Popen(command, cwd=BASE_DIR)
        say(f"{name} started, pid {children[name].pid}: {' '.join(command[1:])}")
    host = f"[{args.host}]" if ":" in args.host else args.host
    say(f"the portal is at http://{host}:{args.port}/ (Ctrl-C stops the web server and worker)")

    exited = None
    while not received and exited is None:
        time.sleep(POLL_S)
        exited = next((name for name, c in children.items() if c.poll() is not None), None)

    if received:
        say(f"{signal.Signals(received[0]).name} received: stopping the web server and worker")
    else:
        say(f"{exited} exited on its own (status {children[exited].returncode}): stopping the rest")
    clean = stop(children)
    statuses = ", ".join(f"{name} {child.returncode}" for name, child in children.items())
    status = 0 if received and clean else 1
    say(f"stopped ({statuses}); exit status {status}")
    return status


if __name__ == "__main__":
    sys.exit(main())
