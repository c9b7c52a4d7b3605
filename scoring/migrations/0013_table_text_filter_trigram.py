from django.db import migrations

# The table's text filter (`scoring.score_table.queries._filtered`: the title or the authors
# contain the text, case aside) is Django's icontains, `UPPER(column::text) LIKE UPPER(…)`:
# a trigram index of that very expression serves it (a bitmap of the few matching rows)
# instead of a scan of every row (63 ms of SQL at 100,000 rows). The rows matched are the
# same: the index only finds the candidates, each checked against the LIKE again.
# PostgreSQL only (pg_trgm, a trusted extension: the database's owner may create it); on
# SQLite (`make run`) the filter scans as before.
INDEXES = (
    ("table_title_trgm", "title"),
    ("table_authors_trgm", "authors"),
)


def indexes_create(apps, schema_editor):
    if schema_editor.connection.vendor != "postgresql":
        return
    schema_editor.execute("CREATE EXTENSION IF NOT EXISTS pg_trgm")
    for name, column in INDEXES:
        schema_editor.execute(
            f"CREATE INDEX IF NOT EXISTS {name} ON scoring_tableentry "
            f"USING gin ((UPPER({column}::text)) gin_trgm_ops)"
        )


def indexes_drop(apps, schema_editor):
    if schema_editor.connection.vendor != "postgresql":
        return
    for name, _ in INDEXES:
        schema_editor.execute(f"DROP INDEX IF EXISTS {name}")


class Migration(migrations.Migration):
    dependencies = [("scoring", "0012_tableentry_sort_copies")]

    operations = [migrations.RunPython(indexes_create, indexes_drop)]
