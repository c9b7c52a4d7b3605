"""The catalog's sort keys copied onto the score table's rows (`TableEntry.bp_order_copy`,
`bp_key_copy`, `dataset_key_copy`, `location_name_copy`), kept by triggers, on PostgreSQL and
SQLite alike, so that no writer can leave a copy stale: a row inserted or moved to another
BP, dataset or location takes its catalog's keys (whatever the writer gave: a service, a
bulk_create, a fixture); a BP whose order or key changes, a dataset whose key changes, a
location whose name changes write their new value onto their rows and stamp them
(`updated_at`: a new table version, so cached pages show the new order and names at once).

`install` is idempotent. It is run by migration 0012; on SQLite the triggers are dropped before
every migrate and made again after it, with every row's copies (`scoring.apps`: SQLite's way
of altering a table cannot run with them)."""

from __future__ import annotations

from django.db.backends.base.base import BaseDatabaseWrapper

ENTRY = "scoring_tableentry"
# Each catalog table: the copies it fills, as (the row's copy, the catalog's column), and
# the row's foreign key to it.
CATALOG = {
    "catalog_benchmarkproblem": ("bp_id", (("bp_order_copy", '"order"'), ("bp_key_copy", '"key"'))),
    "catalog_dataset": ("dataset_id", (("dataset_key_copy", '"key"'),)),
    "catalog_location": ("location_id", (("location_name_copy", "name"),)),
}
COPIES = tuple(copy for _, pairs in CATALOG.values() for copy, _ in pairs)
KEYS = tuple(key for key, _ in CATALOG.values())


def _of_catalog(row: str) -> str:
    """`copy = (SELECT column FROM catalog WHERE id = row.key)` for every copy."""
    return ", ".join(
        f"{copy} = (SELECT {column} FROM {table} WHERE id = {row}.{key})"
        for table, (key, pairs) in CATALOG.items()
        for copy, column in pairs
    )


def _changed(columns: tuple[str, ...], distinct: str) -> str:
    return " OR ".join(f"NEW.{c} {distinct} OLD.{c}" for c in columns)


def _postgresql() -> list[str]:
    entry_changed = _changed((*KEYS, *COPIES), "IS DISTINCT FROM")
    statements = [
        """
CREATE OR REPLACE FUNCTION scoring_tableentry_sort_copies() RETURNS trigger
LANGUAGE plpgsql AS $$
BEGIN
    SELECT "order", "key" INTO NEW.bp_order_copy, NEW.bp_key_copy
        FROM catalog_benchmarkproblem WHERE id = NEW.bp_id;
    SELECT "key" INTO NEW.dataset_key_copy FROM catalog_dataset WHERE id = NEW.dataset_id;
    SELECT name INTO NEW.location_name_copy FROM catalog_location WHERE id = NEW.location_id;
    RETURN NEW;
END $$""",
        f"DROP TRIGGER IF EXISTS scoring_tableentry_sort_copies_insert ON {ENTRY}",
        f"CREATE TRIGGER scoring_tableentry_sort_copies_insert BEFORE INSERT ON {ENTRY} "
        "FOR EACH ROW EXECUTE FUNCTION scoring_tableentry_sort_copies()",
        f"DROP TRIGGER IF EXISTS scoring_tableentry_sort_copies_update ON {ENTRY}",
        # Only a row whose catalog rows or copies change: a re-scoring's write is untouched.
        f"CREATE TRIGGER scoring_tableentry_sort_copies_update BEFORE UPDATE ON {ENTRY} "
        f"FOR EACH ROW WHEN ({entry_changed}) EXECUTE FUNCTION scoring_tableentry_sort_copies()",
    ]
    for table, (key, pairs) in CATALOG.items():
        function = f"scoring_sort_copies_of_{table}"
        sets = ", ".join(f"{copy} = NEW.{column}" for copy, column in pairs)
        statements += [
            f"""
CREATE OR REPLACE FUNCTION {function}() RETURNS trigger LANGUAGE plpgsql AS $$
BEGIN
    UPDATE {ENTRY} SET {sets}, updated_at = clock_timestamp() WHERE {key} = NEW.id;
    RETURN NULL;
END $$""",
            f"DROP TRIGGER IF EXISTS {function} ON {table}",
            f"CREATE TRIGGER {function} AFTER UPDATE ON {table} FOR EACH ROW "
            f"WHEN ({_changed(tuple(column for _, column in pairs), 'IS DISTINCT FROM')}) "
            f"EXECUTE FUNCTION {function}()",
        ]
    return statements


def _sqlite() -> list[str]:
    # SQLite's triggers cannot set NEW: the row is updated after it is written (recursive
    # triggers are off, so that update fires no trigger of the row again).
    fill = f"UPDATE {ENTRY} SET {_of_catalog('NEW')} WHERE submission_id = NEW.submission_id;"
    statements = [
        "DROP TRIGGER IF EXISTS scoring_tableentry_sort_copies_insert",
        f"CREATE TRIGGER scoring_tableentry_sort_copies_insert AFTER INSERT ON {ENTRY} "
        f"BEGIN {fill} END",
        "DROP TRIGGER IF EXISTS scoring_tableentry_sort_copies_update",
        f"CREATE TRIGGER scoring_tableentry_sort_copies_update AFTER UPDATE ON {ENTRY} "
        f"WHEN {_changed((*KEYS, *COPIES), 'IS NOT')} BEGIN {fill} END",
    ]
    # Django's own format of a stored datetime (UTC), to the microsecond as it writes them.
    now = "strftime('%Y-%m-%d %H:%M:%f000', 'now')"
    for table, (key, pairs) in CATALOG.items():
        trigger = f"scoring_sort_copies_of_{table}"
        sets = ", ".join(f"{copy} = NEW.{column}" for copy, column in pairs)
        statements += [
            f"DROP TRIGGER IF EXISTS {trigger}",
            f"CREATE TRIGGER {trigger} AFTER UPDATE ON {table} "
            f"WHEN {_changed(tuple(column for _, column in pairs), 'IS NOT')} "
            f"BEGIN UPDATE {ENTRY} SET {sets}, updated_at = {now} WHERE {key} = NEW.id; END",
        ]
    return statements


def install(connection: BaseDatabaseWrapper) -> None:
    """Create (or replace) the triggers on `connection`'s database."""
    if connection.vendor == "postgresql":
        statements = _postgresql()
    elif connection.vendor == "sqlite":
        statements = _sqlite()
    else:
        raise NotImplementedError(f"no sort-copy triggers for {connection.vendor}")
    with connection.cursor() as cursor:
        for statement in statements:
            cursor.execute(statement)


def refresh(connection: BaseDatabaseWrapper) -> None:
    """Write every row's copies from the catalog (the rows there before the triggers)."""
    with connection.cursor() as cursor:
        cursor.execute(f"UPDATE {ENTRY} SET {_of_catalog(ENTRY)}")


def uninstall(connection: BaseDatabaseWrapper) -> None:
    """Drop the triggers (migration 0012 reversed)."""
    triggers = [
        ("scoring_tableentry_sort_copies_insert", ENTRY),
        ("scoring_tableentry_sort_copies_update", ENTRY),
        *((f"scoring_sort_copies_of_{table}", table) for table in CATALOG),
    ]
    with connection.cursor() as cursor:
        for trigger, table in triggers:
            on = f" ON {table}" if connection.vendor == "postgresql" else ""
            cursor.execute(f"DROP TRIGGER IF EXISTS {trigger}{on}")
        if connection.vendor == "postgresql":
            cursor.execute("DROP FUNCTION IF EXISTS scoring_tableentry_sort_copies()")
            for table in CATALOG:
                cursor.execute(f"DROP FUNCTION IF EXISTS scoring_sort_copies_of_{table}()")


def uninstall_before_migrate(using: str = "default", **kwargs: object) -> None:
    """pre_migrate of the scoring app: no triggers on SQLite while migrations run. SQLite alters
    a table by making a new one, copying the rows, dropping the old one and renaming the new:
    a trigger of another table naming it fails that rename, and the old table's triggers go
    with it."""
    from django.db import connections

    if connections[using].vendor == "sqlite":
        uninstall(connections[using])


def install_after_migrate(using: str = "default", **kwargs: object) -> None:
    """post_migrate of the scoring app: on SQLite, the triggers again and every row's copies
    (a migration may have written rows meanwhile); nothing before migration 0012 made them."""
    from django.db import connections

    connection = connections[using]
    if connection.vendor != "sqlite":
        return
    with connection.cursor() as cursor:
        columns = connection.introspection.get_table_description(cursor, ENTRY)
    if COPIES[0] in {column.name for column in columns}:
        refresh(connection)
        install(connection)
