"""What a multi-robot BS costs a worker's engine (scoring.engine.multirobot): ATE (RT fitted
per robot) and RPE (consecutive poseGT poses) of the real GraphSLAM Laser.csv against the
real Bicocca 25b GT-extended, as 2 and as 8 robots (each shifted 2,000 s after the one
before). The median wall time of `--repeat` runs; figures only (docs/reliability.md).

    python benchmarks/multirobot_scoring.py [--repeat 3] [--data ../shared/data/rawseeds]
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # before benchmarks/ (its scoring.py would shadow the package)

from scoring.engine import readers  # noqa: E402
from scoring.engine.data import Trajectory  # noqa: E402
from scoring.engine.multirobot import Robot, multirobot_ate, multirobot_rpe  # noqa: E402
from scoring.engine.rpe import relations_from_ground_truth  # noqa: E402

SESSION = "Bicocca_2009-02-25b"
DEFAULT_DATA = ROOT.parent / "shared" / "data" / "rawseeds"


def _shifted(trajectory: Trajectory, offset: float) -> Trajectory:
    return Trajectory(t=trajectory.t + offset, xy=trajectory.xy, theta=trajectory.theta)


def _median(run, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--data", type=Path, default=DEFAULT_DATA)
    args = parser.parse_args()
    folder = args.data / SESSION
    estimate = readers.read_estimate(folder / "GraphSLAM Laser.csv")
    truth = readers.read_ground_truth(folder / f"{SESSION}-GT-extended.csv")
    for count in (2, 8):
        robots = [
            Robot(f"R{i + 1}", _shifted(estimate, 2000.0 * i), _shifted(truth, 2000.0 * i))
            for i in range(count)
        ]
        relations = [relations_from_ground_truth(robot.ground_truth) for robot in robots]
        ate_s = _median(lambda robots=robots: multirobot_ate(robots), args.repeat)
        rpe_s = _median(
            lambda robots=robots, relations=relations: multirobot_rpe(robots, relations),
            args.repeat,
        )
        print(f"{count} robots x {len(truth)} poseGT poses: ATE {ate_s:.3f} s, RPE {rpe_s:.3f} s")


if __name__ == "__main__":
    main()
