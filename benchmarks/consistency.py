"""What D4.1's consistency check of a multi-robot dataset costs (docs/consistency.md).

Two one-hour components at 50 Hz (180,000 poses each: the engine's synthetic poseGT, two
robots driving laps of one building from different starts) are checked at the defaults
(30 m, 10 s windows, 1 m cells) and with a sonar's 5 m, and their shifts searched over ±1 h
in 1 s steps; then the real Bicocca 25b poseGT with itself. Each figure is the median wall
time of `--repeat` runs in this process, arrays in memory (reading the files is the readers'
cost, not the check's). Figures only: nothing here passes or fails.

    python benchmarks/consistency.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from scoring.engine import readers  # noqa: E402
from scoring.engine.consistency import Component, check_consistency  # noqa: E402
from scoring.engine.consistency_shifts import suggest_shifts  # noqa: E402
from scoring.engine.synthetic import FloorPlan, ground_truth_path  # noqa: E402

BICOCCA = ROOT.parent / "shared" / "data" / "rawseeds" / "Bicocca_2009-02-25b"
# About Bicocca's floor: three corridors of 80 m, 45 m across.
PLAN = FloorPlan(corridors=3, rooms_per_side=16)


def timed(run: Callable[[], object], repeat: int) -> tuple[float, object]:
    seconds, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = run()
        seconds.append(time.perf_counter() - start)
    return statistics.median(seconds), result


def report(label: str, components: list[Component], repeat: int, **parameters: float) -> None:
    seconds, result = timed(lambda: check_consistency(components, **parameters), repeat)
    verdict = "consistent" if result.consistent else f"{len(result.conflicts)} conflicts"
    print(f"{label:<44} check   {seconds:7.3f} s  {verdict}")
    seconds, shifts = timed(lambda: suggest_shifts(components, **parameters), repeat)
    print(f"{'':<44} search  {seconds:7.3f} s  ±1 h in 1 s steps: {shifts}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5)
    repeat = parser.parse_args().repeat
    a = ground_truth_path(duration_s=3600.0, seed=1, plan=PLAN)
    b = ground_truth_path(duration_s=3600.0, seed=2, plan=PLAN)
    pair = [Component("robot1", a), Component("robot2", b)]
    print(f"two components of {len(a.t):,} and {len(b.t):,} poses (1 h at 50 Hz)")
    report("synthetic, 30 m (laser)", pair, repeat)
    report("synthetic, 5 m (sonar)", pair, repeat, range_m=5.0)
    if BICOCCA.is_dir():
        gt = readers.read_ground_truth(BICOCCA / "Bicocca_2009-02-25b-GT-extended.csv")
        self_pair = [Component("25b", gt), Component("25b again", gt)]
        print(f"Bicocca 25b GT-extended: {len(gt.t):,} poses, {gt.t.max() - gt.t.min():.0f} s")
        report("25b with itself, 30 m", self_pair, repeat)


if __name__ == "__main__":
    main()
