"""One read done in a forked child while the parent does another: two large files parse on two
cores (a poseGT and an estimate of an hour: each a tenth of a second, and a process that
reads them one after the other waits for both).

The child hands its result back through anonymous shared memory (a pipe would hold the child
until the parent, busy with its own file, drains it): the pickle, and the arrays' bytes beside
it (pickle's out-of-band buffers), which the parent's arrays then view without a copy.
Anything the child cannot hand back (an error, a result larger than the room made for it)
makes the parent do the read itself, so that it raises what the read raises, where a serial
read would: the errors stay the serial ones. Without fork (not POSIX), with other threads
running (a fork copies only the calling thread), or for files too small to gain, the read is
left to the caller.
"""

from __future__ import annotations

import mmap
import os
import pickle
import threading
from collections.abc import Callable
from typing import TypeVar

T = TypeVar("T")

# Below this many bytes of file a fork (a millisecond or two, and the hand-back) gains little.
MIN_FILE_BYTES = 4 * 1024 * 1024
# The room for a pickled result, per byte of the file read: a trajectory row of 8 bytes of
# text (`0 0 0 0\n`) becomes five float64 or int64 (t, x, y, theta and its file line).
_ROOM_PER_FILE_BYTE = 5
_ROOM_EXTRA = 1024 * 1024


def start(read: Callable[[], T], path: str) -> Callable[[], T | None]:
    """Start `read()` in a forked child when `path` is a large enough file; return the
    function that waits for the child and gives the result, or None for the caller to read
    itself (no child, or a child that could not hand a result back)."""
    room = _room(path)
    if room is None:
        return _nothing
    try:
        shared = mmap.mmap(-1, room)  # MAP_SHARED | MAP_ANONYMOUS: the child's writes are seen
    except (OSError, OverflowError, ValueError):
        return _nothing  # no room this large (a huge file): the caller reads
    try:
        pid = os.fork()
    except OSError:
        shared.close()
        return _nothing
    if pid == 0:  # the child: never returns
        _child(read, shared)
    return lambda: _result(pid, shared)


def _room(path: str) -> int | None:
    if not hasattr(os, "fork") or not _single_threaded() or not _idle_core():
        return None
    try:
        size = os.stat(path).st_size
    except (OSError, TypeError, ValueError):
        return None  # the serial read says what is wrong with the path
    if size < MIN_FILE_BYTES:
        return None
    return size * _ROOM_PER_FILE_BYTE + _ROOM_EXTRA


def _single_threaded() -> bool:
    """A fork copies only the calling thread: with others running, a lock one of them held
    would stay held in the child."""
    return threading.active_count() == 1


def _idle_core() -> bool:
    """Whether a core is free for the child: with less than one and a half cores idle (the
    load average of the last minute) the two processes only take turns, and the fork's cost
    is all that is left (measured at a load of 1.0-1.5 on two cores: 0.72 s against 0.70 s
    of wall time, 60 ms of CPU more)."""
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        cores = os.cpu_count() or 1
    try:
        load = os.getloadavg()[0]
    except OSError:
        load = 0.0
    return cores >= 2 and load <= cores - 1.5


def _nothing() -> None:
    return None


def _child(read: Callable[[], object], shared: mmap.mmap) -> None:
    status = 1
    try:
        arrays: list[pickle.PickleBuffer] = []
        payload = pickle.dumps(read(), protocol=5, buffer_callback=arrays.append)
        parts = [memoryview(payload), *(array.raw() for array in arrays)]
        offsets = _offsets(len(parts), [len(part) for part in parts])
        if offsets[-1] <= len(shared):
            for offset, part in zip(offsets, parts, strict=False):
                shared[offset : offset + len(part)] = part
            header = [len(parts), *(len(part) for part in parts)]
            shared[: _WORD * len(header)] = b"".join(_word(n) for n in header)
            status = 0
    except BaseException:  # the parent reads again, and raises it there
        pass
    finally:
        # No flush of stdio the parent also holds, no atexit handlers, no cleanup of the
        # parent's objects: the child only hands back its result.
        os._exit(status)


def _result(pid: int, shared: mmap.mmap) -> object | None:
    _, status = os.waitpid(pid, 0)
    if status != 0:
        shared.close()
        return None
    count = _number(shared, 0)
    sizes = [_number(shared, _WORD * (1 + k)) for k in range(count)]
    offsets = _offsets(count, sizes)
    # The arrays stay in the shared memory (no copy): read-only views, as the engine's arrays
    # are; the mapping lives as long as they do.
    view = memoryview(shared).toreadonly()
    payload, *arrays = (view[o : o + n] for o, n in zip(offsets, sizes, strict=False))
    return pickle.loads(payload, buffers=arrays)


# The hand-back's layout: the count of parts and each part's length (8-byte words), then the
# pickle and the arrays' bytes, each part at a multiple of _ALIGN (numpy's fast loops want
# aligned data).
_WORD = 8
_ALIGN = 64


def _offsets(count: int, sizes: list[int]) -> list[int]:
    """Each part's offset, then the end of the last."""
    offset = _aligned(_WORD * (1 + count))
    offsets = []
    for size in sizes:
        offsets.append(offset)
        offset = _aligned(offset + size)
    return [*offsets, offset]


def _aligned(offset: int) -> int:
    return -(-offset // _ALIGN) * _ALIGN


def _word(number: int) -> bytes:
    return number.to_bytes(_WORD, "little")


def _number(shared: mmap.mmap, offset: int) -> int:
    return int.from_bytes(shared[offset : offset + _WORD], "little")
