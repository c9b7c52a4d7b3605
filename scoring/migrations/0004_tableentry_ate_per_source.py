"""The score table's ATE against every poseGT source (`?source=`), filled in for the rows that
exist from their newest ATE score of each source."""

from django.db import migrations, models

SOURCES = ("groundtruth", "gps", "extended")


def _vector(block):
    return [block.get("mean"), block.get("std"), block.get("ci3_low"), block.get("ci3_high")]


def fill_ate_per_source(apps, schema_editor):
    TableEntry = apps.get_model("scoring", "TableEntry")
    Score = apps.get_model("scoring", "Score")
    for entry in TableEntry.objects.iterator():
        newest = {}
        headline = None
        scores = Score.objects.filter(submission_id=entry.submission_id, measure="ate")
        for score in scores.order_by("-created_at", "-pk"):
            newest.setdefault(score.gt_source, score)
            if score.headline and headline is None:
                headline = score
        vectors = dict(entry.vectors or {})
        for source in SOURCES:
            score = newest.get(source)
            ok = score is not None and score.summary is not None and not score.error
            mean = score.summary["translation"]["mean"] if ok else None
            setattr(entry, f"ate_{source}", mean)
            if ok:
                vectors[f"ate_{source}"] = _vector(score.summary["translation"])
        entry.vectors = vectors
        entry.ate_source = headline.gt_source if headline is not None else ""
        entry.save(
            update_fields=["ate_groundtruth", "ate_gps", "ate_extended", "ate_source", "vectors"]
        )


class Migration(migrations.Migration):
    dependencies = [
        ("scoring", "0003_rescoring_rescoringentry_tableentry"),
    ]

    operations = [
        migrations.AddField(
            model_name="tableentry",
            name="ate_source",
            field=models.CharField(
                blank=True, help_text="The headline poseGT source behind ate_mean.", max_length=12
            ),
        ),
        migrations.AddField(
            model_name="tableentry",
            name="ate_groundtruth",
            field=models.FloatField(help_text="ATE mean against GROUNDTRUTH.", null=True),
        ),
        migrations.AddField(
            model_name="tableentry",
            name="ate_gps",
            field=models.FloatField(help_text="ATE mean against RTK-GPS.", null=True),
        ),
        migrations.AddField(
            model_name="tableentry",
            name="ate_extended",
            field=models.FloatField(help_text="ATE mean against GT-extended.", null=True),
        ),
        migrations.AlterField(
            model_name="tableentry",
            name="ate_mean",
            field=models.FloatField(help_text="Against the headline poseGT source.", null=True),
        ),
        migrations.AlterField(
            model_name="tableentry",
            name="vectors",
            field=models.JSONField(
                default=dict,
                help_text="The D4.1 vector behind each figure (ATE per source: ate_<source>).",
            ),
        ),
        migrations.AddIndex(
            model_name="tableentry",
            index=models.Index(fields=["ate_groundtruth"], name="table_ate_groundtruth"),
        ),
        migrations.AddIndex(
            model_name="tableentry",
            index=models.Index(fields=["ate_gps"], name="table_ate_gps"),
        ),
        migrations.AddIndex(
            model_name="tableentry",
            index=models.Index(fields=["ate_extended"], name="table_ate_extended"),
        ),
        migrations.RunPython(fill_ate_per_source, migrations.RunPython.noop),
    ]
