"""Loads the mapping and self-localization BPs (catalog/rawseeds.py FURTHER_BENCHMARK_PROBLEMS)
after the seven SLAM BPs, with an instance on every single-robot dataset that has a SLAM
instance, and puts the multi-robot BPs after them (D4.1's order): idempotent, reversible."""

from django.db import migrations

# Any stream of the robot: these BPs are not tied to a sensor (the widest choice).
STREAMS = [
    "laser",
    "monocular",
    "stereo",
    "trinocular",
    "omnidirectional",
    "sonar",
    "gps",
    "odometry",
    "imu",
]


def load(apps, schema_editor):
    from catalog import rawseeds

    SensorStream = apps.get_model("catalog", "SensorStream")
    BenchmarkProblem = apps.get_model("catalog", "BenchmarkProblem")
    BPInstance = apps.get_model("catalog", "BPInstance")
    Dataset = apps.get_model("catalog", "Dataset")
    streams = list(SensorStream.objects.filter(key__in=STREAMS))
    slam = [bp[0] for bp in rawseeds.BENCHMARK_PROBLEMS]
    datasets = list(
        Dataset.objects.filter(multirobot=False, bp_instances__bp__key__in=slam).distinct()
    )
    first = len(rawseeds.BENCHMARK_PROBLEMS)
    for order, (key, name, mandatory, recommended, description) in enumerate(
        rawseeds.FURTHER_BENCHMARK_PROBLEMS, start=first
    ):
        bp, _ = BenchmarkProblem.objects.update_or_create(
            key=key,
            defaults={
                "name": name,
                "description": description,
                "any_two_streams": False,
                "mandatory_measures": mandatory,
                "recommended_measures": recommended,
                "order": order,
                "multirobot": False,
            },
        )
        bp.sensor_streams.set(streams)
        for dataset in datasets:
            BPInstance.objects.get_or_create(bp=bp, dataset=dataset)
    _order_multirobot(BenchmarkProblem, first + len(rawseeds.FURTHER_BENCHMARK_PROBLEMS))


def _order_multirobot(BenchmarkProblem, first):
    from catalog import rawseeds

    for order, bp in enumerate(rawseeds.MULTIROBOT_BENCHMARK_PROBLEMS, start=first):
        BenchmarkProblem.objects.filter(key=bp[0]).update(order=order)


def unload(apps, schema_editor):
    from catalog import rawseeds

    BenchmarkProblem = apps.get_model("catalog", "BenchmarkProblem")
    keys = [bp[0] for bp in rawseeds.FURTHER_BENCHMARK_PROBLEMS]
    apps.get_model("catalog", "BPInstance").objects.filter(bp__key__in=keys).delete()
    BenchmarkProblem.objects.filter(key__in=keys).delete()
    _order_multirobot(BenchmarkProblem, len(rawseeds.BENCHMARK_PROBLEMS))


class Migration(migrations.Migration):
    dependencies = [("catalog", "0004_multirobot_bps")]
    operations = [migrations.RunPython(load, unload)]
