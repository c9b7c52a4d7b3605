"""Loads the RAWSEEDS catalog (catalog/rawseeds.py): idempotent, reversible."""

from django.db import migrations

MANDATORY = ["ate", "rec"]
RECOMMENDED = ["me", "sle", "rpe"]


def load(apps, schema_editor):
    from catalog import rawseeds

    SensorStream = apps.get_model("catalog", "SensorStream")
    Location = apps.get_model("catalog", "Location")
    Dataset = apps.get_model("catalog", "Dataset")
    BenchmarkProblem = apps.get_model("catalog", "BenchmarkProblem")
    BPInstance = apps.get_model("catalog", "BPInstance")

    streams = {}
    for key, name, always in rawseeds.SENSOR_STREAMS:
        streams[key], _ = SensorStream.objects.update_or_create(
            key=key, defaults={"name": name, "always_available": always}
        )
    locations = {}
    for key, name, description in rawseeds.LOCATIONS:
        locations[key], _ = Location.objects.update_or_create(
            key=key, defaults={"name": name, "description": description}
        )
    datasets = []
    for key, location, environment, sources in rawseeds.DATASETS:
        dataset, _ = Dataset.objects.update_or_create(
            key=key,
            defaults={
                "location": locations[location],
                "environment": environment,
                "pose_sources": sources,
            },
        )
        dataset.sensor_streams.set([streams[s] for s in rawseeds.dataset_streams(location)])
        datasets.append(dataset)
    for order, (key, name, bp_streams, any_two, description) in enumerate(
        rawseeds.BENCHMARK_PROBLEMS
    ):
        bp, _ = BenchmarkProblem.objects.update_or_create(
            key=key,
            defaults={
                "name": name,
                "description": description,
                "any_two_streams": any_two,
                "mandatory_measures": MANDATORY,
                "recommended_measures": RECOMMENDED,
                "order": order,
            },
        )
        bp.sensor_streams.set(
            [streams[s] for s in bp_streams] + [streams["odometry"], streams["imu"]]
        )
        for dataset in datasets:
            BPInstance.objects.get_or_create(bp=bp, dataset=dataset)


def unload(apps, schema_editor):
    from catalog import rawseeds

    apps.get_model("catalog", "BPInstance").objects.filter(
        dataset__key__in=[d[0] for d in rawseeds.DATASETS]
    ).delete()
    apps.get_model("catalog", "Dataset").objects.filter(
        key__in=[d[0] for d in rawseeds.DATASETS]
    ).delete()


class Migration(migrations.Migration):
    dependencies = [("catalog", "0001_initial")]
    operations = [migrations.RunPython(load, unload)]
