"""A file's sha256 taken while a check reads it: a stored upload is read twice (checked and
hashed, then copied into storage), not three times."""

from __future__ import annotations

import hashlib
import io
from typing import BinaryIO


class HashingReader:
    """A seekable binary stream that hashes the bytes read from it, in order from its start.

    `sha256()` is the digest when the reader read every byte (going back and reading again
    is fine: bytes already hashed are skipped); None when it skipped some, as a zip's check
    does (it reads the central directory at the end): then hash the file apart.
    """

    def __init__(self, stream: BinaryIO) -> None:
        self._stream = stream
        self._digest = hashlib.sha256()
        self._hashed = 0  # bytes [0, _hashed) of the stream are in the digest

    def read(self, size: int | None = -1) -> bytes:
        start = self._stream.tell()
        chunk = self._stream.read(-1 if size is None else size)
        end = start + len(chunk)
        if start <= self._hashed < end:
            self._digest.update(memoryview(chunk)[self._hashed - start :])
            self._hashed = end
        return chunk

    def seek(self, offset: int, whence: int = io.SEEK_SET) -> int:
        return self._stream.seek(offset, whence)

    def tell(self) -> int:
        return self._stream.tell()

    def seekable(self) -> bool:
        return True

    def readable(self) -> bool:
        return True

    def sha256(self) -> str | None:
        position = self._stream.tell()
        size = self._stream.seek(0, io.SEEK_END)
        self._stream.seek(position)
        return self._digest.hexdigest() if self._hashed == size else None
