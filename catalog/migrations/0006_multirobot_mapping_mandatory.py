"""multirobot-mapping's admissibility rule as mapping's: ME where the location has a corner
list, ATE (pooled over the robots) where it has none (it read ["me"], which no BS of a
location without corners could meet). Reversible."""

from django.db import migrations

RULE = ["me?corners", "ate?no-corners"]


def forward(apps, schema_editor):
    BenchmarkProblem = apps.get_model("catalog", "BenchmarkProblem")
    BenchmarkProblem.objects.filter(key="multirobot-mapping").update(mandatory_measures=RULE)


def backward(apps, schema_editor):
    BenchmarkProblem = apps.get_model("catalog", "BenchmarkProblem")
    BenchmarkProblem.objects.filter(key="multirobot-mapping").update(mandatory_measures=["me"])


class Migration(migrations.Migration):
    dependencies = [("catalog", "0005_mapping_localization_bps")]
    operations = [migrations.RunPython(forward, backward)]
