"""Multi-robot datasets: the service that creates one (consistent only, all or nothing, one
location), the selector of its shifted poseGT, and the verdict kept when a component's poseGT
is amended. Real data: the Bicocca 25b GROUNDTRUTH stored as the poseGT of two Bicocca
sessions; hand-made paths where a case must be computed by hand."""

from __future__ import annotations

import numpy as np
import pytest

from catalog.models import (
    BenchmarkProblem,
    BPInstance,
    ConsistencyVerdict,
    Dataset,
    DatasetComponent,
)
from groundtruth import multirobot
from groundtruth.models import GroundTruthKind
from groundtruth.multirobot import (
    MAX_COMPONENTS,
    ComponentSpec,
    MultiRobotError,
    MultiRobotInconsistent,
    multirobot_check,
    multirobot_dataset_create,
    multirobot_suggest_shifts,
)
from groundtruth.selectors import multirobot_ground_truth
from groundtruth.services import ground_truth_amend, ground_truth_series_get_or_create
from scoring.engine import readers
from scoring.rescoring import affected_submissions
from submissions.models import Status
from tests.factories import CuratorFactory, SubmissionFactory, UserFactory

pytestmark = pytest.mark.django_db

A, B = "Bicocca_2009-02-25a", "Bicocca_2009-02-25b"
GROUNDTRUTH = "Bicocca_2009-02-25b/Bicocca_2009-02-25b-GROUNDTRUTH.csv"


def store_pose(key: str, content: bytes, *, justification: str = ""):
    dataset = Dataset.objects.get(key=key)
    series = ground_truth_series_get_or_create(
        kind=GroundTruthKind.POSE, dataset=dataset, source="groundtruth"
    )
    return ground_truth_amend(
        series=series,
        content=content,
        file_name=f"{key}-GROUNDTRUTH.txt",
        author=None,
        justification=justification,
    ).version


def path_text(t: np.ndarray, x: np.ndarray, y: np.ndarray) -> bytes:
    return "".join(
        f"{a:.6f}, {b:.6f}, {c:.6f}, 0.0\n" for a, b, c in zip(t, x, y, strict=True)
    ).encode()


@pytest.fixture
def bicocca_pair(rawseeds):
    """The real 25b GROUNDTRUTH (5,829 poses over 403 s) as the poseGT of 25a and 25b."""
    content = (rawseeds / GROUNDTRUTH).read_bytes()
    store_pose(A, content)
    store_pose(B, content)
    return Dataset.objects.get(key=A), Dataset.objects.get(key=B)


def test_a_consistent_dataset_is_saved_with_its_components_and_two_instances(
    bicocca_pair, rawseeds
):
    first, second = bicocca_pair
    curator = CuratorFactory()
    dataset = multirobot_dataset_create(
        curator=curator,
        key="Bicocca_multi-1",
        description="25b twice, the second after the first",
        components=[ComponentSpec(dataset=first), ComponentSpec(dataset=second, shift_s=500.0)],
    )
    dataset.refresh_from_db()
    assert dataset.multirobot and dataset.location.key == "bicocca"
    assert dataset.environment == "indoor"
    assert dataset.consistency_verdict == ConsistencyVerdict.CONSISTENT
    assert dataset.consistency_conflicts == 0 and dataset.consistency_checked_at is not None
    assert (dataset.consistency_window_s, dataset.consistency_cell_m) == (10.0, 1.0)
    components = list(dataset.components.order_by("order"))
    assert [(c.order, c.dataset.key, c.shift_s, c.range_m) for c in components] == [
        (1, A, 0.0, 30.0),
        (2, B, 500.0, 30.0),
    ]
    # From the first start to the second component's last pose: 500 s + its 403 s.
    truth = readers.read_ground_truth(rawseeds / GROUNDTRUTH)
    assert dataset.duration_s == pytest.approx(500.0 + truth.t.max() - truth.t.min())
    instances = BPInstance.objects.filter(dataset=dataset)
    assert sorted(i.bp.key for i in instances) == ["multirobot-mapping", "multirobot-slam"]
    assert set(dataset.sensor_streams.all()) == set(first.sensor_streams.all())


def test_an_inconsistent_dataset_is_refused_and_nothing_is_stored(bicocca_pair):
    first, second = bicocca_pair
    datasets, instances = Dataset.objects.count(), BPInstance.objects.count()
    with pytest.raises(MultiRobotInconsistent) as refused:
        multirobot_dataset_create(
            curator=CuratorFactory(),
            key="Bicocca_multi-1",
            components=[ComponentSpec(dataset=first), ComponentSpec(dataset=second)],
        )
    # The same path at the same time: conflicts everywhere, and the error carries them.
    conflicts = refused.value.check.result.conflicts
    assert len(conflicts) > 0
    assert f"{len(conflicts)} conflict(s)" in str(refused.value)
    assert Dataset.objects.count() == datasets and BPInstance.objects.count() == instances
    assert not DatasetComponent.objects.exists()


def test_components_of_two_locations_are_refused():
    bicocca, bovisa = Dataset.objects.get(key=B), Dataset.objects.get(key="Bovisa_2008-10-04")
    with pytest.raises(MultiRobotError, match="must be of one location") as refused:
        multirobot_dataset_create(
            curator=CuratorFactory(),
            key="Mixed",
            components=[ComponentSpec(dataset=bicocca), ComponentSpec(dataset=bovisa)],
        )
    assert "Bovisa_2008-10-04 (Bovisa)" in str(refused.value)
    assert not Dataset.objects.filter(key="Mixed").exists()


def test_what_else_is_refused(bicocca_pair):
    first, second = bicocca_pair
    two = [ComponentSpec(dataset=first), ComponentSpec(dataset=second, shift_s=500.0)]
    with pytest.raises(MultiRobotError, match="only curators"):
        multirobot_dataset_create(curator=UserFactory(), key="X", components=two)
    with pytest.raises(MultiRobotError, match="exists already"):
        multirobot_dataset_create(curator=CuratorFactory(), key=A, components=two)
    with pytest.raises(MultiRobotError, match="the key is"):
        multirobot_dataset_create(curator=CuratorFactory(), key="a b/c", components=two)
    with pytest.raises(MultiRobotError, match="2 to 8 components, got 1"):
        multirobot_check(components=two[:1])
    with pytest.raises(MultiRobotError, match=f"got {MAX_COMPONENTS + 1}"):
        multirobot_check(components=[two[0]] * (MAX_COMPONENTS + 1))
    no_pose = Dataset.objects.get(key="Bicocca_2009-02-26a")
    with pytest.raises(MultiRobotError, match="component 2: Bicocca_2009-02-26a has no poseGT"):
        multirobot_check(components=[two[0], ComponentSpec(dataset=no_pose)])
    with pytest.raises(MultiRobotError, match="the window must be"):
        multirobot_check(components=two, window_s=0.0)
    assert not Dataset.objects.filter(multirobot=True).exists()


def test_the_check_refuses_more_poses_than_its_bound_before_reading_a_file(
    bicocca_pair, monkeypatch
):
    first, second = bicocca_pair
    two = [ComponentSpec(dataset=first), ComponentSpec(dataset=second, shift_s=500.0)]
    monkeypatch.setattr(multirobot, "MAX_TOTAL_POSES", 2 * 5829 - 1)
    monkeypatch.setattr(multirobot, "version_parse", lambda version: pytest.fail("read"))
    with pytest.raises(MultiRobotError, match="11658 poses in all, above the check's limit"):
        multirobot_check(components=two)
    monkeypatch.setattr(multirobot, "MAX_POSES", 5828)
    with pytest.raises(MultiRobotError, match=r"component 1: the poseGT of \S+ holds 5829 poses"):
        multirobot_check(components=two)


def test_the_suggested_shifts_pass_the_check(bicocca_pair):
    first, second = bicocca_pair
    specs = [ComponentSpec(dataset=first), ComponentSpec(dataset=second)]
    check = multirobot_check(components=specs)
    assert not check.result.consistent
    suggested = multirobot_suggest_shifts(check)
    assert suggested[0] == 0.0 and suggested[1] is not None and abs(suggested[1]) > 0
    moved = [
        ComponentSpec(dataset=s.dataset, shift_s=v) for s, v in zip(specs, suggested, strict=True)
    ]
    assert multirobot_check(components=moved).result.consistent


def _multirobot(components: list[tuple[str, float]], *, key: str = "Bicocca_multi") -> Dataset:
    """A multi-robot dataset's rows as the service makes them (without its check)."""
    dataset = Dataset.objects.create(
        key=key,
        location=Dataset.objects.get(key=A).location,
        environment="indoor",
        multirobot=True,
        consistency_window_s=10.0,
        consistency_cell_m=1.0,
    )
    for order, (component, shift) in enumerate(components, start=1):
        DatasetComponent.objects.create(
            multirobot=dataset,
            dataset=Dataset.objects.get(key=component),
            order=order,
            shift_s=shift,
            range_m=30.0,
        )
    return dataset


def test_the_shifted_ground_truth_is_each_poseGT_plus_its_offset():
    # Recorded on different days; component 1 shifted by 5 s, component 2 by 20 s: on the
    # common timeline component 1 starts at 0 and component 2 at 15 s.
    t_a = np.array([1_000.0, 1_001.0, 1_003.5])
    t_b = np.array([50_000.0, 50_002.0])
    store_pose(A, path_text(t_a, np.array([0.0, 1.0, 2.0]), np.zeros(3)))
    store_pose(B, path_text(t_b, np.array([5.0, 6.0]), np.ones(2)))
    dataset = _multirobot([(A, 5.0), (B, 20.0)])
    shifted = multirobot_ground_truth(dataset)
    assert [s.component.dataset.key for s in shifted] == [A, B]
    assert [s.start_s for s in shifted] == [0.0, 15.0]
    assert [s.offset_s for s in shifted] == [-1_000.0, 15.0 - 50_000.0]
    np.testing.assert_array_equal(shifted[0].trajectory.t, [0.0, 1.0, 3.5])
    np.testing.assert_array_equal(shifted[1].trajectory.t, [15.0, 17.0])
    np.testing.assert_array_equal(shifted[1].trajectory.xy, [[5.0, 1.0], [6.0, 1.0]])
    # The same offsets as the engine's check gives.
    specs = [ComponentSpec(dataset=c.dataset, shift_s=c.shift_s) for c in dataset.components.all()]
    offsets = multirobot_check(components=specs).result.offsets_s
    assert list(offsets.values()) == [s.offset_s for s in shifted]


def test_the_shifted_ground_truth_follows_an_amendment_at_once():
    store_pose(A, path_text(np.array([0.0, 1.0]), np.zeros(2), np.zeros(2)))
    store_pose(B, path_text(np.array([0.0, 1.0]), np.zeros(2), np.ones(2) * 100))
    dataset = _multirobot([(A, 0.0), (B, 60.0)])
    before = multirobot_ground_truth(dataset)[0]
    store_pose(
        A, path_text(np.array([10.0, 11.0, 12.0]), np.zeros(3), np.zeros(3)), justification="longer"
    )
    after = multirobot_ground_truth(dataset)[0]
    assert (before.version.number, after.version.number) == (1, 2)
    np.testing.assert_array_equal(after.trajectory.t, [0.0, 1.0, 2.0])
    assert (
        multirobot_ground_truth(
            _multirobot([(A, 0.0), ("Bicocca_2009-02-26a", 0.0)], key="no-pose")
        )
        is None
    )


def test_amending_a_component_so_that_it_crosses_the_other_stores_the_new_verdict():
    # Two robots 60 s long; B walks 200 m away from A's corridor: consistent.
    t = np.arange(0.0, 60.0, 0.5)
    store_pose(A, path_text(t + 1e6, t, np.zeros_like(t)))
    store_pose(B, path_text(t + 2e6, t, np.full_like(t, 200.0)))
    curator = CuratorFactory()
    dataset = multirobot_dataset_create(
        curator=curator,
        key="Bicocca_multi-2",
        components=[
            ComponentSpec(dataset=Dataset.objects.get(key=A)),
            ComponentSpec(dataset=Dataset.objects.get(key=B)),
        ],
    )
    checked = Dataset.objects.get(pk=dataset.pk).consistency_checked_at
    # B's corrected poseGT puts it in A's corridor, at the same time: inconsistent.
    store_pose(B, path_text(t + 2e6, t, np.full_like(t, 3.0)), justification="corridor")
    dataset.refresh_from_db()
    assert dataset.consistency_verdict == ConsistencyVerdict.INCONSISTENT
    assert dataset.consistency_conflicts > 0
    assert dataset.consistency_checked_at > checked
    # Nothing deleted: the dataset keeps its components and instances.
    assert dataset.components.count() == 2 and dataset.bp_instances.count() == 2
    # Back out of range: consistent again.
    store_pose(B, path_text(t + 2e6, t, np.full_like(t, 300.0)), justification="far")
    dataset.refresh_from_db()
    assert dataset.consistency_verdict == ConsistencyVerdict.CONSISTENT
    assert dataset.consistency_conflicts == 0


def test_a_check_that_cannot_run_is_stored_as_not_checked(monkeypatch):
    t = np.arange(0.0, 60.0, 0.5)
    store_pose(A, path_text(t, t, np.zeros_like(t)))
    store_pose(B, path_text(t, t, np.full_like(t, 200.0)))
    dataset = _multirobot([(A, 0.0), (B, 0.0)])
    monkeypatch.setattr(multirobot, "MAX_POSES", 100)
    store_pose(B, path_text(t, t, np.full_like(t, 250.0)), justification="moved")
    dataset.refresh_from_db()
    assert dataset.consistency_verdict == ConsistencyVerdict.UNCHECKED
    assert "120 poses, above the check's limit of 100" in dataset.consistency_note


def test_a_component_amendment_rescores_the_multirobot_datasets_bss():
    t = np.arange(0.0, 60.0, 0.5)
    store_pose(A, path_text(t, t, np.zeros_like(t)))
    store_pose(B, path_text(t, t, np.full_like(t, 200.0)))
    dataset = _multirobot([(A, 0.0), (B, 0.0)])
    instance = BPInstance.objects.create(
        bp=BenchmarkProblem.objects.get(key="multirobot-slam"), dataset=dataset
    )
    on_multirobot = SubmissionFactory(bp_instance=instance, status=Status.SCORED)
    elsewhere = SubmissionFactory(
        bp_instance=BPInstance.objects.get(bp__key="laser", dataset__key="Bicocca_2009-02-26a"),
        status=Status.SCORED,
    )
    version = store_pose(B, path_text(t, t, np.full_like(t, 300.0)), justification="moved")
    affected = set(affected_submissions(version))
    assert on_multirobot in affected and elsewhere not in affected
