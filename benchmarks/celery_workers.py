"""The Celery worker the benchmarks start (load.py, rescore.py): one process of concurrency 1,
quiet, without gossip and mingle (nothing to learn from the others), named `name`@host."""

from __future__ import annotations

import sys


def worker_command(name: str) -> list[str]:
    return [
        sys.executable,
        "-m",
        "celery",
        "-A",
        "portal",
        "worker",
        "--concurrency",
        "1",
        "--loglevel",
        "WARNING",
        "--without-gossip",
        "--without-mingle",
        "-n",
        f"{name}@%h",
    ]
