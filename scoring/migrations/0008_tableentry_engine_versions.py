"""The engine versions behind a table row's figures (the LaTeX export names them, issue #16).
Existing rows get the engine versions of their BS's scores; a row refreshed later gets those
of the scores its figures come from."""

from django.db import migrations, models

BATCH = 1000


def fill(apps, schema_editor):
    TableEntry = apps.get_model("scoring", "TableEntry")
    Score = apps.get_model("scoring", "Score")
    versions: dict[int, set[str]] = {}
    pairs = Score.objects.order_by().values_list("submission_id", "engine_version").distinct()
    for submission_id, engine in pairs.iterator(chunk_size=BATCH):
        versions.setdefault(submission_id, set()).add(engine)
    rows = []
    for entry in TableEntry.objects.only("submission_id").iterator(chunk_size=BATCH):
        entry.engine_versions = sorted(versions.get(entry.submission_id, ()))
        rows.append(entry)
        if len(rows) == BATCH:
            TableEntry.objects.bulk_update(rows, ["engine_versions"])
            rows = []
    TableEntry.objects.bulk_update(rows, ["engine_versions"])


class Migration(migrations.Migration):
    dependencies = [("scoring", "0007_table_at_scale")]

    operations = [
        migrations.AddField(
            model_name="tableentry",
            name="engine_versions",
            field=models.JSONField(
                default=list, help_text="The engine versions of the scores behind the figures."
            ),
        ),
        migrations.RunPython(fill, migrations.RunPython.noop),
    ]
