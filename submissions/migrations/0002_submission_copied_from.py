import django.db.models.deletion
from django.db import migrations, models


class Migration(migrations.Migration):
    dependencies = [
        ("submissions", "0001_initial"),
    ]

    operations = [
        migrations.AddField(
            model_name="submission",
            name="copied_from",
            field=models.ForeignKey(
                blank=True,
                help_text="The BS this draft was copied from.",
                null=True,
                on_delete=django.db.models.deletion.SET_NULL,
                related_name="copies",
                to="submissions.submission",
            ),
        ),
    ]
