"""What the archive checks cost: time and peak memory of `check_archive` on hostile archives
and on the worst ones it accepts.

Each archive is built into a temporary folder (bombs as concatenated compressed streams, zips
as a bare member list: seconds to build, kB to MB on disk), then checked in a fresh process
that holds the file's bytes in memory as the portal does, and reports the check's wall time
and the peak of the memory it allocated (`tracemalloc`, in a second run).
`tests/engine/test_uploads.py` asserts the memory bound with the same measure; this script
prints the figures that `docs/reliability.md` quotes. Figures only: nothing here passes or
fails.

    python benchmarks/archives.py          # the issue's archives: 1-4 GiB bombs, 2 million members
"""

from __future__ import annotations

import bz2
import gzip
import io
import json
import lzma
import os
import subprocess
import sys
import tarfile
import tempfile
import zipfile
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
MB = 1024 * 1024
GIB = 1024 * MB

# Run in the child: load the bytes, time the check, then check again under tracemalloc for
# the peak of what the check allocated (the bytes it was given not included). tracemalloc
# sees the decompressors' buffers too: zlib, bz2 and lzma allocate through Python.
_CHILD = """
import json, sys, time, tracemalloc
from pathlib import Path
from scoring.engine import uploads
path = Path(sys.argv[1])
data = path.read_bytes()
limit = int(sys.argv[2])

def check():
    try:
        uploads.check_archive(data, path.name, max_unpacked=limit)
    except uploads.UploadRefused as error:
        return str(error)

start = time.perf_counter()
reason = check()
seconds = time.perf_counter() - start
tracemalloc.start()
check()
peak = tracemalloc.get_traced_memory()[1]
print(json.dumps({"reason": reason, "seconds": seconds, "peak_bytes": peak}))
"""


@dataclass(frozen=True)
class Measure:
    reason: str | None  # the refusal, `file:line: reason`; None when accepted
    seconds: float  # wall time of the check
    peak_mb: float  # the most the check held allocated at once, MiB


def measure(path: Path, *, max_unpacked: int = 4 * GIB) -> Measure:
    """`check_archive` on the file at `path`, in a process of its own."""
    result = subprocess.run(
        [sys.executable, "-c", _CHILD, str(path), str(max_unpacked)],
        capture_output=True,
        text=True,
        check=True,
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    figures = json.loads(result.stdout)
    return Measure(figures["reason"], figures["seconds"], figures["peak_bytes"] / MB)


def tar_under_the_ratio(compress, unpacked: int) -> bytes:
    """A tar of one member of `unpacked` bytes compressed 160:1 (16 random bytes
    in every 4 kB of zeros), as concatenated streams: the most a check accepts per byte."""
    import numpy as np

    chunk = 8 * MB
    block = np.zeros((chunk // 4096, 4096), dtype=np.uint8)
    block[:, :16] = np.random.default_rng(0).integers(0, 256, (len(block), 16))
    body = block.tobytes() + bytes(chunk - block.size)
    info = tarfile.TarInfo("output/poses.bin")
    info.size = unpacked
    first = compress(info.tobuf(tarfile.GNU_FORMAT) + body)
    return first + compress(body) * (unpacked // chunk - 1) + compress(bytes(1024))


def zip_at_the_member_limit(members: int = 20_000) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", compression=zipfile.ZIP_DEFLATED) as archive:
        for i in range(members):
            archive.writestr(f"output/{i:05d}.txt", f"{i} 0.1 0.2 0.3\n")
    return buffer.getvalue()


def cases() -> dict[str, bytes]:
    from tests.corpus import generate

    def gz(data: bytes) -> bytes:
        return gzip.compress(data, mtime=0, compresslevel=6)

    return {
        "bomb.tar.bz2 (1 GiB of zeros)": generate.tar_bomb(bz2.compress, GIB),
        "bomb.tar.gz (4 GiB of zeros)": generate.tar_bomb(gz, 4 * GIB),
        "bomb.tar.xz (1 GiB of zeros)": generate.tar_bomb(lzma.compress, GIB),
        "zip64, 2,000,000 members": generate.zip64_with_members(2_000_000),
        "zip, 2,000,000 members, count wrapped": generate.zip_with_wrapped_count(2_000_000),
        "zip, 17 MiB member list": generate.zip_central_directory_too_big(),
        "accepted: zip, 20,000 members": zip_at_the_member_limit(),
        "accepted: tar.gz, 4 GiB at 160:1": tar_under_the_ratio(gz, 4 * GIB - 16 * MB),
    }


def main() -> None:
    print(f"{'archive':42} {'size':>10} {'time':>8} {'peak':>9}  answer")
    with tempfile.TemporaryDirectory() as folder:
        for label, data in cases().items():
            path = Path(folder) / "archive"
            path.write_bytes(data)
            result = measure(path)
            answer = "accepted" if result.reason is None else result.reason.split(": ", 1)[1]
            print(
                f"{label:42} {len(data) / MB:8.2f}MB {result.seconds:7.2f}s "
                f"{result.peak_mb:6.1f}MiB  {answer}"
            )


if __name__ == "__main__":
    sys.path.insert(0, str(ROOT))
    main()
