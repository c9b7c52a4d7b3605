"""What checking an uploaded trajectory costs: the worst accepted one (256 MiB, the cap), checked
a block at a time as the portal does, side by side with reading it whole as it used to.

Each check runs in a fresh process and reports its wall time and the growth of its peak
resident memory above the idle process (the kernel's VmHWM). `tests/api/test_upload_memory.py`
asserts the request's bound with the same measure; this script prints the figures that
`docs/reliability.md` quotes. Figures only: nothing here passes or fails.

    python benchmarks/uploads.py              # 256 MiB, blocks and whole
    python benchmarks/uploads.py --mib 64     # another size
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent

MEASURE = """
import json, sys, time
from pathlib import Path
sys.path.insert(0, {root!r})
from scoring.engine import readers

def hwm():
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
idle = hwm()
start = time.perf_counter()
if {whole!r}:
    poses = len(readers.read_estimate(Path({path!r}).read_bytes(), name="t.csv").t)
else:
    poses = readers.check_estimate_file({path!r}).records
print(json.dumps({{"s": time.perf_counter() - start, "mb": hwm() - idle, "poses": poses}}))
"""


def _trajectory(path: Path, mib: int) -> int:
    """A valid trajectory of about `mib` MiB, written a million poses at a time."""
    line_bytes = 48  # "1235640000.000000 -12.345678 56.789012 1.234567\n"
    poses = mib * 1024 * 1024 // line_bytes
    rng = np.random.default_rng(1)
    with path.open("w") as out:
        for start in range(0, poses, 1_000_000):
            count = min(1_000_000, poses - start)
            t = 1_235_640_000.0 + (start + np.arange(count)) * 0.01
            xy = rng.uniform(-99, 99, (count, 2))
            theta = rng.uniform(-3, 3, count)
            np.savetxt(out, np.column_stack([t, xy, theta]), fmt="%.6f")
    return path.stat().st_size


def _run(path: Path, whole: bool) -> dict[str, float]:
    code = MEASURE.format(root=str(ROOT), path=str(path), whole=whole)
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return json.loads(done.stdout)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--mib", type=int, default=256)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "trajectory.csv"
        size = _trajectory(path, args.mib)
        print(f"trajectory: {size / 1024 / 1024:.0f} MiB")
        print(f"{'check':<34} {'poses':>10} {'time':>8} {'peak above idle':>16}")
        for label, whole in (("in blocks (the portal)", False), ("read whole (before #12)", True)):
            figures = _run(path, whole)
            print(
                f"{label:<34} {figures['poses']:>10,} {figures['s']:>7.1f}s "
                f"{figures['mb']:>13.0f} MB"
            )


if __name__ == "__main__":
    main()
