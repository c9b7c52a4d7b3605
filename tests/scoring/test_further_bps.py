"""The mapping and self-localization BPs scored end to end by the scoring service, and each
judged by its own rule: mapping needs ME where the location has a corner list and ATE where
it has none, REC being informative; localization needs ATE and REC."""

from __future__ import annotations

import pytest
from django.urls import reverse

from catalog.models import BPInstance, Location
from groundtruth.models import GroundTruthKind, GroundTruthSeries, GroundTruthVersion
from portal.demo import demo_benchmark_seed, demo_solutions
from scoring.admissibility import mandatory_measures_of
from scoring.models import Score, TableEntry
from scoring.services import submission_score
from scoring.table import table_entry_refresh
from submissions.models import Status
from submissions.services import (
    Details,
    SubmissionError,
    Upload,
    submission_create_complete,
    submission_publish,
)
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db
DATASET = "DemoOffice_2026-01-05a"


@pytest.fixture(autouse=True)
def media(settings, tmp_path):
    settings.MEDIA_ROOT = tmp_path / "media"


@pytest.fixture
def laser():
    """The demo laser BS of the office: laser, odometry and IMU fit any BP's streams."""
    demo_benchmark_seed()
    return next(s for s in demo_solutions(dataset_key=DATASET) if s.kind.value == "laser-slam")


def _drop_office_corners() -> None:
    """The office as a location without a corner list (as every RAWSEEDS one is at first)."""
    series = GroundTruthSeries.objects.filter(
        kind=GroundTruthKind.CORNERS, location=Location.objects.get(key="demo-office")
    )
    GroundTruthVersion.objects.filter(series__in=series).delete()
    series.delete()


def _submit(
    owner,
    solution,
    *,
    bp: str,
    with_map: bool = True,
    with_rec: bool = True,
    given_map: str = "",
    version: int | None = None,
):
    files = {item: Upload(name, content) for item, (name, content) in solution.uploads().items()}
    files.pop("sle_algorithm", None)
    if not with_map:
        for item in ("features", "associations", "feature_procedure"):
            files.pop(item, None)
    if not with_rec:
        files.pop("rec", None)
    instance = BPInstance.objects.get(bp__key=bp, dataset__key=DATASET)
    corners = GroundTruthSeries.objects.filter(
        kind=GroundTruthKind.CORNERS, location=instance.dataset.location
    ).first()
    details = Details(
        bp_instance=instance,
        title=f"{bp} from the laser",
        authors=["A. Author"],
        corresponding_name="A. Author",
        corresponding_email="author@example.org",
        sensor_streams=list(solution.sensor_streams),
        scale_known=solution.scale_known,
        rt_source=solution.rt_source.value,
        rt_value=(solution.rt.x, solution.rt.y, solution.rt.theta),
        mapping_gt_version=version or (1 if with_map and corners is not None else None),
        given_map=given_map,
        features_derived=with_map and "feature_procedure" in files,
        trajectory_interpolated="interpolation" in files,
    )
    return submission_create_complete(owner=owner, details=details, files=files)


def _scored(submission):
    outcome = submission_score(submission_id=submission.pk)
    submission.refresh_from_db()
    assert submission.status == Status.SCORED, submission.failure
    return outcome


def _drop_score(submission, measure: str) -> TableEntry:
    Score.objects.filter(submission=submission, measure=measure).delete()
    return table_entry_refresh(submission=submission)


def test_a_mapping_bs_with_a_corner_list_needs_me_and_not_rec(laser, client):
    owner = UserFactory()
    submission = _submit(owner, laser, bp="mapping", with_rec=False)
    assert mandatory_measures_of(submission.bp_instance) == ("me",)
    outcome = _scored(submission)
    client.force_login(owner)
    page = client.get(reverse("submissions:detail", args=[submission.pk])).content.decode()
    assert "Mandatory for this BP instance (admissible with a good score of each): ME." in page
    stored = {s.measure for s in outcome.stored}
    assert {"ate", "rpe", "me"} <= stored
    assert "rec" not in stored and "REC" not in submission.failure  # informative: not given
    row = TableEntry.objects.get(submission=submission)
    assert row.admissible and row.me_mean is not None and row.ate_mean is not None
    submission_publish(submission=submission, user=owner)
    assert _drop_score(submission, "ate").admissible  # ATE is recommended here
    row = _drop_score(submission, "me")
    assert not row.admissible
    with pytest.raises(SubmissionError, match="ME is mandatory"):
        submission_publish(submission=submission, user=owner)


def test_a_mapping_bs_without_a_corner_list_needs_ate(laser):
    _drop_office_corners()
    owner = UserFactory()
    submission = _submit(owner, laser, bp="mapping", with_map=False, with_rec=False)
    assert mandatory_measures_of(submission.bp_instance) == ("ate",)
    outcome = _scored(submission)
    assert "ate" in {s.measure for s in outcome.stored}
    assert TableEntry.objects.get(submission=submission).admissible
    submission_publish(submission=submission, user=owner)
    assert not _drop_score(submission, "ate").admissible


def test_a_mapping_bs_with_a_corner_list_must_give_its_map(laser):
    with pytest.raises(SubmissionError, match="item 10 is required: ME is mandatory"):
        _submit(UserFactory(), laser, bp="mapping", with_map=False, with_rec=False)


def test_a_localization_bs_needs_ate_and_rec(laser):
    owner = UserFactory()
    with pytest.raises(SubmissionError, match="the REC file is required: REC is mandatory"):
        _submit(owner, laser, bp="localization", with_map=False, with_rec=False, given_map="own")
    submission = _submit(owner, laser, bp="localization", with_map=False, given_map="own")
    assert mandatory_measures_of(submission.bp_instance) == ("ate", "rec")
    outcome = _scored(submission)
    assert {"ate", "rpe", "rec"} <= {s.measure for s in outcome.stored}
    assert TableEntry.objects.get(submission=submission).admissible
    assert not _drop_score(submission, "rec").admissible
    with pytest.raises(SubmissionError, match="REC is mandatory"):
        submission_publish(submission=submission, user=owner)


def test_a_localization_bs_names_its_map(laser):
    with pytest.raises(SubmissionError, match="the map the robot localized in is required"):
        _submit(UserFactory(), laser, bp="localization", with_map=False)
    with pytest.raises(SubmissionError, match="item 9 is required: name the mappingGT version"):
        _submit(UserFactory(), laser, bp="localization", with_map=False, given_map="mapping-gt")


def test_the_mappinggt_as_the_map_makes_items_10_and_11_not_applicable(laser, client):
    """Features and associations sent anyway are kept but not scored: ME is not computed."""
    owner = UserFactory()
    submission = _submit(owner, laser, bp="localization", given_map="mapping-gt", version=1)
    assert submission.given_map == "mapping-gt"
    assert submission.files.filter(item="associations").exists()
    outcome = _scored(submission)
    stored = {s.measure for s in outcome.stored}
    assert {"ate", "rec"} <= stored and "me" not in stored
    assert TableEntry.objects.get(submission=submission).me_mean is None
    client.force_login(owner)
    page = client.get(reverse("submissions:detail", args=[submission.pk])).content.decode()
    assert "mappingGT: the map the robot localized in" in page
    assert page.count("not applicable: the mappingGT drawings were the map") == 3


def test_a_localization_bs_with_its_own_map_has_me_computed(laser):
    owner = UserFactory()
    submission = _submit(owner, laser, bp="localization", given_map="own")
    assert "me" in {s.measure for s in _scored(submission).stored}


def test_the_mappinggt_cannot_be_the_map_where_there_is_none(laser):
    _drop_office_corners()
    with pytest.raises(SubmissionError, match="has no mappingGT corner list: the map must be"):
        _submit(UserFactory(), laser, bp="localization", with_map=False, given_map="mapping-gt")


def test_only_a_bp_solved_in_a_given_map_names_one(laser):
    with pytest.raises(SubmissionError, match="Mapping is not solved in a given map"):
        _submit(UserFactory(), laser, bp="mapping", given_map="own")
    with pytest.raises(SubmissionError, match="unknown map 'drawings'"):
        _submit(UserFactory(), laser, bp="localization", given_map="drawings")
