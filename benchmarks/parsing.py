"""Parsing a large trajectory file: the engine's readers against the candidates, side by side.

Each candidate parses the benchmark's two files (one hour of poseGT at 50 Hz and a BS
trajectory at 75 Hz, `timestamp, x, y, theta`) in its own child process, so that its import
is timed too (a whole `python -m scoring ate` pays it): the import, the parse, and the
child's CPU seconds and peak memory. Candidates whose library is not installed are listed as
such. The engine's distribution holds numpy, scipy and pyproj only (issue 16), which is why
its reader is its own vectorised path over the bytes (scoring/engine/readers/fast.py), with
numpy.loadtxt kept as the exact path for every file outside the plain case.

Figures only: nothing here passes or fails. Run: `python benchmarks/parsing.py [--keep DIR]`.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def _bench_scoring():
    """benchmarks/scoring.py (its dataset and its child-process timer), by path: its name is
    the project package's."""
    spec = importlib.util.spec_from_file_location(
        "bench_scoring", ROOT / "benchmarks" / "scoring.py"
    )
    module = importlib.util.module_from_spec(spec)
    sys.modules["bench_scoring"] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


_bench = _bench_scoring()
generate, run = _bench.generate, _bench.run

# Each child prints "import_s parse_s"; `FILES` are the two files, in the working folder.
_TIMED = """
import sys, time
start = time.perf_counter()
{imports}
imported = time.perf_counter()
for name in ("gt.csv", "estimate.csv"):
    {parse}
print(imported - start, time.perf_counter() - imported)
"""

CANDIDATES: dict[str, tuple[str, str]] = {
    "engine readers (fast path)": (
        "from scoring.engine import readers",
        "readers.read_trajectory(name)",
    ),
    "engine readers, exact path only": (
        "from scoring.engine import readers\n"
        "from scoring.engine.readers import table\n"
        "table.fast_values = lambda data, allowed: None",
        "readers.read_trajectory(name)",
    ),
    "numpy.loadtxt (delimiter=',')": (
        "import numpy as np",
        "np.loadtxt(name, delimiter=',', ndmin=2)",
    ),
    "numpy.fromstring (sep=' ')": (
        "import numpy as np",
        "np.fromstring(open(name, 'rb').read().replace(b',', b' '), sep=' ')",
    ),
    "pandas.read_csv (C engine)": (
        "import pandas as pd",
        "pd.read_csv(name, header=None, skipinitialspace=True).to_numpy()",
    ),
    "polars.read_csv": (
        "import polars as pl",
        "pl.read_csv(name, has_header=False).to_numpy()",
    ),
    "pyarrow.csv.read_csv": (
        "import pyarrow.csv as pc",
        "pc.read_csv(name, read_options=pc.ReadOptions(autogenerate_column_names=True))",
    ),
}


def measure(folder: Path, label: str, imports: str, parse: str, repeat: int) -> str:
    code = _TIMED.format(imports=imports, parse=parse)
    results = [run([sys.executable, "-c", code], folder) for _ in range(repeat)]
    failed = [result for result in results if result.returncode != 0]
    if failed:
        tail = (failed[0].stderr.strip().splitlines() or ["?"])[-1]
        return f"{label:<34} not available: {tail[:60]}"
    best = min(results, key=lambda result: result.seconds)
    imported, parsed = (float(value) for value in best.stdout.split())
    return (
        f"{label:<34} {imported:>8.3f} {parsed:>8.3f} {best.seconds:>8.3f} "
        f"{best.cpu_seconds:>7.2f} {best.peak_mib:>9.0f}"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=3600.0, help="dataset seconds")
    parser.add_argument("--repeat", type=int, default=3, help="runs per candidate (best)")
    parser.add_argument("--keep", metavar="DIR", help="write the dataset here and keep it")
    args = parser.parse_args()
    args.associations, args.seed = 2000, 0
    with tempfile.TemporaryDirectory(prefix="rawseeds-parse-") as scratch:
        folder = Path(args.keep) if args.keep else Path(scratch)
        if not (folder / "estimate.csv").exists():
            generate(folder, args)
        sizes = sum((folder / name).stat().st_size for name in ("gt.csv", "estimate.csv"))
        print(
            f"gt.csv + estimate.csv: {sizes / 1e6:.1f} MB; best of {args.repeat}; load average "
            f"{os.getloadavg()[0]:.2f} at the start ({time.strftime('%H:%M:%S')})"
        )
        print(
            f"{'candidate':<34} {'import s':>8} {'parse s':>8} {'wall s':>8} {'cpu s':>7} "
            f"{'peak MiB':>9}"
        )
        for label, (imports, parse) in CANDIDATES.items():
            print(measure(folder, label, imports, parse, args.repeat), flush=True)
        print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
