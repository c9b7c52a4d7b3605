"""Small valid upload files that several test packages need (pure: no Django)."""

from __future__ import annotations

import gzip
import io
import tarfile


def tar_gz(name: str = "output/log.txt", data: bytes = b"full output of the algorithm\n") -> bytes:
    """A one-member tar.gz, the same bytes on every call (gzip's mtime fixed)."""
    buffer = io.BytesIO()
    with tarfile.open(fileobj=buffer, mode="w") as archive:
        info = tarfile.TarInfo(name)
        info.size = len(data)
        archive.addfile(info, io.BytesIO(data))
    return gzip.compress(buffer.getvalue(), mtime=0)
