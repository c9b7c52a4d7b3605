"""`ate` reads the estimate in a forked child while it reads the poseGT: the same numbers and
the same `file:line: reason` as a serial read, whatever the child manages to hand back."""

import json
import os
import threading

import numpy as np
import pytest

from scoring.engine import forked, readers
from scoring.engine.cli import main
from scoring.engine.data import Trajectory

BICOCCA = "Bicocca_2009-02-25b"


@pytest.fixture
def always_fork(monkeypatch):
    """Fork for files of any size, on a machine of any load (the suite's files are small)."""
    monkeypatch.setattr(forked, "MIN_FILE_BYTES", 0)
    monkeypatch.setattr(forked, "_idle_core", lambda: True)
    # pytest-xdist's worker runs its own threads (execnet): they hold no lock the read takes.
    monkeypatch.setattr(forked, "_single_threaded", lambda: True)
    forks = []
    real_fork = os.fork

    def counted_fork():
        pid = real_fork()
        if pid:
            forks.append(pid)
        return pid

    monkeypatch.setattr(os, "fork", counted_fork)
    return forks


@pytest.fixture
def bicocca(rawseeds):
    folder = rawseeds / BICOCCA
    return str(folder / f"{BICOCCA}-GT-extended.csv"), str(folder / "GraphSLAM Laser.csv")


def _ate(capsys, gt: str, est: str) -> tuple[int, str, str]:
    code = main(["ate", "--gt", gt, "--est", est])
    out, err = capsys.readouterr()
    return code, out, err


def test_the_child_hands_back_the_trajectory_bit_for_bit_and_read_only(always_fork, bicocca):
    _, est = bicocca
    wait = forked.start(lambda: readers.read_estimate(est), est)
    handed = wait()
    assert len(always_fork) == 1
    serial = readers.read_estimate(est)
    assert isinstance(handed, Trajectory)
    for name in ("t", "xy", "theta"):
        array = getattr(handed, name)
        assert array.tobytes() == getattr(serial, name).tobytes()
        assert not array.flags.writeable
        with pytest.raises(ValueError, match="read-only"):
            array[0] = 0.0
    rows = len(serial.t)
    assert [handed.origin.line_of(row) for row in (0, rows - 1)] == [
        serial.origin.line_of(row) for row in (0, rows - 1)
    ]


def test_ate_prints_the_same_json_forked_or_not(always_fork, bicocca, capsys, monkeypatch):
    gt, est = bicocca
    code, forked_out, _ = _ate(capsys, gt, est)
    assert code == 0 and len(always_fork) == 1
    monkeypatch.setattr(forked, "MIN_FILE_BYTES", 1 << 62)
    code, serial_out, _ = _ate(capsys, gt, est)
    assert code == 0 and len(always_fork) == 1  # no second fork
    assert forked_out == serial_out
    assert json.loads(forked_out)["translation"]["n"] > 1000


def test_a_bad_estimate_is_reported_as_a_serial_read_reports_it(
    always_fork, bicocca, capsys, tmp_path
):
    gt, _ = bicocca
    est = tmp_path / "est.csv"
    est.write_text("1235600000.0 1 2 0.1\n1235600001.0 1 x 0.1\n")
    code, _, err = _ate(capsys, gt, str(est))
    assert code == 2 and len(always_fork) == 1
    assert err.startswith("est.csv:2: field 3 is not a number: 'x'")


def test_a_bad_poseGT_is_reported_first_and_the_child_is_reaped(
    always_fork, bicocca, capsys, tmp_path
):
    _, est = bicocca
    gt = tmp_path / "gt.csv"
    gt.write_text("1235600000.0 1 2 0.1\n1235599999.0 1 2 0.1\n")
    code, _, err = _ate(capsys, str(gt), est)
    assert code == 2 and len(always_fork) == 1
    assert err.startswith("gt.csv:2: timestamp")
    with pytest.raises(ChildProcessError):
        os.waitpid(always_fork[0], os.WNOHANG)  # already waited for


def test_a_missing_estimate_is_read_serially_and_says_so(always_fork, bicocca, capsys, tmp_path):
    gt, _ = bicocca
    code, _, err = _ate(capsys, gt, str(tmp_path / "none.csv"))
    assert code == 2 and not always_fork  # nothing to fork for
    assert "none.csv: cannot read" in err


def test_a_result_without_room_or_a_failing_child_leaves_the_read_to_the_caller(
    always_fork, bicocca, monkeypatch
):
    _, est = bicocca
    monkeypatch.setattr(forked, "_ROOM_PER_FILE_BYTE", 0)
    monkeypatch.setattr(forked, "_ROOM_EXTRA", 64)
    assert forked.start(lambda: np.zeros(1000), est)() is None

    def fails():
        raise RuntimeError("in the child")

    assert forked.start(fails, est)() is None
    assert len(always_fork) == 2


def test_no_fork_for_small_files_or_a_busy_machine(bicocca, monkeypatch):
    _, est = bicocca
    monkeypatch.setattr(forked, "MIN_FILE_BYTES", 1 << 62)
    assert forked.start(lambda: 1, est)() is None
    monkeypatch.setattr(forked, "MIN_FILE_BYTES", 0)
    monkeypatch.setattr(os, "getloadavg", lambda: (64.0, 64.0, 64.0))
    assert forked.start(lambda: 1, est)() is None


def test_no_room_for_a_huge_file_leaves_the_read_to_the_caller(always_fork, bicocca, monkeypatch):
    _, est = bicocca
    monkeypatch.setattr(forked, "_ROOM_PER_FILE_BYTE", 1 << 50)  # more than any memory
    assert forked.start(lambda: 1, est)() is None
    assert not always_fork


def test_with_another_thread_running_the_read_is_left_to_the_caller(monkeypatch, bicocca):
    monkeypatch.setattr(forked, "MIN_FILE_BYTES", 0)
    monkeypatch.setattr(forked, "_idle_core", lambda: True)
    _, est = bicocca
    release = threading.Event()
    other = threading.Thread(target=release.wait)
    other.start()
    try:
        assert forked.start(lambda: readers.read_estimate(est), est)() is None
    finally:
        release.set()
        other.join()
