"""What the portal's multi-robot check costs in a request (groundtruth.multirobot): reading
each component's stored poseGT file, D4.1's check, and the shift search, at the largest real
input the portal accepts to check in a request: two one-hour components at 50 Hz (180,000
poses each, the engine's synthetic poseGT written as RAWSEEDS GROUNDTRUTH files), then the
real Bicocca 25b GROUNDTRUTH with itself. The median wall time of `--repeat` runs; figures
only (docs/reliability.md, "Multi-robot consistency check").

    python benchmarks/multirobot.py [--repeat 3]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from scoring.engine import readers  # noqa: E402
from scoring.engine.consistency import Component, check_consistency  # noqa: E402
from scoring.engine.consistency_shifts import suggest_shifts  # noqa: E402
from scoring.engine.synthetic import (  # noqa: E402
    FloorPlan,
    ground_truth_path,
    write_groundtruth_csv,
)

BICOCCA = ROOT.parent / "shared" / "data" / "rawseeds" / "Bicocca_2009-02-25b"
PLAN = FloorPlan(corridors=3, rooms_per_side=16)


def timed(run: Callable[[], object], repeat: int) -> tuple[float, object]:
    seconds, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = run()
        seconds.append(time.perf_counter() - start)
    return statistics.median(seconds), result


def report(label: str, files: list[bytes], repeat: int) -> None:
    def read() -> list[Component]:
        return [
            Component(f"R{n} x", readers.read_ground_truth(data, name=f"R{n}.csv"), 0.0)
            for n, data in enumerate(files, start=1)
        ]

    read_s, components = timed(read, repeat)
    check_s, result = timed(lambda: check_consistency(components), repeat)
    search_s, _ = timed(lambda: suggest_shifts(components), repeat)
    poses = ", ".join(f"{len(c.ground_truth):,}" for c in components)
    print(
        f"{label} ({poses} poses): read {read_s:.2f} s, check {check_s:.2f} s "
        f"({len(result.conflicts)} conflicts), search {search_s:.2f} s, "
        f"in all {read_s + check_s + search_s:.2f} s"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    repeat = parser.parse_args().repeat
    with tempfile.TemporaryDirectory() as folder:
        files = []
        for seed in (1, 2):
            path = Path(folder) / f"robot{seed}.csv"
            write_groundtruth_csv(path, ground_truth_path(duration_s=3600.0, seed=seed, plan=PLAN))
            files.append(path.read_bytes())
    report("two one-hour components at 50 Hz", files, repeat)
    if BICOCCA.is_dir():
        data = (BICOCCA / "Bicocca_2009-02-25b-GROUNDTRUTH.csv").read_bytes()
        report("Bicocca 25b GROUNDTRUTH with itself", [data, data], repeat)


if __name__ == "__main__":
    main()
