"""A re-scoring is started by a ground-truth amendment (its `version`) or by an engine upgrade
(`engine_version`, scoring.outdated): `reason` says which, and a constraint that exactly one of
the two is set. Existing re-scorings are amendments (the default)."""

import django.db.models.deletion
from django.db import migrations, models


class Migration(migrations.Migration):
    dependencies = [
        ("groundtruth", "0002_pose_time_segments"),
        ("scoring", "0005_tableentry_figures"),
    ]

    operations = [
        migrations.AddField(
            model_name="rescoring",
            name="engine_version",
            field=models.CharField(
                blank=True, help_text="The engine an engine re-scoring scores with.", max_length=20
            ),
        ),
        migrations.AddField(
            model_name="rescoring",
            name="reason",
            field=models.CharField(
                choices=[("amendment", "ground-truth amendment"), ("engine", "engine upgrade")],
                default="amendment",
                max_length=10,
            ),
        ),
        migrations.AlterField(
            model_name="rescoring",
            name="version",
            field=models.OneToOneField(
                blank=True,
                null=True,
                on_delete=django.db.models.deletion.PROTECT,
                related_name="rescoring",
                to="groundtruth.groundtruthversion",
            ),
        ),
        migrations.AddConstraint(
            model_name="rescoring",
            constraint=models.CheckConstraint(
                condition=models.Q(
                    models.Q(
                        ("engine_version", ""), ("reason", "amendment"), ("version__isnull", False)
                    ),
                    models.Q(
                        ("reason", "engine"),
                        ("version__isnull", True),
                        models.Q(("engine_version", ""), _negated=True),
                    ),
                    _connector="OR",
                ),
                name="rescoring_reason_matches",
            ),
        ),
    ]
