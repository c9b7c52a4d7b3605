"""The table benchmarks/load.py prints for one run: per request type its count, p50/p95/p99
latency (ms, exact, from every request's time), errors, the server's mean CPU time per
request and the 95th percentile of the time the request spent inside Django (ms, the
`X-Request-CPU-Ms` and `X-Request-Wall-Ms` headers of benchmarks/load_cpu.py): a p95 far above
the time in Django is time spent waiting for a server thread, not working."""

from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

import numpy as np

TABLE_TARGET_MS = 500.0
TARGET_USERS = 50
# Issue 15's goal: at TARGET_100_USERS, p95 under TARGET_100_MS on every request type, 0 errors.
TARGET_100_USERS = 100
TARGET_100_MS = 300.0
# The rows of the report, in this order; the locustfile names its requests with them.
TABLE_TYPES = (
    "table page",
    "table grouped",
    "table sorted",
    "table filtered",
    "table page 2",
    "table, signed in",
)
REQUEST_TYPES = (*TABLE_TYPES, "BS page", "status poll", "API submit", "API solution poll")
OTHER_TYPES = ("log in", "API solution", "own BS page")
SCORED = "submit → scored"  # not a request: from the API submission to the scores


def submitters_for(users: int) -> int:
    """A few of the users submit: one in ten, at least one."""
    return max(1, users // 10)


@dataclass(frozen=True)
class RunSummary:
    """What a run's table says in brief: its errors, and the request type whose p95 (ms) was
    the highest (the time to a BS's scores is not a request, and is left out)."""

    users: int
    errors: int
    worst_type: str
    worst_p95_ms: float


def report(users: int, duration: float, result: dict) -> RunSummary:
    """Print the table of one run; returns its summary."""
    times: dict[str, list[float]] = defaultdict(list)
    cpu: dict[str, list[float]] = defaultdict(list)
    wall: dict[str, list[float]] = defaultdict(list)
    failures: dict[str, int] = defaultdict(int)
    examples: dict[str, str] = {}
    for name, milliseconds, error, *server in result["requests"]:
        times[name].append(milliseconds)
        if server and server[0] is not None:
            cpu[name].append(server[0])
        if len(server) > 1 and server[1] is not None:
            wall[name].append(server[1])
        if error:
            failures[name] += 1
            examples.setdefault(name, error)
    for name in TABLE_TYPES:
        times["score table, all views"] += times.get(name, [])
        cpu["score table, all views"] += cpu.get(name, [])
        wall["score table, all views"] += wall.get(name, [])
        failures["score table, all views"] += failures.get(name, 0)
    scored = result["scored"]
    for _, milliseconds in scored:
        times[SCORED].append(milliseconds)
    failed = result["failed"]
    failures[SCORED] += len(failed)
    names = [*REQUEST_TYPES, "score table, all views", *OTHER_TYPES, SCORED]
    names += sorted(set(times) - set(names))
    print(f"\n{users} users ({submitters_for(users)} submitting), {duration:g} s")
    print(
        f"{'request type':<24} {'count':>7} {'p50 ms':>8} {'p95 ms':>8} {'p99 ms':>8} "
        f"{'errors':>7} {'error %':>8} {'CPU ms':>7} {'Django p95':>10}"
    )
    errors = 0
    worst = ("", 0.0)
    for name in names:
        sample = np.asarray(times.get(name, []), dtype=float)
        count = len(sample) + (len(failed) if name == SCORED else 0)
        if count == 0:
            print(f"{name:<24} {0:>7}")
            continue
        p50, p95, p99 = (
            (np.percentile(sample, q) for q in (50, 95, 99)) if len(sample) else (float("nan"),) * 3
        )
        bad = failures.get(name, 0)
        if name != "score table, all views":
            errors += bad
        if name != SCORED and len(sample) and p95 > worst[1]:
            worst = (name, float(p95))
        # The server's mean CPU time per request of the type (X-Request-CPU-Ms), and the p95
        # of the time inside Django (X-Request-Wall-Ms).
        spent = f"{np.mean(cpu[name]):>7.1f}" if cpu.get(name) else f"{'':>7}"
        inside = f"{np.percentile(wall[name], 95):>10.0f}" if wall.get(name) else ""
        print(
            f"{name:<24} {count:>7} {p50:>8.0f} {p95:>8.0f} {p99:>8.0f} {bad:>7} "
            f"{100.0 * bad / count:>7.2f}% {spent} {inside}".rstrip()
        )
    total = len(result["requests"])
    print(
        f"requests: {total} in {duration:g} s = {total / duration:.1f}/s; "
        f"BSs submitted {result['submitted']}, scored {len(scored)}, failed {len(failed)}, "
        f"still queued or scoring at the end {result['submitted'] - len(scored) - len(failed)}"
    )
    for name, text in examples.items():
        print(f"  first error of {name}: {text}")
    print(f"errors: {errors} of {total + result['submitted']}")
    _targets(users, times["score table, all views"], errors=errors, worst=worst)
    return RunSummary(users=users, errors=errors, worst_type=worst[0], worst_p95_ms=worst[1])


def _targets(users: int, table_ms: list[float], *, errors: int, worst: tuple[str, float]) -> None:
    """The verdicts on issue 7's target (at 50 users) and issue 15's (at 100 users)."""
    table = np.asarray(table_ms, dtype=float)
    if users == TARGET_USERS and len(table):
        p95 = float(np.percentile(table, 95))
        verdict = "met" if p95 < TABLE_TARGET_MS and errors == 0 else "NOT met"
        print(
            f"target (0 errors, score table p95 < {TABLE_TARGET_MS:.0f} ms at "
            f"{TARGET_USERS} users): {verdict} (p95 {p95:.0f} ms, {errors} errors)"
        )
    if users == TARGET_100_USERS:
        verdict = "met" if worst[1] < TARGET_100_MS and errors == 0 else "NOT met"
        print(
            f"target (0 errors, p95 < {TARGET_100_MS:.0f} ms on every request type at "
            f"{TARGET_100_USERS} users): {verdict} (highest p95 {worst[1]:.0f} ms, "
            f"{worst[0]}; {errors} errors)"
        )
