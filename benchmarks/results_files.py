"""What `--save-results`, reading a results file back and `--plot` cost: wall time and peak
memory (tracemalloc) on an ATE of a long synthetic run at the bounds' scale, and on hostile
results files. Figures only, for docs/reliability.md ("Results files"): nothing passes or fails.

    python benchmarks/results_files.py [POSES]     # default 180,000 (one hour at 50 Hz)
"""

from __future__ import annotations

import sys
import tempfile
import time
import tracemalloc
import zipfile
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
# The repository first: this folder's own scoring.py would shadow the package.
sys.path.insert(0, str(ROOT))

from scoring.engine import results  # noqa: E402
from scoring.engine.errors import ScoringError  # noqa: E402
from scoring.engine.outputs import MeasureOutput  # noqa: E402


def _run(action) -> object:
    try:
        return action()
    except ScoringError as error:
        return f"refused: {error.reason}"


def _measured(what: str, action) -> object:
    """Wall time of one run, then the peak of another under tracemalloc (which slows it)."""
    start = time.perf_counter()
    value = _run(action)
    seconds = time.perf_counter() - start
    tracemalloc.start()
    _run(action)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    answer = value if isinstance(value, str) else "done"
    print(f"{what:<44} {seconds:7.3f} s  peak {peak / 2**20:6.1f} MiB  {answer}")
    return value


def _ate_output(n: int) -> MeasureOutput:
    rng = np.random.default_rng(1)
    t = 1.2e9 + np.arange(n) * 0.02
    xy = np.cumsum(rng.normal(0, 0.01, (n, 2)), axis=0)
    arrays = {
        "t": t,
        "errors": np.abs(rng.normal(0.3, 0.1, n)),
        "estimate_xy": xy + rng.normal(0, 0.05, (n, 2)),
        "ground_truth_xy": xy,
        "rotation_errors": np.abs(rng.normal(0, 0.01, n)),
    }
    return MeasureOutput("ate", {"translation": {"mean": 0.3}}, arrays)


def main() -> None:
    poses = int(sys.argv[1]) if len(sys.argv) > 1 else 180_000
    folder = Path(tempfile.mkdtemp(prefix="results-bench-"))
    output = _ate_output(poses)
    target = folder / "ate.zip"
    _measured(
        f"save an ATE of {poses} poses",
        lambda: results.save_results(target, printed={}, outputs=[output], settings={}),
    )
    print(f"{'':<44} {target.stat().st_size / 2**20:7.1f} MiB on disk")
    _measured("read it back", lambda: results.load_results(target))
    bomb = folder / "bomb.zip"
    with zipfile.ZipFile(bomb, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("results.json", b" " * (1024 * 2**20))
    size = bomb.stat().st_size // 1024
    _measured(f"a 1 GiB member in {size} kB", lambda: results.load_results(bomb))
    many = folder / "many.zip"
    with zipfile.ZipFile(many, "w") as archive:
        for i in range(100_000):
            archive.writestr(f"measures/ate/a{i}.npy", b"")
    _measured("100,000 empty members", lambda: results.load_results(many))
    page = folder / "ate.html"
    from scoring.engine.plotfile import drawn_for, write_plot

    context = {"gt_t": output.arrays["t"], "gt_xy": output.arrays["ground_truth_xy"]}
    with_line = MeasureOutput("ate", output.summary, output.arrays, {**context, "gt_name": "gt"})
    _measured(
        "--plot ate.html (plotly imported before)",
        lambda: write_plot(str(page), drawn_for([with_line]), title="bench", printed={}),
    )
    print(f"{'':<44} {page.stat().st_size / 2**20:7.1f} MiB on disk")


if __name__ == "__main__":
    main()
