"""The table benchmarks/load.py prints for one run: per request type its count, p50/p95/p99
latency (ms, exact, from every request's time), errors, and the server's mean CPU time per
request (ms, the `X-Request-CPU-Ms` header of benchmarks/load_cpu.py)."""

from __future__ import annotations

from collections import defaultdict

import numpy as np

TABLE_TARGET_MS = 500.0
TARGET_USERS = 50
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
OTHER_TYPES = ("log in", "own BS page")
SCORED = "submit → scored"  # not a request: from the API submission to the scores


def submitters_for(users: int) -> int:
    """A few of the users submit: one in ten, at least one."""
    return max(1, users // 10)


def report(users: int, duration: float, result: dict) -> int:
    """Print the table of one run; returns the number of errors."""
    times: dict[str, list[float]] = defaultdict(list)
    cpu: dict[str, list[float]] = defaultdict(list)
    failures: dict[str, int] = defaultdict(int)
    examples: dict[str, str] = {}
    for name, milliseconds, error, *server_cpu in result["requests"]:
        times[name].append(milliseconds)
        if server_cpu and server_cpu[0] is not None:
            cpu[name].append(server_cpu[0])
        if error:
            failures[name] += 1
            examples.setdefault(name, error)
    for name in TABLE_TYPES:
        times["score table, all views"] += times.get(name, [])
        cpu["score table, all views"] += cpu.get(name, [])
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
        f"{'errors':>7} {'error %':>8} {'CPU ms':>7}"
    )
    errors = 0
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
        # The server's mean CPU time per request of the type (X-Request-CPU-Ms).
        spent = f"{np.mean(cpu[name]):>7.1f}" if cpu.get(name) else f"{'':>7}"
        print(
            f"{name:<24} {count:>7} {p50:>8.0f} {p95:>8.0f} {p99:>8.0f} {bad:>7} "
            f"{100.0 * bad / count:>7.2f}% {spent}"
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
    table = np.asarray(times["score table, all views"], dtype=float)
    if users == TARGET_USERS and len(table):
        p95 = float(np.percentile(table, 95))
        verdict = "met" if p95 < TABLE_TARGET_MS and errors == 0 else "NOT met"
        print(
            f"target (0 errors, score table p95 < {TABLE_TARGET_MS:.0f} ms at "
            f"{TARGET_USERS} users): {verdict} (p95 {p95:.0f} ms, {errors} errors)"
        )
    return errors
