"""Scoring speed: `python -m scoring` against evo on a one-hour synthetic dataset.

Generates the dataset D4.1 sizes call for (one hour of poseGT at 50 Hz, a BS trajectory at
75 Hz, 2,000 associations) into a temporary folder, then runs each command as its own process,
as a researcher would, and prints its whole-process wall time and peak memory (the child's
`ru_maxrss`, from `os.wait4`), with the RMSE each tool reports, side by side. Last come the
figures beside their goals (issue 15): evo's ATE + RPE seconds over ours at least 20x, our peak
memory at most evo's, `ate` alone at most 0.35 s, and `all` (every measure, one process); ME
under 0.5 s.

Like with like: evo is given the same poses as TUM files, RPE over consecutive poseGT pairs
(delta 1 frame; with --all_pairs that is the same N - 1 pairs). With `--sync_method
interpolation` evo resamples the estimate at the poseGT timestamps as the engine does, and the
two report the same numbers; evo's default (nearest_time) pairs each poseGT pose with the
nearest estimated one instead, which is faster and less exact, and is timed too. evo_rpe runs
without -a: RPE does not depend on the alignment, and the engine's rpe does not align.

The engine's modules are compiled to bytecode before the runs (`compile_bytecode`), as an
installed engine's are. Figures only: nothing here passes or fails. `make bench` runs it.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

BIN = Path(sys.executable).parent  # the virtualenv's bin: python, evo_ape, evo_rpe
ROOT = Path(__file__).resolve().parents[1]
ATE_TARGET_RATIO = 20.0
ATE_ALONE_TARGET_S = 0.35
ME_TARGET_S = 0.5


@dataclass(frozen=True)
class Command:
    label: str
    argv: list[str]
    tool: str  # "ours" or "evo": how to read the RMSE it prints
    measure: str  # "ate", "rpe", "me" or "all"


@dataclass(frozen=True)
class Run:
    seconds: float
    cpu_seconds: float  # user + system: less sensitive than wall time to a busy machine
    peak_mib: float
    returncode: int
    stdout: str
    stderr: str


def run(argv: list[str], cwd: Path) -> Run:
    """Run argv as a child process: wall seconds from spawn to exit, the child's peak RSS.

    A child's ru_maxrss starts from its parent's RSS at the fork (Linux keeps the high-water
    mark across exec), so this script imports nothing heavy: numpy stays in the children.
    """
    with tempfile.TemporaryFile() as out, tempfile.TemporaryFile() as err:
        start = time.perf_counter()
        process = subprocess.Popen(argv, cwd=cwd, stdout=out, stderr=err)
        _, status, usage = os.wait4(process.pid, 0)
        seconds = time.perf_counter() - start
        process.returncode = os.waitstatus_to_exitcode(status)  # reaped here, not by Popen
        out.seek(0)
        err.seek(0)
        return Run(
            seconds=seconds,
            cpu_seconds=usage.ru_utime + usage.ru_stime,
            peak_mib=usage.ru_maxrss / 1024.0,  # Linux reports KiB
            returncode=process.returncode,
            stdout=out.read().decode("utf-8", "replace"),
            stderr=err.read().decode("utf-8", "replace"),
        )


def reported_rmse(command: Command, result: Run) -> str:
    """The headline number each tool printed, to show both computed the same thing."""
    if command.tool == "floor" and result.returncode == 0:
        return ""
    if result.returncode != 0:
        tail = (result.stderr.strip().splitlines() or ["?"])[-1]
        return f"FAILED (exit {result.returncode}): {tail[:70]}"
    if command.tool == "evo":
        match = re.search(r"^\s*rmse\s+([0-9.eE+-]+)", result.stdout, re.MULTILINE)
        return f"rmse {float(match.group(1)):.6f} m" if match else "rmse ?"
    summary = json.loads(result.stdout)
    if command.measure == "all":
        return "blocks " + ", ".join(summary)
    if command.measure == "me":
        return f"rmse {summary['normalized']['rmse']:.6f} (normalized)"
    return f"rmse {summary['translation']['rmse']:.6f} m"


def commands(python: str, evo_ape: str, evo_rpe: str) -> list[Command]:
    rpe_pairs = ["--delta", "1", "--delta_unit", "f", "--all_pairs"]
    interpolation = ["--sync_method", "interpolation"]
    # What any numpy program pays here before its first line: the floor under `ate` alone.
    numpy_import = "import os; os.environ['OPENBLAS_NUM_THREADS'] = '1'; import numpy"
    return [
        Command("python start (-c pass)", [python, "-c", "pass"], "floor", "python"),
        Command("python + import numpy", [python, "-c", numpy_import], "floor", "numpy"),
        Command(
            "ours ate --align trajectory",
            [python, "-m", "scoring", "ate", "--gt", "gt.csv", "--est", "estimate.csv"]
            + ["--align", "trajectory"],
            "ours",
            "ate",
        ),
        Command(
            "evo_ape -a (interpolation)",
            [evo_ape, "tum", "gt.tum", "estimate.tum", "-a", *interpolation],
            "evo",
            "ate",
        ),
        Command(
            "evo_ape -a (nearest_time)",
            [evo_ape, "tum", "gt.tum", "estimate.tum", "-a"],
            "evo",
            "ate-nearest",
        ),
        Command(
            "ours rpe --gt",
            [python, "-m", "scoring", "rpe", "--est", "estimate.csv", "--gt", "gt.csv"],
            "ours",
            "rpe",
        ),
        Command(
            "evo_rpe delta 1 f (interpolation)",
            [evo_rpe, "tum", "gt.tum", "estimate.tum", *rpe_pairs, *interpolation],
            "evo",
            "rpe",
        ),
        Command(
            "evo_rpe delta 1 f (nearest_time)",
            [evo_rpe, "tum", "gt.tum", "estimate.tum", *rpe_pairs],
            "evo",
            "rpe-nearest",
        ),
        Command(
            "ours me",
            [python, "-m", "scoring", "me", "--corners", "corners.txt"]
            + ["--features", "features.txt", "--associations", "associations.txt"],
            "ours",
            "me",
        ),
        Command(
            "ours all (ate, rpe, me, rec)",
            [python, "-m", "scoring", "all", "--gt", "gt.csv", "--est", "estimate.csv"]
            + ["--features", "features.txt", "--associations", "associations.txt"]
            + ["--mapping-gt", "corners.txt", "--rec", "rec.csv"],
            "ours",
            "all",
        ),
    ]


def generate(folder: Path, args: argparse.Namespace) -> Run:
    """Write the dataset with scoring.engine.synthetic, in a child process (see `run`)."""
    code = (
        "import sys; from scoring.engine.synthetic import generate_dataset; "
        "generate_dataset(sys.argv[1], duration_s=float(sys.argv[2]), gt_rate_hz=50.0, "
        "estimate_rate_hz=75.0, n_associations=int(sys.argv[3]), seed=int(sys.argv[4]))"
    )
    argv = [str(BIN / "python"), "-c", code, str(folder.resolve())]
    result = run([*argv, str(args.duration), str(args.associations), str(args.seed)], ROOT)
    if result.returncode != 0:
        sys.exit(f"generating the dataset failed:\n{result.stderr}")
    return result


def engine_parser() -> str:
    """The table parser the engine's processes use: "C" (readers/_plain.c, built at install)
    or "pure numpy" (not built, or RAWSEEDS_ENGINE_PURE=1), asked of the same python."""
    code = "from scoring.engine.readers.fast import PARSER; print(PARSER)"
    result = run([str(BIN / "python"), "-c", code], ROOT)
    return result.stdout.strip() or f"unknown ({result.stderr.strip()[-200:]})"


def compile_bytecode() -> Run:
    """Compile the engine's modules to bytecode first, as `pip install` does for a wheel.

    An editable checkout run with PYTHONDONTWRITEBYTECODE set (this machine's environment)
    would otherwise compile every module from source in every process: about 60 ms of each
    `python -m scoring`, which no installed engine pays. Reading bytecode stays on either way.
    """
    argv = [str(BIN / "python"), "-m", "compileall", "-q", "scoring/__init__.py"]
    argv += ["scoring/__main__.py", "scoring/engine"]
    result = run(argv, ROOT)
    if result.returncode != 0:
        sys.exit(f"compiling the engine failed:\n{result.stderr}")
    return result


def count_lines(path: Path) -> int:
    with path.open("rb") as file:
        return sum(chunk.count(b"\n") for chunk in iter(lambda: file.read(1 << 20), b""))


def print_goals(seconds: dict[str, float], cpu: dict[str, float], peaks: dict[str, float]):
    """The figures of issue 15's engine goal beside it: peak memory, ATE alone, `all`."""
    ours_peak = max(peaks["ours:ate"], peaks["ours:rpe"])
    evo_peak = max(peaks["evo:ate"], peaks["evo:rpe"])
    print(
        f"peak memory, ours {ours_peak:.0f} MiB vs evo {evo_peak:.0f} MiB "
        f"(goal: at most evo's) {'met' if ours_peak <= evo_peak else 'NOT met'}"
    )
    ate_alone = seconds["ours:ate"]
    print(
        f"ate alone, whole process: {ate_alone:.2f} s wall, {cpu['ours:ate']:.2f} s "
        f"cpu (goal: at most {ATE_ALONE_TARGET_S} s) "
        f"{'met' if ate_alone <= ATE_ALONE_TARGET_S else 'NOT met'}"
    )
    print(
        f"  of which the floor, in this run: python's start {seconds['floor:python']:.2f} s, "
        f"+ import numpy {seconds['floor:numpy'] - seconds['floor:python']:.2f} s; the engine's "
        f"own imports, reads and ATE {ate_alone - seconds['floor:numpy']:.2f} s"
    )
    parts = seconds["ours:ate"] + seconds["ours:rpe"] + seconds["ours:me"]
    print(
        f"all (ate, rpe, me, rec) in one process: {seconds['ours:all']:.2f} s wall, "
        f"{cpu['ours:all']:.2f} s cpu, peak {peaks['ours:all']:.0f} MiB "
        f"(ate + rpe + me as three processes: {parts:.2f} s)"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--duration", type=float, default=3600.0, help="dataset seconds")
    parser.add_argument("--associations", type=int, default=2000)
    parser.add_argument("--repeat", type=int, default=3, help="runs per command (median)")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--keep", metavar="DIR", help="write the dataset here and keep it")
    args = parser.parse_args()

    with tempfile.TemporaryDirectory(prefix="rawseeds-bench-") as scratch:
        folder = Path(args.keep) if args.keep else Path(scratch)
        generated = generate(folder, args)
        compile_bytecode()
        print(
            f"dataset: {count_lines(folder / 'gt.csv'):,} poseGT at 50 Hz, "
            f"{count_lines(folder / 'estimate.csv'):,} estimate poses at 75 Hz, "
            f"{count_lines(folder / 'associations.txt'):,} associations; "
            f"generated and written in {generated.seconds:.1f} s "
            f"(peak {generated.peak_mib:.0f} MiB) to {folder}"
        )
        print(
            f"python {sys.version.split()[0]}, {os.cpu_count()} cpus, load average "
            f"{os.getloadavg()[0]:.2f}; median of {args.repeat} runs each; the engine's "
            f"bytecode compiled first, as an installed wheel's is; tables parsed by the "
            f"{engine_parser()} parser"
        )
        print()
        print(f"{'command':<36} {'wall s':>8} {'cpu s':>7} {'peak MiB':>9}  reported")
        python = str(BIN / "python")
        seconds: dict[str, float] = {}
        cpu: dict[str, float] = {}
        peaks: dict[str, float] = {}
        for command in commands(python, str(BIN / "evo_ape"), str(BIN / "evo_rpe")):
            runs = [run(command.argv, folder) for _ in range(args.repeat)]
            key = f"{command.tool}:{command.measure}"
            seconds[key] = statistics.median(result.seconds for result in runs)
            cpu[key] = statistics.median(result.cpu_seconds for result in runs)
            peak = peaks[key] = max(result.peak_mib for result in runs)
            reported = reported_rmse(command, runs[0])
            print(
                f"{command.label:<36} {seconds[key]:>8.2f} {cpu[key]:>7.2f} {peak:>9.0f}  "
                f"{reported}"
            )

        ours = seconds["ours:ate"] + seconds["ours:rpe"]
        evo = seconds["evo:ate"] + seconds["evo:rpe"]
        evo_nearest = seconds["evo:ate-nearest"] + seconds["evo:rpe-nearest"]
        print()
        print(
            f"ATE+RPE speed-up, evo {evo:.2f} s / ours {ours:.2f} s = {evo / ours:.1f}x "
            f"(goal: at least {ATE_TARGET_RATIO:.0f}x)"
        )
        print(
            f"  against evo's default nearest_time sync: {evo_nearest:.2f} s / {ours:.2f} s = "
            f"{evo_nearest / ours:.1f}x"
        )
        cpu_ratio = (cpu["evo:ate"] + cpu["evo:rpe"]) / (cpu["ours:ate"] + cpu["ours:rpe"])
        print(f"  in cpu seconds (interpolation): {cpu_ratio:.1f}x")
        print_goals(seconds, cpu, peaks)
        print(
            f"ME, {args.associations:,} associations, whole process: {seconds['ours:me']:.2f} s "
            f"wall, {cpu['ours:me']:.2f} s cpu (goal: under {ME_TARGET_S} s)"
        )
        print(f"load average at the end: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
