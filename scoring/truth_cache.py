"""What a worker keeps of the ground truth between BSs: the parsed versions, and, inside
`shared_truth()`, each dataset's current versions.

Re-scoring after an amendment scores hundreds of BSs against the same few versions; reading
and parsing them again for each BS cost more than the measures. Versions are immutable, so a
parsed version is named by (pk, sha256) and kept in a least-recently-used cache bounded in
bytes (`PARSED_BYTES`; docs/reliability.md). Which version is *current* can change, so the
per-dataset answer is kept only while no version was added (`shared_truth()` asks once: one
query), and only where the caller asks for it (re-scoring batches); a first scoring reads the
current versions afresh.
"""

from __future__ import annotations

import threading
from collections import OrderedDict
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from contextvars import ContextVar
from dataclasses import fields, is_dataclass
from typing import TypeVar

import numpy as np
from django.db.models import Count, Max

from catalog.models import Dataset
from groundtruth.models import GroundTruthVersion
from groundtruth.selectors import version_parse

T = TypeVar("T")

# Measured (`size_of`): Bicocca 25b's GROUNDTRUTH poseGT (5,829 poses) parses to 0.28 MB, its
# GT-extended 0.21 MB, its relations 0.38 MB: 48 bytes a pose, so a one-hour poseGT at 50 Hz
# is about 8.6 MB. 256 MiB holds some thirty of those, more than one amendment touches.
PARSED_BYTES = 256 * 2**20
# Datasets whose current versions a worker keeps (RAWSEEDS has 11).
DATASETS = 64

_lock = threading.Lock()
_parsed: OrderedDict[tuple[int, str], tuple[object, int]] = OrderedDict()
_parsed_bytes = 0
_truths: OrderedDict[tuple[object, ...], object] = OrderedDict()
_stamp: ContextVar[tuple[int, int] | None] = ContextVar("ground_truth_stamp", default=None)


def size_of(parsed: object) -> int:
    """Bytes held by a parsed version's arrays (its other fields are a few names)."""
    values = [getattr(parsed, f.name) for f in fields(parsed)] if is_dataclass(parsed) else []
    return sum(v.nbytes for v in values if isinstance(v, np.ndarray)) + 1024


def _frozen(parsed: object) -> object:
    """Shared by every BS the worker scores: no measure may change it in place."""
    if is_dataclass(parsed):
        for f in fields(parsed):
            value = getattr(parsed, f.name)
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
    return parsed


def parsed_version(version: GroundTruthVersion) -> object:
    """The engine's reading of `version`, parsed once per worker while it fits the bound."""
    global _parsed_bytes
    key = (version.pk, version.sha256)
    with _lock:
        if key in _parsed:
            _parsed.move_to_end(key)
            return _parsed[key][0]
    parsed = _frozen(version_parse(version))
    size = size_of(parsed)
    with _lock:
        if key not in _parsed and size <= PARSED_BYTES:
            _parsed[key] = (parsed, size)
            _parsed_bytes += size
            while _parsed_bytes > PARSED_BYTES:
                _, (_, dropped) = _parsed.popitem(last=False)
                _parsed_bytes -= dropped
    return parsed


def parsed_bytes() -> int:
    """Bytes the parsed-version cache holds now."""
    return _parsed_bytes


def clear() -> None:
    global _parsed_bytes
    with _lock:
        _parsed.clear()
        _truths.clear()
        _versions.clear()
        _parsed_bytes = 0


@contextmanager
def shared_truth() -> Iterator[None]:
    """Within it, `dataset_truth` answers each dataset's kept current versions, as long as no
    GT version was stored since they were read (one query here to know)."""
    found = GroundTruthVersion.objects.aggregate(last=Max("pk"), count=Count("pk"))
    token = _stamp.set((found["last"] or 0, found["count"]))
    try:
        yield
    finally:
        _stamp.reset(token)


def dataset_truth(dataset: Dataset, build: Callable[[Dataset], T]) -> T:
    """`build(dataset)`, or the one kept for the dataset inside `shared_truth()`. The key holds
    what the answer depends on besides the versions: the dataset's poseGT sources."""
    stamp = _stamp.get()
    if stamp is None:
        return build(dataset)
    key = (stamp, dataset.pk, dataset.location_id, tuple(dataset.pose_sources))
    with _lock:
        if key in _truths:
            _truths.move_to_end(key)
            return _truths[key]
    truth = build(dataset)
    with _lock:
        _truths[key] = truth
        while len(_truths) > DATASETS:
            _truths.popitem(last=False)
    return truth


VERSIONS = 4096  # GT versions (a row each, with its series) a worker keeps by id
_versions: OrderedDict[int, GroundTruthVersion] = OrderedDict()


def versions_by_pk(pks: set[int]) -> dict[int, GroundTruthVersion]:
    """The versions `pks` with their series, location and dataset (to name them): those the
    worker has not seen yet in one query. Immutable rows, so kept by id."""
    with _lock:
        found = {pk: _versions[pk] for pk in pks if pk in _versions}
    missing = pks - found.keys()
    if missing:
        fetched = GroundTruthVersion.objects.filter(pk__in=missing).select_related(
            "series__location", "series__dataset"
        )
        with _lock:
            for version in fetched:
                found[version.pk] = _versions[version.pk] = version
            while len(_versions) > VERSIONS:
                _versions.popitem(last=False)
    return found
