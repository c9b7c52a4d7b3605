"""Loads the multi-robot BPs (catalog/rawseeds.py MULTIROBOT_BENCHMARK_PROBLEMS), after the
seven SLAM BPs: idempotent, reversible. No instance: each multi-robot dataset makes its own."""

from django.db import migrations

# Every stream of the robot: each robot of a multi-robot dataset uses the sensors of its BS.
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
    streams = list(SensorStream.objects.filter(key__in=STREAMS))
    first = len(rawseeds.BENCHMARK_PROBLEMS)
    for order, (key, name, mandatory, recommended, description) in enumerate(
        rawseeds.MULTIROBOT_BENCHMARK_PROBLEMS, start=first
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
                "multirobot": True,
            },
        )
        bp.sensor_streams.set(streams)


def unload(apps, schema_editor):
    from catalog import rawseeds

    keys = [bp[0] for bp in rawseeds.MULTIROBOT_BENCHMARK_PROBLEMS]
    apps.get_model("catalog", "BPInstance").objects.filter(bp__key__in=keys).delete()
    apps.get_model("catalog", "BenchmarkProblem").objects.filter(key__in=keys).delete()


class Migration(migrations.Migration):
    dependencies = [("catalog", "0003_multirobot_datasets")]
    operations = [migrations.RunPython(load, unload)]
