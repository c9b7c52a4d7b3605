"""The three distributions, built as `make dist` builds them (packages/build.py), and the
engine's and the client's wheels each installed into a fresh venv that has no Django: the
researcher's path.

The fresh venvs have no pip of their own (`venv --without-pip`): this venv's pip installs
into them (`pip --python`), from nothing but the wheels just built and a wheelhouse of
numpy, scipy, pyproj and requests at the versions installed here (`pip download`ed once, then
kept in pytest's cache folder), with `--no-index`: what resolves there is what the wheels'
metadata asks for, no more.
"""

from __future__ import annotations

import fcntl
import importlib.metadata
import importlib.util
import json
import os
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest
from packaging.requirements import Requirement

from scoring.engine import ENGINE_VERSION, ate, readers

ROOT = Path(__file__).resolve().parents[2]
# The RAWSEEDS toolkit's ATE mean of GraphSLAM against GT-extended (as tests/bicocca.py, which
# imports Django: these tests run without it, `pytest tests/packaging -p no:django`).
BICOCCA = "Bicocca_2009-02-25b"
ATE_EXTENDED_M = 0.3858
# What the engine and the client need from an index; their own dependencies come with them.
THIRD_PARTY = ("numpy", "scipy", "pyproj", "requests")


def _build_module():
    spec = importlib.util.spec_from_file_location("dist_build", ROOT / "packages" / "build.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


def _run(command: list[str], *, cwd: Path, check: bool = True) -> subprocess.CompletedProcess:
    # Nothing of this venv or the repository leaks in: no PYTHONPATH, cwd outside the repo.
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    env.pop("DJANGO_SETTINGS_MODULE", None)
    result = subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True)
    if check and result.returncode != 0:
        pytest.fail(f"{' '.join(command)} exited {result.returncode}:\n{result.stderr[-3000:]}")
    return result


@pytest.fixture(scope="module")
def wheels(tmp_path_factory) -> dict[str, Path]:
    out = tmp_path_factory.mktemp("dist")
    command = [sys.executable, str(ROOT / "packages" / "build.py"), "--out", str(out)]
    printed = _run(command, cwd=ROOT).stdout.split()
    built = {Path(line).name.split("-")[0]: Path(line) for line in printed}
    assert set(built) == {"rawseeds_scoring", "rawseeds_client", "rawseeds_portal"}
    return built


@pytest.fixture(scope="module")
def wheelhouse(request, tmp_path_factory) -> Path:
    cache = request.config.cache  # None under `-p no:cacheprovider`: then downloaded each run
    folder = Path(cache.mkdir("wheelhouse")) if cache else tmp_path_factory.mktemp("wheelhouse")
    pins = [f"{name}=={importlib.metadata.version(name)}" for name in THIRD_PARTY]
    stamp = folder / "pins.txt"
    # The folder is the checkout's, shared by every pytest process of it (xdist's workers, a
    # second run): one downloads while the others wait, then finds the stamp written.
    with (folder.parent / "wheelhouse.lock").open("w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if not stamp.exists() or stamp.read_text() != "\n".join(pins):
            command = [sys.executable, "-m", "pip", "download", "--quiet", "--only-binary=:all:"]
            _run([*command, "--dest", str(folder), *pins], cwd=folder)
            stamp.write_text("\n".join(pins))
    return folder


def _fresh_venv(path: Path, wheelhouse: Path, dist_folder: Path, requirement: str) -> Path:
    _run([sys.executable, "-m", "venv", "--without-pip", str(path)], cwd=path.parent)
    python = path / "bin" / "python"
    command = [sys.executable, "-m", "pip", "--python", str(python), "install", "--quiet"]
    # No byte-compiling: scipy's thousands of modules would double the install's time.
    command.append("--no-compile")
    command += ["--no-index", "--find-links", str(wheelhouse), "--find-links", str(dist_folder)]
    _run([*command, requirement], cwd=path.parent)
    return path / "bin"


def _has_no_django(bin_folder: Path, cwd: Path) -> None:
    result = _run([str(bin_folder / "python"), "-c", "import django"], cwd=cwd, check=False)
    assert result.returncode == 1
    assert "No module named 'django'" in result.stderr
    listing = "import importlib.metadata as m; print([d.name.lower() for d in m.distributions()])"
    names = _run([str(bin_folder / "python"), "-c", listing], cwd=cwd).stdout
    assert "django" not in names


@pytest.mark.slow
def test_the_engine_wheel_scores_graphslam_in_a_venv_without_django(
    wheels, wheelhouse, rawseeds, tmp_path
):
    bin_folder = _fresh_venv(
        tmp_path / "engine", wheelhouse, wheels["rawseeds_scoring"].parent, "rawseeds-scoring"
    )
    _has_no_django(bin_folder, tmp_path)
    gt = rawseeds / BICOCCA / f"{BICOCCA}-GT-extended.csv"
    est = rawseeds / BICOCCA / "GraphSLAM Laser.csv"
    printed = _run(
        [str(bin_folder / "rawseeds-score"), "ate", "--gt", str(gt), "--est", str(est)],
        cwd=tmp_path,
    ).stdout
    result = json.loads(printed)
    assert round(result["translation"]["mean"], 4) == ATE_EXTENDED_M
    # The wheel's engine is this repository's: the very numbers of the engine in process.
    here = ate(readers.read_estimate(est), readers.read_ground_truth(gt)).summary()
    assert result["translation"] == here["translation"]
    assert result["rt"] == here["rt"]
    version = _run([str(bin_folder / "rawseeds-score"), "--version"], cwd=tmp_path).stdout
    assert version.strip() == f"scoring engine {ENGINE_VERSION}"
    where = _run(
        [str(bin_folder / "python"), "-c", "import scoring.engine as e; print(e.__file__)"],
        cwd=tmp_path,
    ).stdout
    assert str(tmp_path / "engine") in where
    # The wheel's C parser imports and is the one fast_values takes.
    parser = "from scoring.engine.readers import fast; print(fast.PARSER, fast._plain.__file__)"
    printed = _run([str(bin_folder / "python"), "-c", parser], cwd=tmp_path).stdout.split()
    assert printed[0] == "C" and str(tmp_path / "engine") in printed[1]


@pytest.mark.slow
def test_the_client_wheel_runs_and_validates_in_a_venv_without_django(wheels, wheelhouse, tmp_path):
    bin_folder = _fresh_venv(
        tmp_path / "client", wheelhouse, wheels["rawseeds_client"].parent, "rawseeds-client"
    )
    _has_no_django(bin_folder, tmp_path)
    help_text = _run([str(bin_folder / "rawseeds-portal"), "--help"], cwd=tmp_path).stdout
    for command in ("login", "validate", "submit", "table"):
        assert command in help_text
    # validate reads every file with the engine's readers and the portal's upload checks.
    folder = ROOT / "examples" / "demo-submission"
    validated = _run([str(bin_folder / "rawseeds-portal"), "validate", str(folder)], cwd=tmp_path)
    assert validated.returncode == 0
    assert (bin_folder / "rawseeds-score").exists()  # the engine came with it


def _wheel_files(wheel: Path) -> set[str]:
    with zipfile.ZipFile(wheel) as archive:
        return {name for name in archive.namelist() if ".dist-info/" not in name}


def _requires(wheel: Path) -> list[Requirement]:
    with zipfile.ZipFile(wheel) as archive:
        metadata = next(n for n in archive.namelist() if n.endswith(".dist-info/METADATA"))
        text = archive.read(metadata).decode()
    return [
        Requirement(line.split(":", 1)[1])
        for line in text.splitlines()
        if line.startswith("Requires-Dist:")
    ]


def test_each_wheel_ships_its_own_files_and_names_its_dependencies(wheels):
    engine = _wheel_files(wheels["rawseeds_scoring"])
    assert {"scoring/__init__.py", "scoring/__main__.py", "scoring/engine/ate.py"} <= engine
    assert "scoring/engine/CHANGELOG.md" in engine  # what each engine version changed
    assert all(
        n in ("scoring/__init__.py", "scoring/__main__.py") or n.startswith("scoring/engine/")
        for n in engine
    )
    engine_requires = _requires(wheels["rawseeds_scoring"])
    assert {r.name for r in engine_requires if r.marker is None} == {"numpy", "scipy", "pyproj"}
    # plotly only with the `plot` extra (`rawseeds-score … --plot`)
    extras = [r for r in engine_requires if r.marker is not None]
    assert {r.name for r in extras} == {"plotly"}
    assert all(r.marker.evaluate({"extra": "plot"}) for r in extras)
    assert wheels["rawseeds_scoring"].name.startswith(f"rawseeds_scoring-{ENGINE_VERSION}-")
    # The C table parser, compiled for this platform and python (a build without a compiler
    # would give a pure-python wheel; this machine has one), and not the source tree's own.
    compiled = [n for n in engine if n.startswith("scoring/engine/readers/_plain.cpython-")]
    assert len(compiled) == 1 and compiled[0].endswith(".so"), compiled
    assert "-py3-none-any.whl" not in wheels["rawseeds_scoring"].name

    client = _wheel_files(wheels["rawseeds_client"])
    assert "rawseeds_client/cli.py" in client and all(
        n.startswith("rawseeds_client/") for n in client
    )
    client_requires = {r.name: str(r.specifier) for r in _requires(wheels["rawseeds_client"])}
    assert client_requires.keys() == {"requests", "rawseeds-scoring"}
    assert client_requires["rawseeds-scoring"] == f"=={ENGINE_VERSION}"

    portal = _wheel_files(wheels["rawseeds_portal"])
    assert {"scoring/models.py", "portal/settings/base.py", "submissions/models.py"} <= portal
    assert not portal & (engine | client)  # nothing installed twice
    portal_requires = {r.name for r in _requires(wheels["rawseeds_portal"])}
    assert {"rawseeds-scoring", "rawseeds-client", "django"} <= portal_requires


def _project(path: Path) -> dict:
    return tomllib.loads(path.read_text())["project"]


def test_the_development_install_has_the_three_distributions_dependencies_and_commands():
    root = _project(ROOT / "pyproject.toml")
    parts = [
        _project(ROOT / "packages" / d / "pyproject.toml") for d in ("engine", "client", "portal")
    ]
    own = {"rawseeds-scoring", "rawseeds-client"}
    theirs = {
        str(Requirement(r))
        for p in parts
        for r in p["dependencies"]
        if Requirement(r).name not in own
    }
    assert {str(Requirement(r)) for r in root["dependencies"]} == theirs
    scripts = {k: v for p in parts for k, v in p.get("scripts", {}).items()}
    assert root["scripts"] == scripts
    assert {p["requires-python"] for p in [root, *parts]} == {">=3.11"}
    assert {p["version"] for p in [root, *parts[1:]]} == {root["version"]}


def test_the_build_script_refuses_an_unknown_distribution(capsys):
    with pytest.raises(SystemExit) as raised:
        _build_module().main(["--out", "/nonexistent", "engine", "docs"])
    assert raised.value.code == 2
    assert "unknown distribution docs" in capsys.readouterr().err


def test_the_engine_stage_has_the_parser_source_and_no_built_module(tmp_path):
    # The source tree's in-place build (pip install -e) is this python's only: the stage
    # builds its own from the .c.
    build = _build_module()
    staged = build.stage(build.ENGINE, tmp_path / "engine")
    readers_folder = staged / "scoring" / "engine" / "readers"
    assert (readers_folder / "_plain.c").is_file()
    assert not list(staged.rglob("*.so")) and not list(staged.rglob("*.pyd"))
