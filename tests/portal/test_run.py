"""`python -m portal.run`, what `make run` ends in: both services start on the embedded default
(SQLite + the Celery filesystem broker, under a fresh VAR_DIR), serve a page, and stop cleanly.

Subprocesses only: no pytest-django database. The launcher gets a session of its own, so the
test can send a terminal's Ctrl-C (SIGINT to the whole process group) and then check that the
group is empty: no child, and no grandchild (the worker's pool process, embedded beat), is left.
"""

import os
import re
import shutil
import signal
import socket
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
START_S = 60  # bound for the page and the worker to be ready
STOP_S = 30  # bound for everything to be gone after the signal (portal.run.GRACE_S is 15)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def embedded_env(var_dir: Path) -> dict[str, str]:
    """The embedded default under var_dir, whatever this shell points the portal at."""
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in {"DATABASE_URL", "CELERY_BROKER_URL", "MEDIA_ROOT", "STATIC_ROOT"}
    }
    env.update(VAR_DIR=str(var_dir), DJANGO_SETTINGS_MODULE="portal.settings.base")
    return env


class Launcher:
    """`python -m portal.run` in a session of its own, its output collected by a thread."""

    def __init__(self, env: dict[str, str], port: int):
        self.port = port
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "portal.run", "--port", str(port)],
            cwd=ROOT,
            env=env,
            stdout=subprocess.PIPE,
            stderr=subprocess.STDOUT,
            text=True,
            start_new_session=True,
        )
        self.lines: list[str] = []
        self.reader = threading.Thread(target=self._read, daemon=True)
        self.reader.start()

    def _read(self) -> None:
        for line in self.proc.stdout:
            self.lines.append(line)

    def wait(self, timeout: float) -> int:
        """The launcher's exit status, once its output has been read to the end."""
        status = self.proc.wait(timeout=timeout)
        self.reader.join(timeout=5)
        return status

    @property
    def output(self) -> str:
        return "".join(self.lines)

    def child_pids(self) -> dict[str, int]:
        return {
            m[0]: int(m[1])
            for m in re.findall(r"portal\.run: (\w+) started, pid (\d+)", self.output)
        }

    def wait_until(self, predicate, what: str, deadline: float) -> None:
        while time.monotonic() < deadline:
            if predicate():
                return
            if self.proc.poll() is not None:
                pytest.fail(
                    f"portal.run exited ({self.proc.returncode}) before {what}:\n{self.output}"
                )
            time.sleep(0.25)
        pytest.fail(f"no {what} within {START_S} s:\n{self.output}")

    def home_status(self) -> int | None:
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{self.port}/", timeout=5) as r:
                return r.status
        except OSError:
            return None

    def group_empty(self) -> bool:
        try:
            os.killpg(self.proc.pid, 0)
        except ProcessLookupError:
            return True
        return False

    def kill(self) -> None:
        """Last resort, so that a failing test leaves nothing behind."""
        try:
            os.killpg(self.proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass  # the usual case: everything has stopped already
        self.proc.wait(timeout=10)


def pid_gone(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return True
    return False


@pytest.fixture(scope="module")
def migrated(tmp_path_factory) -> Path:
    """An embedded default migrated once for the module (`migrate` is seconds): the folder
    each test copies."""
    folder = tmp_path_factory.mktemp("migrated-var")
    migrate = subprocess.run(
        [sys.executable, "manage.py", "migrate", "--noinput"],
        cwd=ROOT,
        env=embedded_env(folder),
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert migrate.returncode == 0, migrate.stdout + migrate.stderr
    return folder


@pytest.fixture
def var_dir(migrated: Path, tmp_path: Path) -> Path:
    """A fresh, migrated embedded database: what `make run` has before it starts portal.run."""
    shutil.copytree(migrated, tmp_path, dirs_exist_ok=True)
    return tmp_path


@pytest.mark.slow
@pytest.mark.parametrize("ctrl_c", ["launcher", "group"])
def test_run_serves_a_page_and_stops_on_ctrl_c(var_dir: Path, ctrl_c: str) -> None:
    """SIGINT to the launcher alone, or to the whole group (a terminal's Ctrl-C): exit 0."""
    launcher = Launcher(embedded_env(var_dir), free_port())
    try:
        deadline = time.monotonic() + START_S
        launcher.wait_until(lambda: launcher.home_status() == 200, "GET / = 200", deadline)
        # The worker logs "celery@<host> ready." once it consumes from the broker.
        launcher.wait_until(
            lambda: re.search(r"celery@\S+ ready\.", launcher.output),
            "Celery worker ready",
            deadline,
        )
        pids = launcher.child_pids()
        assert set(pids) == {"web", "worker"}, launcher.output

        if ctrl_c == "launcher":
            os.kill(launcher.proc.pid, signal.SIGINT)
        else:
            os.killpg(launcher.proc.pid, signal.SIGINT)
        status = launcher.wait(STOP_S)

        assert status == 0, launcher.output
        assert "SIGINT received" in launcher.output
        assert "SIGKILL" not in launcher.output
        for name, pid in pids.items():
            assert pid_gone(pid), f"{name} (pid {pid}) is still running"
        deadline = time.monotonic() + 5
        while not launcher.group_empty() and time.monotonic() < deadline:
            time.sleep(0.1)
        assert launcher.group_empty(), "a process of portal.run's group is still running"
    finally:
        launcher.kill()


@pytest.mark.slow
def test_run_stops_the_worker_when_the_web_server_fails(var_dir: Path) -> None:
    """A port already taken: runserver exits, the launcher stops the worker and exits 1."""
    with socket.socket() as taken:
        taken.bind(("127.0.0.1", 0))
        taken.listen()
        launcher = Launcher(embedded_env(var_dir), taken.getsockname()[1])
        try:
            status = launcher.wait(START_S)
            assert status == 1, launcher.output
            assert "web exited on its own" in launcher.output
            for name, pid in launcher.child_pids().items():
                assert pid_gone(pid), f"{name} (pid {pid}) is still running"
        finally:
            launcher.kill()
