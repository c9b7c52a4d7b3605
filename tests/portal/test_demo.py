"""The demo benchmark (`manage.py seed_demo`, portal.demo): synthetic, idempotent, and scoring
in the order of quality of its simulated algorithms."""

from io import StringIO

import numpy as np
import pytest
from django.core.management import call_command
from django.urls import reverse

from catalog import rawseeds
from catalog.models import BPInstance, Dataset, Location
from groundtruth.models import GroundTruthKind, GroundTruthSeries, GroundTruthVersion
from groundtruth.selectors import series_current_version, version_content, version_parse
from groundtruth.services import ground_truth_amend
from portal import demo
from scoring.engine import readers
from scoring.engine.align import ScaleMode
from scoring.engine.ate import ate
from scoring.engine.me import me
from scoring.engine.rec import Shape, rec
from scoring.engine.rpe import rpe
from scoring.engine.sle import LocalizationRun, sle
from scoring.engine.synthetic import EstimateKind
from tests.factories import CuratorFactory

pytestmark = pytest.mark.django_db

OFFICE_A, OFFICE_B, CAMPUS = demo.DEMO_DATASET_KEYS


@pytest.fixture(autouse=True)
def media_root(settings, tmp_path):
    """Each test stores its files in its own folder."""
    settings.MEDIA_ROOT = tmp_path / "media"
    return settings.MEDIA_ROOT


@pytest.fixture
def seeded():
    return demo.demo_benchmark_seed()


def _counts() -> dict[str, int]:
    return {
        "locations": Location.objects.count(),
        "datasets": Dataset.objects.count(),
        "instances": BPInstance.objects.count(),
        "series": GroundTruthSeries.objects.count(),
        "versions": GroundTruthVersion.objects.count(),
    }


def _current(kind: str, **subject: object) -> GroundTruthVersion:
    version = series_current_version(GroundTruthSeries.objects.get(kind=kind, **subject))
    assert version is not None
    return version


def _parsed(kind: str, **subject: object):
    return version_parse(_current(kind, **subject))


def _pose_gt(dataset_key: str):
    return _parsed(GroundTruthKind.POSE, dataset__key=dataset_key)


# --------------------------------------------------------------------------------------------
# Seeding


def test_seed_twice_leaves_one_copy():
    before = _counts()
    first = demo.demo_benchmark_seed()
    after_first = _counts()
    # A fresh process would build the data again: make this one do so too, so that the second
    # run proves the generator deterministic, not the cache.
    demo.demo_cache_clear()
    second = demo.demo_benchmark_seed()

    assert _counts() == after_first
    assert after_first == {
        "locations": before["locations"] + 2,
        "datasets": before["datasets"] + 3,
        "instances": before["instances"] + 3 * 9,  # the SLAM BPs, mapping, localization
        "series": before["series"] + 2 + 3 * 3,
        "versions": before["versions"] + 2 + 3 * 3,
    }
    assert first.created and not first.present
    assert second.created == () and len(second.present) == len(first.created)
    versions = GroundTruthVersion.objects.filter(
        series__in=GroundTruthSeries.objects.filter(dataset__synthetic=True)
        | GroundTruthSeries.objects.filter(location__synthetic=True)
    )
    assert versions.count() == 11
    assert {(v.number, v.author_id, v.author_name) for v in versions} == {
        (1, None, demo.DEMO_AUTHOR)
    }


def test_seed_demo_command_prints_what_it_created_then_what_is_present():
    out = StringIO()
    call_command("seed_demo", stdout=out)
    first = out.getvalue()
    assert "created location demo-office" in first
    assert f"created poseGT (groundtruth) of {OFFICE_A} v1" in first
    assert "19 created, 0 already present" in first

    out = StringIO()
    call_command("seed_demo", stdout=out)
    second = out.getvalue()
    assert "created " not in second
    assert "present location demo-campus" in second
    assert "0 created, 19 already present" in second


def test_a_curators_amendment_survives_a_second_seed(seeded):
    series = GroundTruthSeries.objects.get(kind=GroundTruthKind.KIDNAPS, dataset__key=OFFICE_A)
    kept = np.asarray(version_parse(series_current_version(series)).t)[:5]
    amended = ground_truth_amend(
        series=series,
        content="".join(f"{t:.6f}\n" for t in kept).encode(),
        file_name="fewer.kidnaps",
        author=CuratorFactory(username="clara"),
        justification="Five kidnaps are enough for the demo.",
    ).version

    again = demo.demo_benchmark_seed()

    assert series_current_version(series) == amended
    assert any("amended by clara: kept" in line for line in again.present)
    assert again.created == ()


def test_a_changed_generator_adds_a_justified_version(seeded):
    # As if an earlier generator had stored other corners: the seed replaces them with a new
    # version, with a justification, since a changed generator is not a curator's amendment.
    series = GroundTruthSeries.objects.get(
        kind=GroundTruthKind.CORNERS, location__key="demo-office"
    )
    original = version_content(series_current_version(series))
    ground_truth_amend(
        series=series,
        content=b"1 0.0 0.0\n2 1.0 0.0\n",
        file_name="old-generator.txt",
        author=None,
        author_name=demo.DEMO_AUTHOR,
        justification="An older generator.",
    )

    again = demo.demo_benchmark_seed()

    current = series_current_version(series)
    assert current.number == 3 and version_content(current) == original
    assert current.justification == demo.REGENERATED_JUSTIFICATION
    assert again.created == (f"{series} v3: 168 records",)


def test_seed_refuses_a_real_location_with_a_demo_key():
    Location.objects.create(key="demo-office", name="A real office", synthetic=False)
    with pytest.raises(demo.DemoError, match="not synthetic"):
        demo.demo_benchmark_seed()
    assert not Dataset.objects.filter(key=OFFICE_A).exists()


# --------------------------------------------------------------------------------------------
# What the seed stored


def test_everything_demo_is_flagged_and_labelled_synthetic(seeded, client):
    locations = Location.objects.filter(key__in=demo.DEMO_LOCATION_KEYS)
    datasets = Dataset.objects.filter(key__in=demo.DEMO_DATASET_KEYS)
    assert locations.count() == 2 and all(location.synthetic for location in locations)
    assert datasets.count() == 3 and all(dataset.synthetic for dataset in datasets)
    assert {d.key for d in seeded.datasets} == set(demo.DEMO_DATASET_KEYS)
    for location in locations:
        assert "synthetic" in location.name and "not RAWSEEDS" in location.description
        page = client.get(reverse("catalog:location", args=[location.key]))
        assert page.status_code == 200 and "synthetic" in page.content.decode()
    for dataset in datasets:
        assert "not RAWSEEDS" in dataset.description and dataset.duration_s > 0
        page = client.get(reverse("catalog:dataset", args=[dataset.key]))
        assert page.status_code == 200 and "synthetic" in page.content.decode()


def test_datasets_look_like_rawseeds_sessions(seeded):
    office = Dataset.objects.filter(location__key="demo-office")
    campus = Dataset.objects.get(location__key="demo-campus")
    assert sorted(office.values_list("key", flat=True)) == [OFFICE_A, OFFICE_B]
    assert {d.environment for d in office} == {"indoor"} and campus.environment == "mixed"
    assert {tuple(d.pose_sources) for d in office} == {("groundtruth",)}
    assert campus.pose_sources == ["extended"]
    for dataset, like in [(office[0], "bicocca"), (office[1], "bicocca"), (campus, "bovisa")]:
        streams = set(dataset.sensor_streams.values_list("key", flat=True))
        assert streams == set(rawseeds.dataset_streams(like))
        single_robot = rawseeds.BENCHMARK_PROBLEMS + rawseeds.FURTHER_BENCHMARK_PROBLEMS
        assert dataset.bp_instances.count() == len(single_robot) == 9


def test_corner_lists_come_from_two_different_floor_plans(seeded):
    office = _parsed(GroundTruthKind.CORNERS, location__key="demo-office")
    campus = _parsed(GroundTruthKind.CORNERS, location__key="demo-campus")
    # 8 corners per room (4 room corners, 4 door jambs) and 2 per corridor end in each hall.
    assert len(office) == 2 * 2 * 5 * 8 + 2 * 2 * 2
    assert len(campus) == 3 * 2 * 4 * 8 + 3 * 2 * 2
    assert np.ptp(campus.xy, axis=0).min() > np.ptp(office.xy, axis=0).min()


@pytest.mark.parametrize("dataset_key", demo.DEMO_DATASET_KEYS)
def test_pose_gt_is_50_hz_with_gaps(seeded, dataset_key):
    gt = _pose_gt(dataset_key)
    dataset = Dataset.objects.get(key=dataset_key)
    steps = np.diff(gt.t)
    assert gt.has_orientation
    assert np.median(steps) == pytest.approx(0.02, abs=0.001)
    gaps = steps[steps > 1.0]
    assert 2 <= gaps.size <= 4 and gaps.max() < 0.1 * dataset.duration_s
    assert gt.t[-1] - gt.t[0] == pytest.approx(dataset.duration_s, abs=0.1)
    if dataset.pose_sources == ["groundtruth"]:
        assert gt.xy_std is not None  # the 13-column GROUNDTRUTH layout, covariance included


@pytest.mark.parametrize("dataset_key", demo.DEMO_DATASET_KEYS)
def test_relations_and_kidnaps_fit_the_pose_gt(seeded, dataset_key):
    gt = _pose_gt(dataset_key)
    relations_version = _current(GroundTruthKind.RELATIONS, dataset__key=dataset_key)
    lines = version_content(relations_version).decode().splitlines()
    assert {len(line.split()) for line in lines} == {8}  # the RAWSEEDS .relations layout
    relations = version_parse(relations_version)
    span = relations.t2 - relations.t1
    assert np.median(span) == pytest.approx(0.2, abs=0.01)
    assert np.any(span > 60.0) and np.any(span < -60.0)  # loop closures, both directions

    kidnaps = _parsed(GroundTruthKind.KIDNAPS, dataset__key=dataset_key)
    assert len(kidnaps) == demo.KIDNAPS_PER_DATASET == 10
    assert np.all(np.diff(kidnaps.t) > 0)
    assert gt.t[0] <= kidnaps.t[0] and kidnaps.t[-1] <= gt.t[-1]
    assert np.isin(kidnaps.t, gt.t).all()  # each at a poseGT timestamp, none inside a gap


# --------------------------------------------------------------------------------------------
# The demo BSs


def _by_kind(dataset_key: str) -> dict[EstimateKind, demo.DemoSolution]:
    return {solution.kind: solution for solution in demo.demo_solutions(dataset_key=dataset_key)}


def test_demo_solutions_are_deterministic():
    first = demo.demo_solutions(dataset_key=OFFICE_A)
    demo.demo_cache_clear()
    assert demo.demo_solutions(dataset_key=OFFICE_A) == first


def test_demo_solutions_refuse_a_dataset_that_is_not_a_demo():
    with pytest.raises(demo.DemoError, match="not a demo dataset"):
        demo.demo_solutions(dataset_key="Bicocca_2009-02-25b")


@pytest.mark.parametrize("dataset_key", demo.DEMO_DATASET_KEYS)
def test_demo_solutions_carry_every_file_a_bs_needs(seeded, dataset_key):
    solutions = demo.demo_solutions(dataset_key=dataset_key)
    dataset = Dataset.objects.get(key=dataset_key)
    streams = set(dataset.sensor_streams.values_list("key", flat=True))
    corners = _current(GroundTruthKind.CORNERS, location=dataset.location)
    assert {s.kind for s in solutions} == set(EstimateKind)
    assert len({s.key for s in solutions}) == 3
    for solution in solutions:
        assert solution.dataset_key == dataset_key and "synthetic" in solution.title
        assert BPInstance.objects.filter(bp__key=solution.bp_key, dataset=dataset).exists()
        assert set(solution.sensor_streams) <= streams
        assert solution.corners_sha256 == corners.sha256
        trajectory = readers.read_estimate(solution.trajectory, name="trajectory.csv")
        np.testing.assert_array_equal(trajectory.poses[0], [0.0, 0.0, 0.0])
        features = readers.read_landmarks(solution.features, name="features.txt")
        associations = readers.read_associations(solution.associations, name="associations.txt")
        assert not set(features.ids) & set(version_parse(corners).ids)
        assert set(associations.rec_ids) <= set(features.ids)
        log = readers.read_rec(solution.rec, name="rec.txt")
        np.testing.assert_array_equal(log.t, np.arange(1.0, dataset.duration_s + 1.0))
        assert sorted(solution.documents) == [5, 8, 12, 14, 15]
        for document in solution.documents.values():
            text = document.decode()
            assert text.startswith("# ") and "Synthetic demo" in text
        assert f"{solution.rt.scale:.6f}" in solution.documents[15].decode()
        assert len(solution.files()) == 4 + 5 + len(solution.localization_runs)
    by_kind = {s.kind: s for s in solutions}
    assert by_kind[EstimateKind.DEAD_RECKONING].bp_key == "laser"
    assert by_kind[EstimateKind.LASER_SLAM].bp_key == "laser"
    assert by_kind[EstimateKind.MONOCULAR_SLAM].bp_key == "monocular"
    assert [s.scale_known for s in solutions] == [
        s.kind is not EstimateKind.MONOCULAR_SLAM for s in solutions
    ]
    # Each simulated algorithm's running time grows its own way.
    shapes = {kind: rec(readers.read_rec(s.rec)) for kind, s in by_kind.items()}
    assert shapes[EstimateKind.DEAD_RECKONING].shape is Shape.LINEAR
    assert shapes[EstimateKind.LASER_SLAM].shape is Shape.SUPER_LINEAR
    assert (
        shapes[EstimateKind.MONOCULAR_SLAM].growth_exponent
        > shapes[EstimateKind.LASER_SLAM].growth_exponent + 0.2
    )


@pytest.mark.parametrize("dataset_key", demo.DEMO_DATASET_KEYS)
def test_demo_solutions_score_in_the_order_of_their_quality(seeded, dataset_key):
    gt = _pose_gt(dataset_key)
    relations = _parsed(GroundTruthKind.RELATIONS, dataset__key=dataset_key)
    dataset = Dataset.objects.get(key=dataset_key)
    corners = _parsed(GroundTruthKind.CORNERS, location=dataset.location)
    by_kind = _by_kind(dataset_key)
    dead = by_kind[EstimateKind.DEAD_RECKONING]
    laser = by_kind[EstimateKind.LASER_SLAM]
    mono = by_kind[EstimateKind.MONOCULAR_SLAM]

    def trajectory(solution):
        return readers.read_estimate(solution.trajectory, name=f"{solution.key}.csv")

    laser_ate = ate(trajectory(laser), gt, rt=laser.rt)
    dead_ate = ate(trajectory(dead), gt, rt=dead.rt)
    assert laser_ate.translation.mean < 0.1
    assert laser_ate.translation.mean * 5 < dead_ate.translation.mean
    assert laser_ate.coverage["share"] > 0.99

    mono_ate = ate(trajectory(mono), gt, scale=ScaleMode.UNKNOWN)
    assert not mono.scale_known
    assert mono_ate.rt.scale == pytest.approx(mono.rt.scale, rel=0.03)
    assert laser_ate.translation.mean < mono_ate.translation.mean < dead_ate.translation.mean

    laser_rpe = rpe(trajectory(laser), relations)
    assert laser_rpe.relations_used > 0.99 * len(relations)
    assert laser_rpe.translation.mean < rpe(trajectory(dead), relations).translation.mean

    def mapping_error(solution, scale=ScaleMode.KNOWN):
        features = readers.read_landmarks(solution.features, name="features.txt")
        associations = readers.read_associations(solution.associations, name="associations.txt")
        return me(features, corners, associations, scale=scale)

    laser_me = mapping_error(laser)
    assert abs(laser_me.normalized.mean) < 0.005 and laser_me.normalized.median < 0.01
    assert laser_me.associations == demo.DEMO_ASSOCIATIONS
    assert mapping_error(mono, ScaleMode.UNKNOWN).scale == pytest.approx(mono.rt.scale, rel=0.03)
    assert laser_me.normalized.std < mapping_error(dead).normalized.std


def test_sle_runs_localize_in_the_map_of_the_other_office_dataset(seeded):
    other_gt = _pose_gt(OFFICE_B)
    kidnaps = _parsed(GroundTruthKind.KIDNAPS, dataset__key=OFFICE_B).t
    errors = {}
    for kind, solution in _by_kind(OFFICE_A).items():
        assert solution.localization_dataset_key == OFFICE_B
        assert [run.kidnap_timestamp for run in solution.localization_runs] == kidnaps.tolist()
        runs = [
            LocalizationRun(
                kidnap=run.kidnap_timestamp,
                trajectory=readers.read_estimate(run.trajectory, name="run.csv"),
                ground_truth=other_gt,
                dataset=run.dataset_key,
            )
            for run in solution.localization_runs
        ]
        result = sle(runs, rt=solution.rt, runs_expected=len(kidnaps))
        assert result.summary()["runs_share"] == 1.0
        errors[kind] = result.translation.mean
    assert errors[EstimateKind.LASER_SLAM] < 0.1
    assert errors[EstimateKind.LASER_SLAM] < errors[EstimateKind.MONOCULAR_SLAM] < 0.5
    # Dead reckoning cannot relocalize after a kidnap: its runs start at the map's origin.
    assert errors[EstimateKind.DEAD_RECKONING] > 1.0

    # The campus has no other dataset to localize in.
    assert all(not s.localization_runs for s in demo.demo_solutions(dataset_key=CAMPUS))
