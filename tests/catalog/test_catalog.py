"""The RAWSEEDS catalog is in the database after migration, and its pages show it."""

import pytest
from django.urls import reverse

from catalog.models import BenchmarkProblem, BPInstance, Dataset, Location, SensorStream

pytestmark = pytest.mark.django_db

SESSIONS = {
    "bicocca": ["2009-02-25a", "2009-02-25b", "2009-02-26a", "2009-02-26b", "2009-02-27a"],
    "bovisa": [
        "2008-09-01",
        "2008-10-04",
        "2008-10-06",
        "2008-10-07",
        "2008-10-11a",
        "2008-10-11b",
    ],
}
BP_KEYS = ["laser", "monocular", "stereo", "trinocular", "omnidirectional", "sonar", "multisensor"]
FURTHER_BP_KEYS = ["mapping", "localization"]
MULTIROBOT_BP_KEYS = ["multirobot-slam", "multirobot-mapping"]


def test_the_rawseeds_catalog_is_loaded_by_migration():
    assert set(Location.objects.values_list("key", flat=True)) == {"bicocca", "bovisa"}
    expected = {f"{loc.capitalize()}_{day}" for loc, days in SESSIONS.items() for day in days}
    assert set(Dataset.objects.values_list("key", flat=True)) == expected
    assert list(BenchmarkProblem.objects.values_list("key", flat=True)) == [
        *BP_KEYS,
        *FURTHER_BP_KEYS,
        *MULTIROBOT_BP_KEYS,
    ]
    # The multi-robot BPs have instances on multi-robot datasets only, none of which exists;
    # mapping and localization on every session, as the SLAM BPs.
    assert BPInstance.objects.count() == (7 + 2) * 11  # "more than 60 instances"
    for key in FURTHER_BP_KEYS:
        assert BPInstance.objects.filter(bp__key=key).count() == 11
    assert not BPInstance.objects.filter(bp__multirobot=True).exists()
    for dataset in Dataset.objects.select_related("location"):
        assert dataset.location.key == dataset.key.split("_")[0].lower()


def test_environments_sources_and_streams():
    indoor = Dataset.objects.get(key="Bicocca_2009-02-25b")
    assert indoor.environment == "indoor"
    assert indoor.headline_source == "groundtruth"  # independent of the robot's sensors
    outdoor = Dataset.objects.get(key="Bovisa_2008-10-04")
    assert outdoor.environment == "outdoor" and outdoor.headline_source == "gps"
    assert set(
        Dataset.objects.filter(location__key="bovisa").values_list("environment", flat=True)
    ) == {"outdoor", "mixed"}
    assert "gps" in outdoor.sensor_streams.values_list("key", flat=True)
    assert "gps" not in indoor.sensor_streams.values_list("key", flat=True)


def test_bps_name_their_streams_and_measures():
    laser = BenchmarkProblem.objects.get(key="laser")
    assert set(laser.sensor_streams.values_list("key", flat=True)) == {"laser", "imu", "odometry"}
    for bp in BenchmarkProblem.objects.filter(key__in=BP_KEYS):
        assert bp.mandatory_measures == ["ate", "rec"]
        assert set(bp.recommended_measures) == {"me", "sle", "rpe"}
    assert BenchmarkProblem.objects.get(key="multisensor").any_two_streams


def test_the_multirobot_bps_say_their_measures_on_their_page(client):
    slam = BenchmarkProblem.objects.get(key="multirobot-slam")
    mapping = BenchmarkProblem.objects.get(key="multirobot-mapping")
    assert slam.multirobot and mapping.multirobot
    assert slam.mandatory_measures == ["ate", "rec"]
    assert set(slam.recommended_measures) == {"me", "sle", "rpe"}
    # ME where the location has a corner list, else ATE (the description says it).
    assert mapping.mandatory_measures == ["me?corners", "ate?no-corners"]
    assert mapping.mandatory_on(has_corners=True) == {"me"}
    assert mapping.mandatory_on(has_corners=False) == {"ate"}
    assert set(mapping.recommended_measures) == {"ate", "rpe", "sle", "rec"}
    page = client.get(reverse("catalog:bp", args=["multirobot-mapping"])).content.decode()
    assert "Multi-robot mapping" in page
    assert "ATE (per robot and pooled) where it has none" in page
    assert "online" in client.get(reverse("catalog:bp", args=["multirobot-slam"])).content.decode()


def test_instances_are_listed_per_bp_and_per_dataset(client, django_assert_max_num_queries):
    with django_assert_max_num_queries(8):
        page = client.get(reverse("catalog:bp", args=["monocular"])).content.decode()
    for days in SESSIONS.values():
        for day in days:
            assert day in page
    page = client.get(reverse("catalog:dataset", args=["Bovisa_2008-10-06"])).content.decode()
    for name in ("Laser SLAM", "Monocular SLAM", "Multisensor SLAM"):
        assert name in page
    response = client.get(reverse("catalog:instance", args=["sonar", "Bicocca_2009-02-26a"]))
    assert response.status_code == 200
    assert client.get(reverse("catalog:instance", args=["sonar", "Nowhere"])).status_code == 404


def test_home_says_what_the_portal_is_and_links_the_problems(client):
    page = client.get(reverse("home")).content.decode()
    assert "Benchmark Solution" in page
    assert reverse("catalog:bps") in page
    assert "99 BP instances" in page


def test_mapping_and_localization_say_their_mandatory_measures_on_their_page(client):
    mapping = BenchmarkProblem.objects.get(key="mapping")
    localization = BenchmarkProblem.objects.get(key="localization")
    assert not mapping.multirobot and not localization.multirobot
    assert mapping.mandatory_measures == ["me?corners", "ate?no-corners"]
    assert set(mapping.recommended_measures) == {"ate", "rpe", "sle"}
    assert localization.mandatory_measures == ["ate", "rec"]
    assert set(localization.recommended_measures) == {"rpe", "sle"}
    # Any stream, not two: a laser-only BS is one of them.
    every_stream = set(SensorStream.objects.values_list("key", flat=True))
    for bp in (mapping, localization):
        assert set(bp.sensor_streams.values_list("key", flat=True)) == every_stream
        assert not bp.any_two_streams
    page = client.get(reverse("catalog:bp", args=["mapping"])).content.decode()
    assert "Mapping" in page and "offline" in page
    assert (
        "Mandatory measures: ME (where the location has a corner list), ATE (where it has none)"
        in page
    )
    page = client.get(reverse("catalog:bp", args=["localization"])).content.decode()
    assert "Self-localization" in page and "Mandatory measures: ATE, REC" in page
    index = client.get(reverse("catalog:bps")).content.decode()
    assert (
        index.index("Multisensor SLAM")
        < index.index("Mapping")
        < index.index("Self-localization")
        < index.index("Multi-robot SLAM")
    )
