"""The shared cache of what anonymous visitors get: the table's HTML and its exports."""

from __future__ import annotations

import hashlib

from scoring.score_table.params import TableParams
from scoring.table import table_version

# The table of a view is kept this long in the cache at most; a change of any row makes a
# new key at once (scoring.table.table_version): the limit only bounds what a catalog edit
# (a dataset's name) leaves stale.
TABLE_CACHE_S = 300


def public_cache_key(what: str, params: TableParams, *, version: str | None = None) -> str:
    """The cache key of the anonymous `what` (the table's HTML, an export) of a view: a new
    one as soon as any row changes (scoring.table.table_version)."""
    version = version or table_version()
    view = hashlib.sha256(f"{version}|{params.query()}".encode()).hexdigest()
    return f"score-table:public:{what}:{view}"
