from django.db import migrations

# The public table's page sorted by a text, list or flag column, each way, missing (empty)
# values last, ties by id: an index walk of a page instead of a sort of every row (at
# 100,000 rows those sorts took 0.5–0.7 s of SQL). The expressions are the columns' orderings
# (`scoring.score_table.columns`: NULLIF(…, '') for a text whose blank sorts last, the GT
# versions' list as text); PostgreSQL uses an index only for the very same expression.
# PostgreSQL only, as 0007's figure indexes. Columns of the catalog (BP, dataset, location)
# sort on a joined table's key and have no such index.
SORTS = (
    ("authors", "NULLIF(authors, '')"),
    ("sensors", "NULLIF(sensors, '')"),
    ("rec_shape", "NULLIF(rec_shape, '')"),
    ("gt_versions", "NULLIF(gt_versions::text, '[]')"),
    ("environment", "environment"),
    ("admissible", "admissible"),
)


def _indexes():
    for name, expression in SORTS:
        for direction in ("ASC", "DESC"):
            index = f"table_pub_{name[:14]}_{direction.lower()}"
            yield index, f"({expression}) {direction} NULLS LAST, submission_id ASC"


def indexes_create(apps, schema_editor):
    if schema_editor.connection.vendor != "postgresql":
        return
    for name, columns in _indexes():
        schema_editor.execute(
            f"CREATE INDEX IF NOT EXISTS {name} ON scoring_tableentry ({columns}) WHERE published"
        )


def indexes_drop(apps, schema_editor):
    if schema_editor.connection.vendor != "postgresql":
        return
    for name, _ in _indexes():
        schema_editor.execute(f"DROP INDEX IF EXISTS {name}")


class Migration(migrations.Migration):
    dependencies = [("scoring", "0010_table_summary")]

    operations = [migrations.RunPython(indexes_create, indexes_drop)]
