"""Back-fill the time span and covered segments of every stored poseGT version.

The checks before submit read a dataset's time span from its poseGT versions' summaries
(groundtruth.parsing.summarize); versions stored before they existed get them from their
file, read once here with the engine's reader. The files and every other field stay as they
are (a version is immutable: only its derived summary grows).
"""

from django.db import migrations


def backfill(apps, schema_editor):
    from scoring.engine import readers
    from scoring.engine.errors import ScoringError
    from scoring.engine.timespan import covered_segments

    Version = apps.get_model("groundtruth", "GroundTruthVersion")
    for version in Version.objects.filter(series__kind="pose").iterator():
        summary = dict(version.summary or {})
        if "segments" in summary:
            continue
        try:
            with version.file.storage.open(version.file.name, "rb") as stored:
                parsed = readers.read_ground_truth(stored.read(), name=version.original_name)
        except (OSError, ScoringError):
            # A file gone from storage: the checks fall back to the stored start and end.
            continue
        summary.update(
            start=float(parsed.t[0]),
            end=float(parsed.t[-1]),
            segments=[list(segment) for segment in covered_segments(parsed.t)],
        )
        Version.objects.filter(pk=version.pk).update(summary=summary)


class Migration(migrations.Migration):
    dependencies = [("groundtruth", "0001_initial")]

    operations = [migrations.RunPython(backfill, migrations.RunPython.noop)]
