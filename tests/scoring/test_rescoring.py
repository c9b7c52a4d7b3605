"""Re-scoring after a ground-truth amendment, on a real worker and in-process."""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np
import pytest
from django.core import mail

from catalog.models import Location
from groundtruth.models import GroundTruthKind, GroundTruthSeries
from groundtruth.selectors import version_content
from portal.demo import demo_benchmark_seed, demo_solutions_seed
from scoring.engine import readers
from scoring.engine.data import Landmarks
from scoring.engine.maps import corners_text
from scoring.models import RescoringStatus, Score, TableEntry
from scoring.rescoring import (
    affected_submissions,
    rescoring_progress,
    rescoring_run_entry,
)
from submissions.models import Item, Submission
from tests.factories import ground_truth_amend_and_rescore
from tests.workers import ROOT, wait_for

OFFICE = "demo-office"


def _corner_series() -> GroundTruthSeries:
    return GroundTruthSeries.objects.get(
        kind=GroundTruthKind.CORNERS, location=Location.objects.get(key=OFFICE)
    )


def _associated(submission: Submission) -> set[int]:
    record = submission.files.get(item=Item.ASSOCIATIONS)
    with record.file.open("rb") as stored:
        return set(readers.read_associations(stored.read(), name="a").gt_ids.tolist())


def _moved(content: bytes, corner: int, dx: float) -> bytes:
    corners = readers.read_landmarks(content, name="c")
    xy = np.array(corners.xy)
    xy[np.asarray(corners.ids) == str(corner), 0] += dx
    return corners_text(Landmarks(ids=corners.ids, xy=xy)).encode()


def _me_cli(corners: bytes, submission: Submission, tmp_path) -> dict:
    paths = {}
    for name, content in (("corners", corners),):
        paths[name] = tmp_path / f"{name}.txt"
        paths[name].write_bytes(content)
    for item in (Item.FEATURES, Item.ASSOCIATIONS):
        with submission.files.get(item=item).file.open("rb") as stored:
            paths[item] = tmp_path / f"{submission.pk}-{item}.txt"
            paths[item].write_bytes(stored.read())
    out = subprocess.run(
        [
            sys.executable,
            "-m",
            "scoring",
            "me",
            "--corners",
            str(paths["corners"]),
            "--features",
            str(paths[Item.FEATURES]),
            "--associations",
            str(paths[Item.ASSOCIATIONS]),
        ]
        + ([] if submission.scale_known else ["--unknown-scale"]),
        cwd=ROOT,
        capture_output=True,
        text=True,
        check=True,
    )
    return json.loads(out.stdout)


def _office_bss() -> list[Submission]:
    return list(
        Submission.objects.filter(bp_instance__dataset__location__key=OFFICE).order_by("pk")
    )


def _pick_corner(bss: list[Submission]) -> tuple[int, list[Submission], list[Submission]]:
    """A corner some office BSs associate and others do not (both groups non-empty)."""
    sets = {bs.pk: _associated(bs) for bs in bss}
    for corner in sorted(set().union(*sets.values())):
        using = [bs for bs in bss if corner in sets[bs.pk]]
        if 0 < len(using) < len(bss):
            return corner, using, [bs for bs in bss if corner not in sets[bs.pk]]
    raise AssertionError("every corner is used by every BS: the demo cannot show the difference")


def _me_value(bs: Submission, version) -> float:
    score = Score.objects.filter(submission=bs, measure="me", gt_versions=version).get()
    return score.summary["normalized"]["mean"]


@pytest.mark.django_db(transaction=True, serialized_rollback=True)
def test_moving_one_corner_by_1_m_changes_exactly_the_me_of_the_bss_using_it(
    start_worker, shared_media, tmp_path
):
    demo_benchmark_seed()
    demo_solutions_seed()
    bss = _office_bss()
    corner, using, others = _pick_corner(bss)
    series = _corner_series()
    v1 = series.versions.get(number=1)
    ate_before = {bs.pk: bs.scores.filter(measure="ate").count() for bs in bss}
    start_worker()
    v2_content = _moved(version_content(v1), corner, 1.0)
    amendment, rescoring = ground_truth_amend_and_rescore(
        series=series,
        content=v2_content,
        file_name="office-v2.txt",
        author=None,
        justification=f"corner {corner} is 1 m further east on the as-built drawing",
    )
    assert rescoring.total == len(bss)
    wait_for(
        lambda: rescoring_progress(rescoring)["finished"],
        timeout=120,
        what="the re-scoring to finish",
    )
    progress = rescoring_progress(rescoring)
    assert progress["failed"] == 0 and progress["done"] == len(bss)
    v2 = amendment.version
    for bs in using:
        expected = _me_cli(v2_content, bs, tmp_path)
        assert _me_value(bs, v2) == pytest.approx(expected["normalized"]["mean"], abs=1e-12)
        assert _me_value(bs, v2) != pytest.approx(_me_value(bs, v1), abs=1e-9)
    for bs in others:
        assert _me_value(bs, v2) == pytest.approx(_me_value(bs, v1), abs=1e-12)
    for bs in bss:
        # ATE of these BSs does not depend on the corners: nothing new was scored.
        assert bs.scores.filter(measure="ate").count() == ate_before[bs.pk]
        entry = TableEntry.objects.get(pk=bs.pk)
        assert not entry.rescoring
        assert str(v2) in entry.gt_versions and str(v1) not in entry.gt_versions
    summary = {e.submission_id: e for e in rescoring.entries.all()}
    for bs in using:
        assert summary[bs.pk].before["me_mean"] != pytest.approx(summary[bs.pk].after["me_mean"])


@pytest.mark.django_db(transaction=True, serialized_rollback=True)
def test_two_amendments_back_to_back_end_on_the_newest_with_nothing_scored_twice(
    start_worker, shared_media
):
    demo_benchmark_seed()
    demo_solutions_seed()
    bss = _office_bss()
    corner, _, _ = _pick_corner(bss)
    series = _corner_series()
    v1 = series.versions.get(number=1)
    start_worker()
    start_worker()  # two workers: entries are taken in parallel
    v2_content = _moved(version_content(v1), corner, 0.5)
    _, first = ground_truth_amend_and_rescore(
        series=series,
        content=v2_content,
        file_name="v2.txt",
        author=None,
        justification="a",
    )
    v3, second = ground_truth_amend_and_rescore(
        series=series,
        content=_moved(v2_content, corner, 0.5),
        file_name="v3.txt",
        author=None,
        justification="b",
    )
    for rescoring in (first, second):
        wait_for(
            lambda r=rescoring: rescoring_progress(r)["finished"],
            timeout=180,
            what="both re-scorings to finish",
        )
    for bs in bss:
        keys = list(bs.scores.values_list("measure", "gt_source", "gt_key", "engine_version"))
        assert len(keys) == len(set(keys)), "a BS was scored twice against the same versions"
        assert bs.scores.filter(measure="me", gt_versions=v3.version).count() == 1
        assert str(v3.version) in TableEntry.objects.get(pk=bs.pk).gt_versions


@pytest.mark.django_db
def test_affected_bss_and_the_authors_email(settings, tmp_path, django_capture_on_commit_callbacks):
    settings.MEDIA_ROOT = tmp_path / "media"
    demo_benchmark_seed()
    demo_solutions_seed()
    owner = Submission.objects.first().owner
    owner.email = "author@example.org"
    owner.save()
    series = _corner_series()
    v1 = series.versions.get(number=1)
    bss = _office_bss()
    corner, using, _ = _pick_corner(bss)
    with django_capture_on_commit_callbacks(execute=False):
        _, rescoring = ground_truth_amend_and_rescore(
            series=series,
            content=_moved(version_content(v1), corner, 2.0),
            file_name="v2.txt",
            author=None,
            justification="moved",
        )
    assert set(affected_submissions(rescoring.version)) == set(bss)  # campus BSs unaffected
    assert TableEntry.objects.filter(pk__in=[b.pk for b in bss], rescoring=True).count() == len(bss)
    entry = rescoring.entries.get(submission=using[0])
    with django_capture_on_commit_callbacks(execute=True):
        rescoring_run_entry(entry_id=entry.pk)
    entry.refresh_from_db()
    assert entry.status == RescoringStatus.DONE
    assert rescoring_run_entry(entry_id=entry.pk) is None  # done: a second run is a no-op
    assert len(mail.outbox) == 1
    body = mail.outbox[0].body
    assert "Before: ate_mean" in body and "After:  ate_mean" in body
    assert f"{entry.before['me_mean']:.6g}" in body and f"{entry.after['me_mean']:.6g}" in body


@pytest.mark.django_db
def test_the_progress_page_shows_counts_and_before_after_for_curators_only(
    client, settings, tmp_path, django_capture_on_commit_callbacks
):
    from django.urls import reverse

    from tests.factories import CuratorFactory, UserFactory

    settings.MEDIA_ROOT = tmp_path / "media"
    demo_benchmark_seed()
    demo_solutions_seed()
    series = _corner_series()
    bss = _office_bss()
    corner, using, _ = _pick_corner(bss)
    with django_capture_on_commit_callbacks(execute=False):
        amendment, rescoring = ground_truth_amend_and_rescore(
            series=series,
            content=_moved(version_content(series.versions.get(number=1)), corner, 1.0),
            file_name="v2.txt",
            author=None,
            justification="moved",
        )
    url = reverse("groundtruth:rescoring", args=[series.pk, 2])
    client.force_login(UserFactory())
    assert client.get(url).status_code == 403
    client.force_login(CuratorFactory())
    page = client.get(url).content.decode()
    assert f"0 / {len(bss)}</strong> re-scored" in page and "updating" in page
    for entry in rescoring.entries.all():
        rescoring_run_entry(entry_id=entry.pk)
    partial = client.get(url, HTTP_HX_REQUEST="true")
    assert partial["HX-Refresh"] == "true"
    page = client.get(url).content.decode()
    assert f"{len(bss)} / {len(bss)}</strong> re-scored" in page and "finished" in page
    changed = rescoring.entries.get(submission=using[0])
    assert f"{changed.after['me_mean']:.6f}" in page
    assert url in client.get(amendment.version.get_absolute_url()).content.decode()


@pytest.mark.django_db
def test_rescoring_one_bs_costs_a_bounded_number_of_queries(
    settings, tmp_path, django_capture_on_commit_callbacks, django_assert_max_num_queries
):
    settings.MEDIA_ROOT = tmp_path / "media"
    demo_benchmark_seed()
    demo_solutions_seed()
    series = _corner_series()
    corner, using, _ = _pick_corner(_office_bss())
    with django_capture_on_commit_callbacks(execute=False):
        _, rescoring = ground_truth_amend_and_rescore(
            series=series,
            content=_moved(version_content(series.versions.get(number=1)), corner, 1.0),
            file_name="v2.txt",
            author=None,
            justification="moved",
        )
    entry = rescoring.entries.get(submission=using[0])
    # 68 when measured (its ME against the new corners; its ATE, RPE and REC found stored).
    with django_assert_max_num_queries(80):
        rescoring_run_entry(entry_id=entry.pk)
    entry.refresh_from_db()
    assert entry.status == RescoringStatus.DONE
