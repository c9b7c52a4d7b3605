"""ground_truth_amend: versions are numbered, immutable, justified, and diffed; a new series
is stored with its first version (ground_truth_series_store)."""

import hashlib

import pytest

from catalog.models import Dataset, Location
from groundtruth.models import GroundTruthKind, GroundTruthVersion, ImmutableVersionError
from groundtruth.selectors import version_content
from groundtruth.services import (
    GroundTruthError,
    ground_truth_amend,
    ground_truth_series_get_or_create,
    ground_truth_series_store,
)
from scoring.engine.errors import FormatError
from tests.factories import CuratorFactory

pytestmark = pytest.mark.django_db

CORNERS_V1 = b"# id x y\n1 0.0 0.0\n2 10.0 0.0\n3 10.0 5.0\n4 0.0 5.0\n"
# v2: corner 2 moves by 1 m, corner 4 is removed, corner 5 is added.
CORNERS_V2 = b"1 0.0 0.0\n2 11.0 0.0\n3 10.0 5.0\n5 5.0 5.0\n"


def _stored_files(media_root) -> list:
    return sorted(p for p in media_root.rglob("*") if p.is_file()) if media_root.exists() else []


@pytest.fixture
def corner_series():
    location = Location.objects.get(key="bicocca")
    return ground_truth_series_get_or_create(kind=GroundTruthKind.CORNERS, location=location)


def test_first_version_needs_no_justification_and_records_everything(corner_series):
    curator = CuratorFactory()
    amendment = ground_truth_amend(
        series=corner_series, content=CORNERS_V1, file_name="bicocca.txt", author=curator
    )
    version = amendment.version
    assert amendment.diff is None
    assert version.number == 1 and version.rows == 4
    assert version.sha256 == hashlib.sha256(CORNERS_V1).hexdigest()
    assert version.author == curator and version.author_name == curator.username
    assert version.original_name == "bicocca.txt"
    assert "bicocca.txt" not in version.file.name  # generated names only
    assert version_content(version) == CORNERS_V1
    assert version.summary["corners"] == 4


def test_amendment_makes_n_plus_1_keeps_n_byte_for_byte_and_diffs(corner_series, media_root):
    curator = CuratorFactory()
    v1 = ground_truth_amend(
        series=corner_series, content=CORNERS_V1, file_name="v1.txt", author=curator
    ).version
    v1_file = (media_root / v1.file.name).read_bytes()
    amendment = ground_truth_amend(
        series=corner_series,
        content=CORNERS_V2,
        file_name="v2.txt",
        author=curator,
        justification="Corner 2 is at the new wall; corner 4 was a drawing artefact.",
    )
    assert amendment.version.number == 2
    diff = amendment.diff
    assert diff["added"] == ["5"]
    assert diff["removed"] == ["4"]
    assert [m["id"] for m in diff["moved"]] == ["2"]
    assert diff["moved"][0]["distance"] == pytest.approx(1.0)
    assert diff["unchanged"] == 2
    v1.refresh_from_db()
    assert (media_root / v1.file.name).read_bytes() == v1_file == CORNERS_V1
    assert version_content(v1) == CORNERS_V1
    assert GroundTruthVersion.objects.get(pk=amendment.version.pk).diff == diff


def test_amendment_without_justification_is_refused_and_stores_nothing(corner_series, media_root):
    ground_truth_amend(series=corner_series, content=CORNERS_V1, file_name="v1.txt", author=None)
    files_before = _stored_files(media_root)
    with pytest.raises(GroundTruthError, match="needs a written justification"):
        ground_truth_amend(
            series=corner_series,
            content=CORNERS_V2,
            file_name="v2.txt",
            author=None,
            justification="   ",
        )
    assert corner_series.versions.count() == 1
    assert _stored_files(media_root) == files_before


def test_identical_file_is_refused(corner_series):
    ground_truth_amend(series=corner_series, content=CORNERS_V1, file_name="a.txt", author=None)
    with pytest.raises(GroundTruthError, match="identical to version 1"):
        ground_truth_amend(
            series=corner_series,
            content=CORNERS_V1,
            file_name="b.txt",
            author=None,
            justification="again",
        )


def test_bad_file_is_refused_with_file_and_line_and_stores_nothing(corner_series, media_root):
    with pytest.raises(FormatError) as error:
        ground_truth_amend(
            series=corner_series, content=b"1 0 0\n1 2 2\n", file_name="dup.txt", author=None
        )
    assert str(error.value) == "dup.txt:2: duplicate id 1 (first on line 1)"
    assert corner_series.versions.count() == 0
    assert _stored_files(media_root) == []


def test_versions_cannot_be_edited_or_deleted(corner_series):
    version = ground_truth_amend(
        series=corner_series, content=CORNERS_V1, file_name="v1.txt", author=None
    ).version
    version.justification = "rewritten history"
    with pytest.raises(ImmutableVersionError):
        version.save()
    with pytest.raises(ImmutableVersionError):
        version.delete()
    assert GroundTruthVersion.objects.get(pk=version.pk).justification == ""


def test_pose_diff_counts_changed_added_and_removed_poses():
    dataset = Dataset.objects.get(key="Bicocca_2009-02-26a")
    series = ground_truth_series_get_or_create(
        kind=GroundTruthKind.POSE, dataset=dataset, source="extended"
    )
    v1 = b"".join(b"%d.5, %d.0, 0.0, 0.0\n" % (t, t) for t in range(10))
    # v2: drops t=0.5, moves t=3.5 by 0.2 m and turns it by 0.1 rad, adds t=10.5.
    rows = [b"%d.5, %d.0, 0.0, 0.0\n" % (t, t) for t in range(1, 11)]
    rows[2] = b"3.5, 3.0, 0.2, 0.1\n"
    ground_truth_amend(series=series, content=v1, file_name="gt.csv", author=None)
    diff = ground_truth_amend(
        series=series,
        content=b"".join(rows),
        file_name="gt2.csv",
        author=None,
        justification="re-smoothed",
    ).diff
    assert (diff["added"], diff["removed"], diff["changed"]) == (1, 1, 1)
    assert diff["unchanged"] == 8
    assert diff["max_displacement_m"] == pytest.approx(0.2)
    assert diff["max_rotation_rad"] == pytest.approx(0.1)


def test_kidnap_and_relations_series():
    dataset = Dataset.objects.get(key="Bicocca_2009-02-26a")
    kidnaps = ground_truth_series_get_or_create(kind=GroundTruthKind.KIDNAPS, dataset=dataset)
    ground_truth_amend(series=kidnaps, content=b"100.5\n200.5\n", file_name="k.txt", author=None)
    diff = ground_truth_amend(
        series=kidnaps,
        content=b"100.5\n300.5\n",
        file_name="k2.txt",
        author=None,
        justification="200.5 starts outside the GT area",
    ).diff
    assert diff == {"kind": "kidnaps", "added": [300.5], "removed": [200.5]}
    with pytest.raises(FormatError, match="does not increase"):
        ground_truth_amend(
            series=kidnaps, content=b"5\n4\n", file_name="bad.txt", author=None, justification="x"
        )
    relations = ground_truth_series_get_or_create(kind=GroundTruthKind.RELATIONS, dataset=dataset)
    line = b"1.0 2.0 0.5 0.0 0 0 0 0.1\n"
    ground_truth_amend(series=relations, content=line, file_name="r", author=None)
    diff = ground_truth_amend(
        series=relations,
        content=line + b"2.0 3.0 0.5 0.0 0 0 0 0.0\n",
        file_name="r2",
        author=None,
        justification="one more",
    ).diff
    assert (diff["added"], diff["removed"], diff["changed"]) == (1, 0, 0)


def test_series_subject_must_match_its_kind():
    dataset = Dataset.objects.get(key="Bicocca_2009-02-26a")
    with pytest.raises(GroundTruthError):
        ground_truth_series_get_or_create(kind=GroundTruthKind.CORNERS, dataset=dataset)
    with pytest.raises(GroundTruthError):
        ground_truth_series_get_or_create(kind=GroundTruthKind.POSE, dataset=dataset, source="x")


# --------------------------------------------------------------------------------------------
# ground_truth_series_store: a new series with its first version


KIDNAPS = b"1223134400.0\n1223134500.0\n"


def _kidnap_series(dataset: Dataset):
    return dataset.gt_series.filter(kind=GroundTruthKind.KIDNAPS)


def test_a_new_series_is_stored_with_its_first_version():
    dataset = Dataset.objects.get(key="Bovisa_2008-10-06")
    assert not _kidnap_series(dataset).exists()

    amendment = ground_truth_series_store(
        kind=GroundTruthKind.KIDNAPS,
        dataset=dataset,
        content=KIDNAPS,
        file_name="kidnaps.txt",
        author=CuratorFactory(),
    )

    version = amendment.version
    assert (version.series, version.number, version.rows) == (_kidnap_series(dataset).get(), 1, 2)
    assert version_content(version) == KIDNAPS


def test_a_refused_first_file_leaves_no_series_and_no_file(media_root):
    dataset = Dataset.objects.get(key="Bovisa_2008-10-06")
    before = _stored_files(media_root)

    with pytest.raises(FormatError):
        ground_truth_series_store(
            kind=GroundTruthKind.KIDNAPS,
            dataset=dataset,
            content=b"1223134400.0\nsoon\n",
            file_name="kidnaps.txt",
            author=CuratorFactory(),
        )

    assert not _kidnap_series(dataset).exists()
    assert _stored_files(media_root) == before


def test_a_series_of_the_wrong_subject_is_refused():
    with pytest.raises(GroundTruthError, match="belongs to a location"):
        ground_truth_series_store(
            kind=GroundTruthKind.CORNERS,
            dataset=Dataset.objects.get(key="Bovisa_2008-10-06"),
            content=b"",
            file_name="corners.txt",
            author=CuratorFactory(),
        )
