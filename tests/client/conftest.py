"""A submission folder of small valid files, named by the README's example manifest."""

from __future__ import annotations

import re
from collections.abc import Callable
from pathlib import Path

import pytest

from tests.uploads import tar_gz

ROOT = Path(__file__).resolve().parents[2]
SECTION = "## Submitting from scripts: the API client"


def readme_manifest() -> str:
    """The example manifest of the README's client section, verbatim."""
    text = (ROOT / "README.md").read_text()
    section = text[text.index(SECTION) :]
    return re.search(r"```toml\n(.*?)```", section, re.DOTALL)[1]


DOC = b"# A document\n\nEnough to replicate the BS.\n"
TRAJECTORY = b"".join(
    f"{1235560000.0 + 0.5 * i:.6f}, {0.1 * i:.6f}, {0.02 * i:.6f}, {0.001 * i:.6f}\n".encode()
    for i in range(40)
)
FEATURES = b"101 1.0 2.0\n102 3.5 2.0\n103 3.5 -1.0\n104 1.0 -1.0\n"
ASSOCIATIONS = b"1 101\n2 102\n3 103\n4 104\n"
REC = b"".join(f"{t}.000000 {0.01 * t**1.2:.6f}\n".encode() for t in range(1, 31))
RUN = b"".join(
    f"{1235640000.5 + 0.5 * i:.6f}, {0.1 * i:.6f}, 0.000000, 0.000000\n".encode() for i in range(20)
)


def example_files() -> dict[str, bytes]:
    """Every file the README's example manifest names, small and valid."""
    return {
        "algorithm.md": DOC,
        "code.tar.gz": tar_gz("src/slam.c", b"int main(void) { return 0; }\n"),
        "output.tar.gz": tar_gz(data=b"the full output\n"),
        "output-format.md": DOC,
        "features.txt": FEATURES,
        "associations.txt": ASSOCIATIONS,
        "features.md": DOC,
        "trajectory.csv": TRAJECTORY,
        "interpolation.md": DOC,
        "rt.md": DOC,
        "rec.csv": REC,
        "localization.md": DOC,
        "sle/26a-1.csv": RUN,
    }


Folder = Callable[..., Path]


@pytest.fixture
def folder(tmp_path) -> Folder:
    """make(manifest=README's, **{relative path: bytes or None to leave it out}) → a folder."""

    def make(manifest: str | None = None, **changes: bytes | None) -> Path:
        root = tmp_path / "bs"
        root.mkdir(exist_ok=True)
        files = example_files()
        for name, content in changes.items():
            name = name.replace("__", "/")  # sle__26a-1.csv → sle/26a-1.csv
            if content is None:
                files.pop(name, None)
            else:
                files[name] = content
        for name, content in files.items():
            path = root / name
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_bytes(content)
        (root / "manifest.toml").write_text(readme_manifest() if manifest is None else manifest)
        return root

    return make
