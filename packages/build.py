"""`make dist`: the three wheels of the repository, built from its own files into dist/.

One repository, three distributions (packages/<dist>/pyproject.toml):
- `rawseeds-scoring` (engine/): scoring/__init__.py, scoring/__main__.py and scoring/engine/;
  numpy, scipy, pyproj; the `rawseeds-score` command.
- `rawseeds-client` (client/): rawseeds_client/; requests and the engine; `rawseeds-portal`.
- `rawseeds-portal` (portal/): the Django apps, depending on both and shipping neither.

Each is staged in a temporary folder (its pyproject.toml with the engine and client pinned, its
README, copies of its files: nothing moves in the repository) and built there by
`pip wheel --no-build-isolation`, with the setuptools of the running environment (the test
extras'), so a build needs no network. The development install stays the repository's own
pyproject.toml (`pip install -e .`: all three in one, editable).

    python packages/build.py [--out dist] [engine client portal]
"""

from __future__ import annotations

import argparse
import ast
import shutil
import subprocess
import sys
import tempfile
import tomllib
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ROOT / "packages"
# What a stage never copies: byte code and what a build or an editable install leaves (the
# C extension built in place among them: the stage builds its own from the .c source).
_IGNORED = shutil.ignore_patterns("__pycache__", "*.pyc", "*.egg-info", "build", "*.so", "*.pyd")


@dataclass(frozen=True)
class Dist:
    """One distribution: its folder under packages/, its name, its README (from ROOT), what
    it ships from ROOT (folders whole, or single files) and what of those it leaves to
    another distribution."""

    folder: str
    name: str
    readme: str
    paths: tuple[str, ...]
    left_out: tuple[str, ...] = ()


ENGINE = Dist(
    "engine",
    "rawseeds-scoring",
    "docs/engine.md",
    ("scoring/__init__.py", "scoring/__main__.py", "scoring/engine"),
)
CLIENT = Dist("client", "rawseeds-client", "packages/client/README.md", ("rawseeds_client",))
PORTAL = Dist(
    "portal",
    "rawseeds-portal",
    "README.md",
    ("portal", "catalog", "groundtruth", "submissions", "scoring"),
    left_out=("scoring/__init__.py", "scoring/__main__.py", "scoring/engine"),
)
DISTS = {dist.folder: dist for dist in (ENGINE, CLIENT, PORTAL)}


def engine_version(root: Path = ROOT) -> str:
    """ENGINE_VERSION, read without importing the engine."""
    tree = ast.parse((root / "scoring" / "engine" / "__init__.py").read_text())
    return next(
        node.value.value
        for node in tree.body
        if isinstance(node, ast.Assign)
        and any(getattr(target, "id", None) == "ENGINE_VERSION" for target in node.targets)
        and isinstance(node.value, ast.Constant)
    )


def pinned(text: str, root: Path = ROOT) -> str:
    """A pyproject.toml's text with the engine and the client pinned to this repository's
    versions: the portal runs the engine its scores record, the client the one it validates
    with."""
    version = tomllib.loads((root / "pyproject.toml").read_text())["project"]["version"]
    for name, pin in (("rawseeds-scoring", engine_version(root)), ("rawseeds-client", version)):
        text = text.replace(f'"{name}",', f'"{name}=={pin}",')
    return text


def stage(dist: Dist, into: Path, root: Path = ROOT) -> Path:
    """Copy `dist`'s pyproject.toml (its dependencies pinned), README and files into `into`."""
    text = (root / "packages" / dist.folder / "pyproject.toml").read_text()
    into.mkdir(parents=True, exist_ok=True)
    (into / "pyproject.toml").write_text(pinned(text, root))
    shutil.copy2(root / dist.readme, into / "README.md")
    for path in dist.paths:
        source = root / path
        if source.is_dir():
            shutil.copytree(source, into / path, ignore=_IGNORED)
        else:
            (into / path).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(source, into / path)
    for path in dist.left_out:
        target = into / path
        if target.is_dir():
            shutil.rmtree(target)
        else:
            target.unlink(missing_ok=True)
    return into


def build(dist: Dist, out: Path, root: Path = ROOT) -> Path:
    """Build `dist`'s wheel into `out` from a stage of the repository; the wheel's path."""
    out.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory(prefix=f"stage-{dist.folder}-") as folder:
        staged = stage(dist, Path(folder) / dist.folder, root)
        command = [sys.executable, "-m", "pip", "wheel", "--quiet", "--no-deps"]
        command += ["--no-build-isolation", "--wheel-dir", str(out), str(staged)]
        subprocess.run(command, check=True)
    prefix = dist.name.replace("-", "_") + "-"
    wheels = sorted(out.glob(f"{prefix}*.whl"), key=lambda path: path.stat().st_mtime)
    return wheels[-1]


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "dist", help="where the wheels go")
    parser.add_argument("dists", nargs="*", metavar="DIST", help="engine, client, portal (all)")
    args = parser.parse_args(argv)
    unknown = sorted(set(args.dists) - set(DISTS))
    if unknown:
        parser.error(f"unknown distribution {', '.join(unknown)}: choose among {', '.join(DISTS)}")
    for folder in args.dists or DISTS:
        print(build(DISTS[folder], args.out.resolve()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
