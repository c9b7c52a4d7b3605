"""Every headline figure of a table row in one JSON field too (`TableEntry.figures`), so that a
measure registered later is sorted on from there without a migration of its own; the rows that
exist get the figures of their typed columns."""

from django.db import migrations, models

FIGURES = (
    "ate_mean",
    "rpe_translation",
    "rpe_rotation",
    "me_mean",
    "me_abs_mean",
    "sle_mean",
    "rec_realtime_factor",
    "rec_shape",
)


def fill_figures(apps, schema_editor):
    TableEntry = apps.get_model("scoring", "TableEntry")
    for entry in TableEntry.objects.iterator():
        entry.figures = {name: getattr(entry, name) for name in FIGURES}
        entry.save(update_fields=["figures"])


class Migration(migrations.Migration):
    dependencies = [("scoring", "0004_tableentry_ate_per_source")]

    operations = [
        migrations.AddField(
            model_name="tableentry",
            name="figures",
            field=models.JSONField(
                default=dict,
                help_text="Every headline figure of every measure (the figures above among "
                "them): a measure without a column of its own is sorted on from here "
                "(scoring.measures).",
            ),
        ),
        migrations.RunPython(fill_figures, migrations.RunPython.noop),
    ]
