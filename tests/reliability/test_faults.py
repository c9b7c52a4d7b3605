"""Fault injection with real processes (issue #7): workers SIGKILLed while they score, Redis
restarted with work queued, PostgreSQL restarted during submissions, the broker link cut.

After each fault the system recovers by itself: every BS is scored exactly once (one score
per measure and poseGT source; the attempt counter says how many times a worker claimed it),
none is left queued or scoring, and the time from the fault to full recovery is reported
(terminal summary, junit XML properties, stdout). The servers are private
(tests/reliability/conftest.py): the suite's shared PostgreSQL and Redis are never touched.
"""

from __future__ import annotations

import threading
import time

import psycopg

from tests.reliability.conftest import record, wait_until
from tests.workers import LEASE_S


def _scoring(system) -> set[int]:
    return {bs for bs, s in system.solutions().items() if s["status"] == "scoring"}


def _accepted(responses) -> set[int]:
    assert [r.status_code for r in responses] == [201] * len(responses), [r.text for r in responses]
    return {r.json()["id"] for r in responses}


def test_sigkilled_workers_leave_every_bs_scored_once(system, record_property):
    web = system.start_web()
    worker = system.start_worker()
    ids = _accepted([system.submit(web, f"heavy {n}", heavy=True) for n in range(5)])

    killed: set[int] = set()

    def first_attempt_scoring() -> bool:
        # Kill a first attempt only, so that no BS runs out of attempts (that ends it failed,
        # which the poison-BS test of tests/scoring covers).
        return any(
            s["status"] == "scoring" and s["attempts"] == 1 and bs not in killed
            for bs, s in system.solutions().items()
        )

    for _ in range(3):
        wait_until(first_attempt_scoring, timeout=120, what="a BS in its first attempt")
        worker.kill()
        killed_at = time.monotonic()
        # What the dead worker held (an earlier victim may still wait for its lease to end).
        victims = _scoring(system) - killed
        assert len(victims) == 1, victims
        killed |= victims
        worker = system.start_worker()

    wait_until(system.settled, timeout=180, what="every BS to be scored")
    recovery = time.monotonic() - killed_at
    states = system.assert_each_scored_once(ids)
    assert len(killed) == 3
    assert {bs: s["attempts"] for bs, s in states.items()} == {
        bs: 2 if bs in killed else 1 for bs in ids
    }
    record(record_property, "3 worker SIGKILLs, 5 BSs: last kill to all scored", recovery)


def test_redis_restarted_empty_with_work_queued(system, record_property):
    web = system.start_web()
    worker = system.start_worker()
    heavy = _accepted([system.submit(web, "heavy, scoring", heavy=True)])
    wait_until(lambda: _scoring(system) == heavy, timeout=60, what="the heavy BS to be scoring")
    # The heavy BS scores in a second or two now, less than four submissions take: the
    # worker's consumer is held so that the light BSs' messages surely wait in Redis.
    with worker.consumer_frozen():
        queued = _accepted([system.submit(web, f"light {n}") for n in range(4)])
        assert all(system.solutions()[bs]["status"] == "queued" for bs in queued)

        system.redis.stop()  # the queued messages die with it: Redis keeps nothing on disk
        restarted_at = time.monotonic()
        system.redis.start()

    wait_until(system.settled, timeout=120, what="every BS to be scored")
    recovery = time.monotonic() - restarted_at
    states = system.assert_each_scored_once(heavy | queued)
    # Each BS was claimed once: the in-flight one finished, the lost ones were re-sent by
    # the sweep (their messages were gone) and claimed once.
    assert {bs: s["attempts"] for bs, s in states.items()} == dict.fromkeys(heavy | queued, 1)
    log = "".join(w.log.read_text(errors="replace") for w in system.workers)
    assert "swept" in log
    record(record_property, "Redis restarted empty, 4 BSs queued: restart to all scored", recovery)


def _cut_a_submission_in_its_transaction(system) -> bool:
    """Terminate the web's connection that holds an open transaction, if one does now."""
    try:
        rows = system.query(
            "SELECT count(pg_terminate_backend(pid)) FROM pg_stat_activity "
            "WHERE datname = current_database() AND application_name = 'web' "
            "AND state = 'idle in transaction'"
        )
    except psycopg.OperationalError:
        return False
    return rows[0][0] > 0


def test_postgres_restarted_during_submissions(system, record_property):
    # Persistent connections with health checks, as production runs (CONN_MAX_AGE): a stale
    # connection after the restart must not fail the next request.
    web = system.start_web(conn_max_age="60", conn_health_checks="True")
    system.start_worker()
    scoring = _accepted([system.submit(web, "heavy, scoring", heavy=True)])
    wait_until(lambda: _scoring(system) == scoring, timeout=60, what="the heavy BS to score")

    answers: list[tuple[str, float, float, object]] = []  # title, started, finished, response
    stop = threading.Event()

    stopped = threading.Event()

    def researcher() -> None:
        n = 0
        while not stop.is_set():
            title = f"request {n}"
            started = time.monotonic()
            # Heavy uploads until the fault: their transaction lasts long enough to be cut.
            response = system.submit(web, title, heavy=not stopped.is_set())
            answers.append((title, started, time.monotonic(), response))
            if response.status_code == 503:
                time.sleep(0.5)  # a client waits (Retry-After; shorter here, for speed)
            n += 1

    thread = threading.Thread(target=researcher)
    thread.start()
    try:
        # PostgreSQL goes down while a submission holds an open transaction: its connection
        # is cut first (it was in the middle of its work), then the server stops.
        tried_at: list[float] = []

        def cut() -> bool:
            tried_at.append(time.monotonic())  # before the cut: its request is in flight
            return _cut_a_submission_in_its_transaction(system)

        wait_until(cut, timeout=60, what="a submission in its transaction", every=0.01)
        cut_at = tried_at[-1]
        system.postgres.stop()
        stopped_at = time.monotonic()
        stopped.set()
        api = web.session.get(f"{web.url}/api/v1/solutions/?mine=1", timeout=10)
        page = web.session.get(f"{web.url}/table/", timeout=10)
        time.sleep(max(0.0, stopped_at + 2.0 - time.monotonic()))
        system.postgres.start()
        up_at = time.monotonic()
        time.sleep(2.0)  # requests go on after the restart
    finally:
        stop.set()
        thread.join(timeout=120)

    for answer in (api, page):
        assert answer.status_code == 503 and answer.headers["Retry-After"] == "5"
    assert api.json()["error"]["code"] == "unavailable"
    assert page.headers["Content-Type"].startswith("text/html")
    assert "Try again in 5 seconds" in page.text

    refused = [(t, r) for t, _, _, r in answers if r.status_code != 201]
    assert refused, "no request met the database down"
    for _, response in refused:
        assert response.status_code == 503, response.text
        assert response.headers["Retry-After"] == "5"
        assert response.json()["error"]["code"] == "unavailable"
    # The request whose transaction was cut was refused (its transaction rolled back).
    in_flight = [r for _, started, finished, r in answers if started < cut_at < finished]
    assert [r.status_code for r in in_flight] == [503]
    # With the database back every request succeeds, the first ones on stale connections too.
    assert all(r.status_code == 201 for _, started, _, r in answers if started > up_at)

    retried = [system.submit(web, title) for title, _ in refused]  # the client's retry
    accepted = {r.json()["id"] for _, _, _, r in answers if r.status_code == 201}
    accepted |= scoring | _accepted(retried)
    wait_until(system.settled, timeout=180, what="every BS to be scored")
    recovery = time.monotonic() - up_at

    system.assert_files_match_rows()  # nothing half-stored: the interrupted ones left nothing
    titles = {s["title"] for s in system.solutions().values()}
    # Every title was accepted once in the end; a 503 after a commit would show up as a title
    # stored twice (possible in principle, between COMMIT and the response): it is counted.
    stored = system.solutions()
    twice = len(stored) - len(titles)
    states = system.assert_each_scored_once(set(stored))
    assert accepted <= set(stored)
    assert all(s["attempts"] <= 2 for s in states.values())
    record(
        record_property,
        f"PostgreSQL restarted ({len(answers)} requests, {len(refused)} answered 503, "
        f"{twice} stored twice): back up to all scored",
        recovery,
    )


def test_broker_link_cut_and_restored(system, record_property):
    from tests.reliability.servers import CuttableProxy

    system.proxy = CuttableProxy(system.redis.port)  # web and workers reach Redis through it
    # The web's queue lease as long as production's: a BS whose task could not be sent must
    # not wait for it to run out.
    web = system.start_web(extra_env={"SCORING_QUEUE_LEASE_S": "600"})
    system.start_worker()
    heavy = _accepted([system.submit(web, "heavy, scoring", heavy=True)])
    wait_until(lambda: _scoring(system) == heavy, timeout=60, what="the heavy BS to score")
    queued = _accepted([system.submit(web, f"queued {n}") for n in range(3)])

    system.proxy.cut()
    cut_at = time.monotonic()
    during = [system.submit(web, f"during the cut {n}") for n in range(2)]
    slowest = time.monotonic() - cut_at
    committed = _accepted(during)  # committed, so a success, though the task was not sent
    assert all(system.solutions()[bs]["status"] == "queued" for bs in committed)
    time.sleep(max(0.0, cut_at + 4.0 - time.monotonic()))
    system.proxy.restore()
    restored_at = time.monotonic()

    wait_until(system.settled, timeout=120, what="every BS to be scored")
    recovery = time.monotonic() - restored_at
    states = system.assert_each_scored_once(heavy | queued | committed)
    assert all(s["attempts"] <= 2 for s in states.values())
    assert max(s["attempts"] for bs, s in states.items() if bs not in heavy) == 1
    record(
        record_property,
        f"broker link cut {restored_at - cut_at:.0f} s (2 submissions during it, "
        f"{slowest:.1f} s): restore to all scored",
        recovery,
    )
    # The web could not send their tasks, and the sweep sent them without waiting for the
    # web's queue lease (600 s) to run out.
    log = web.log.read_text(errors="replace")
    assert all(f"BS {bs}: scoring task not sent" in log for bs in committed), log[-3000:]
    assert recovery < 600 - LEASE_S
