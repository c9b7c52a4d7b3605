"""The BS page (submissions/views/page.py): items, scores, plots, downloads, visibility."""

from __future__ import annotations

import csv
import io
import re
import shutil
import subprocess

import numpy as np
import pytest
from django.contrib.auth import get_user_model
from django.db import transaction
from django.test import override_settings
from django.urls import reverse
from django.utils.html import escape

from catalog.models import BPInstance
from groundtruth.models import GroundTruthKind, GroundTruthVersion
from groundtruth.selectors import version_parse
from portal.demo import demo_benchmark_seed, demo_solutions
from scoring.charts import MAX_POINTS, break_gaps, every
from scoring.engine import readers
from scoring.engine.align import fit_corners
from scoring.models import Score
from scoring.selectors import score_arrays
from scoring.services import submission_score
from submissions.models import DATA_ITEMS, Item, Status, Submission
from submissions.presenters.values import value_of
from submissions.services import (
    Details,
    RunUpload,
    Upload,
    submission_create,
    submission_create_complete,
)
from tests.factories import ReviewerFactory, UserFactory
from tests.uploads import tar_gz

pytestmark = pytest.mark.django_db

DATASET = "DemoOffice_2026-01-05a"


@pytest.fixture(scope="module")
def page_media(tmp_path_factory):
    """One media folder for the module: the demo's ground truth and the scored BS's files."""
    media = tmp_path_factory.mktemp("page-media")
    with override_settings(MEDIA_ROOT=media):
        yield media


@pytest.fixture(scope="module")
def world(page_media, django_db_setup, django_db_blocker) -> dict[str, int]:
    """The demo benchmark and an owner's scored laser BS, made once for the module (seeding
    and scoring are most of a test's time) inside a transaction rolled back at its end; each
    test runs in a savepoint of it, so what one test changes the next does not see."""
    with django_db_blocker.unblock(), transaction.atomic():
        demo_benchmark_seed()
        owner = UserFactory()
        laser = _laser()
        submission = submission_create_complete(
            owner=owner, details=_details(laser), files=_uploads(laser), runs=_runs(laser)
        )
        submission_score(submission_id=submission.pk)
        yield {"owner": owner.pk, "scored": submission.pk}
        transaction.set_rollback(True)


@pytest.fixture
def media_root(page_media, settings):
    settings.MEDIA_ROOT = page_media
    return page_media


@pytest.fixture
def seeded(world) -> None:
    """The demo benchmark (in the module's transaction)."""


@pytest.fixture
def owner(world):
    return get_user_model().objects.get(pk=world["owner"])


def _laser():
    return next(s for s in demo_solutions(dataset_key=DATASET) if s.key == "demo-laser-slam")


@pytest.fixture
def laser():
    return _laser()


def _details(solution, **changes) -> Details:
    instance = BPInstance.objects.get(bp__key=solution.bp_key, dataset__key=DATASET)
    corners = GroundTruthVersion.objects.filter(
        series__kind=GroundTruthKind.CORNERS, series__location=instance.dataset.location
    ).get()
    values = {
        "bp_instance": instance,
        "title": solution.title,
        "authors": [solution.authors, "A. N. Other"],
        "corresponding_name": "Ada Author",
        "corresponding_email": "ada@example.org",
        "faculty_name": "Prof. Faculty",
        "faculty_email": "faculty@example.org",
        "sensor_streams": list(solution.sensor_streams),
        "scale_known": solution.scale_known,
        "features_derived": True,
        "trajectory_interpolated": True,
        "rt_source": solution.rt_source.value,
        "rt_value": (solution.rt.x, solution.rt.y, solution.rt.theta),
        "mapping_gt_version": corners.number,
    }
    values.update(changes)
    return Details(**values)


def _uploads(solution) -> dict[str, Upload]:
    documents = solution.documents
    return {
        Item.ALGORITHM: Upload("algorithm.md", documents[5]),
        Item.FULL_OUTPUT: Upload("output.tar.gz", tar_gz()),
        Item.OUTPUT_FORMAT: Upload("format.md", documents[8]),
        Item.FEATURES: Upload("features.txt", solution.features),
        Item.ASSOCIATIONS: Upload("associations.txt", solution.associations),
        Item.FEATURE_PROCEDURE: Upload("features.md", documents[12]),
        Item.TRAJECTORY: Upload("trajectory.csv", solution.trajectory),
        Item.INTERPOLATION: Upload("interpolation.md", documents[14]),
        Item.RT_EXPLANATION: Upload("rt.md", documents[15]),
        Item.REC: Upload("rec.txt", solution.rec),
        Item.SLE_ALGORITHM: Upload("sle.md", solution.localization_algorithm.encode()),
    }


def _runs(solution) -> list[RunUpload]:
    return [
        RunUpload(run.dataset_key, run.kidnap_timestamp, Upload(f"run{i:02d}.csv", run.trajectory))
        for i, run in enumerate(solution.localization_runs, start=1)
    ]


@pytest.fixture
def queued(seeded, owner, laser) -> Submission:
    return submission_create_complete(
        owner=owner, details=_details(laser), files=_uploads(laser), runs=_runs(laser)
    )


@pytest.fixture
def scored(world, owner) -> Submission:
    """`owner`'s laser BS, scored (a fresh instance of the module's row for each test)."""
    submission = Submission.objects.get(pk=world["scored"])
    assert submission.status == Status.SCORED, submission.failure
    return submission


def _page(client, submission):
    return client.get(submission.get_absolute_url())


def _publish(submission):
    from submissions.services import submission_publish

    return submission_publish(submission=submission, user=submission.owner)


# --------------------------------------------------------------------------------------------
# What the page shows


def test_the_page_shows_the_15_items(client, scored, laser):
    client.force_login(scored.owner)
    response = _page(client, scored)
    assert response.status_code == 200
    html = response.content.decode()
    assert scored.title in html
    assert "RAWSEEDS Benchmark Portal demo generator, A. N. Other" in html
    assert "ada@example.org" in html and "faculty@example.org" in html
    assert scored.bp_instance.get_absolute_url() in html
    for item, upload in _uploads(laser).items():
        assert reverse("submissions:download", args=[scored.pk, item]) in html
        assert upload.name in html
    assert "not provided (optional)" in html  # item 6
    assert scored.mapping_gt_version.get_absolute_url() in html  # item 9
    assert "RT source: submitted value" in html
    assert f"x = {laser.rt.x:.6g} m" in html
    assert "scale known" in html
    # Item 4's sensor streams: the row names each stream the BS used, and only those.
    used = list(scored.sensor_streams.all())
    assert {stream.key for stream in used} == set(laser.sensor_streams) != set()
    shown = re.search(r"<td>Sensor streams used</td><td>(.*?)</td>", html).group(1)
    assert shown == ", ".join(escape(stream.name) for stream in used)
    for run in scored.localization_runs.all():
        assert reverse("submissions:run_download", args=[scored.pk, run.pk]) in html
        assert run.original_name in html


def test_conditional_items_are_marked_not_applicable(client, seeded, owner, laser):
    files = _uploads(laser)
    for item in (Item.FEATURES, Item.ASSOCIATIONS, Item.FEATURE_PROCEDURE, Item.INTERPOLATION):
        files.pop(item)
    submission = submission_create_complete(
        owner=owner,
        details=_details(
            laser, features_derived=False, trajectory_interpolated=False, mapping_gt_version=None
        ),
        files=files,
        runs=_runs(laser),
    )
    client.force_login(owner)
    html = _page(client, submission).content.decode()
    assert "not applicable: the output is corner-based" in html  # item 12
    assert "not applicable: the poses were not interpolated" in html  # item 14
    assert html.count("not applicable: the BS gives no map (no ME)") == 3  # items 9, 10, 11


def test_the_page_shows_every_score_as_stored(client, scored):
    client.force_login(scored.owner)
    html = _page(client, scored).content.decode()
    scores = {s.measure: s for s in Score.objects.filter(submission=scored)}
    assert set(scores) == {"ate", "rpe", "me", "sle", "rec"}
    ate = scores["ate"].summary
    for key in ("mean", "std", "ci3_low", "ci3_high", "rmse", "median", "max"):
        assert value_of(ate["translation"][key]).text in html
        assert repr(ate["translation"][key]) in html  # the exact value, in the title
    assert value_of(ate["translation"]["ci_mean_low"]).text in html
    assert f">{ate['translation']['n']}<" in html
    assert value_of(ate["rotation"]["mean"]).text in html
    assert value_of(ate["coverage"]["share"] * 100).text in html
    rpe = scores["rpe"].summary
    assert value_of(rpe["translation"]["mean_sq"]).text in html
    assert value_of(rpe["rotation"]["mean_abs"]).text in html
    me = scores["me"].summary
    assert value_of(me["normalized"]["mean"]).text in html
    assert f">{me['pairs']}<" in html
    sle = scores["sle"].summary
    assert value_of(sle["translation"]["mean"]).text in html
    assert value_of(sle["runs_share"] * 100).text in html
    for run in sle["runs"]:
        assert value_of(run["translation_mean"]).text in html
    rec = scores["rec"].summary
    for key in ("total_s", "realtime_factor", "growth_exponent"):
        assert value_of(rec[key]).text in html
    assert rec["shape"] in html
    for score in scores.values():
        assert f'id="score-{score.pk}"' in html
        assert score.engine_version in html
        for version in score.gt_versions.all():
            assert version.get_absolute_url() in html
    assert html.count('class="badge headline"') == 5


def test_the_page_shows_the_alignment_of_a_fitted_rt(client, seeded, owner, laser):
    submission = submission_create_complete(
        owner=owner,
        details=_details(laser, rt_source="fit-trajectory", rt_value=None),
        files=_uploads(laser),
    )
    submission_score(submission_id=submission.pk)
    client.force_login(owner)
    html = _page(client, submission).content.decode()
    alignment = Score.objects.get(submission=submission, measure="ate").summary["alignment"]
    assert value_of(alignment["residual_rmse"]).text in html
    assert value_of(alignment["mirrored_residual_rmse"]).text in html
    assert "mirrored fit (y → −y)" in html


def test_a_mirrored_trajectory_is_flagged(client, seeded, owner, laser):
    trajectory = readers.read_estimate(laser.trajectory, name="trajectory.csv")
    mirrored = np.column_stack(
        [trajectory.t, trajectory.xy[:, 0], -trajectory.xy[:, 1], -trajectory.theta]
    )
    out = io.StringIO()
    np.savetxt(out, mirrored, fmt=["%.6f", "%.6f", "%.6f", "%.6f"], delimiter=", ")
    files = _uploads(laser)
    files[Item.TRAJECTORY] = Upload("mirrored.csv", out.getvalue().encode())
    submission = submission_create_complete(
        owner=owner,
        details=_details(laser, rt_source="fit-trajectory", rt_value=None),
        files=files,
    )
    submission_score(submission_id=submission.pk)
    summary = Score.objects.get(submission=submission, measure="ate").summary
    assert summary["alignment"]["mirrored_better"]
    client.force_login(owner)
    html = _page(client, submission).content.decode()
    assert "mirrored: the fit of the mirrored trajectory is far better" in html


def test_the_page_shows_the_corner_fit_of_an_rt_fitted_to_the_corners(client, seeded, owner, laser):
    submission = submission_create_complete(
        owner=owner,
        details=_details(laser, rt_source="fit-corners", rt_value=None),
        files=_uploads(laser),
    )
    submission_score(submission_id=submission.pk)
    corners = version_parse(submission.mapping_gt_version)
    fit = fit_corners(
        readers.read_landmarks(laser.features),
        corners,
        readers.read_associations(laser.associations),
    )
    client.force_login(owner)
    html = _page(client, submission).content.decode()
    assert "RT fit to the mappingGT corners" in html
    assert value_of(fit.rmse).text in html and value_of(fit.mirrored_rmse).text in html
    assert "none: RT from fit of the features to the mappingGT corners" in html
    ate = Score.objects.get(submission=submission, measure="ate")
    assert submission.mapping_gt_version.get_absolute_url() in html
    assert set(ate.gt_versions.values_list("series__kind", flat=True)) == {"pose", "corners"}


def test_the_page_has_one_div_per_plot(client, scored):
    client.force_login(scored.owner)
    html = _page(client, scored).content.decode()
    ids = {s.measure: s.pk for s in Score.objects.filter(submission=scored)}
    expected = [
        f"chart-ate-{ids['ate']}-trajectory",
        f"chart-ate-{ids['ate']}-errors",
        f"chart-rpe-{ids['rpe']}-errors",
        f"chart-me-{ids['me']}-histogram",
        f"chart-me-{ids['me']}-map",
        f"chart-sle-{ids['sle']}-runs",
        f"chart-rec-{ids['rec']}-curve",
    ]
    for div_id in expected:
        assert f'id="{div_id}" class="plotly-graph-div"' in html
    assert html.count('class="plotly-graph-div"') == len(expected)
    assert reverse("submissions:plotly_js") + "?v=" in html
    assert 'src="http' not in html and 'src="//' not in html  # no CDN: the machine is offline


def test_the_plots_keep_at_most_max_points_per_line():
    t = np.arange(123_457, dtype=float)
    kept = t[every(len(t))]
    assert len(kept) <= MAX_POINTS and kept[0] == 0 and kept[1] - kept[0] == 25
    assert len(t[:10][every(10)]) == 10
    times = np.array([0.0, 1.0, 2.0, 3.0, 50.0, 51.0])
    broken, values = break_gaps(times, times * 2)
    assert np.isnan(broken[4]) and np.isnan(values[4]) and len(broken) == 7


def test_plotly_js_is_served_locally(client):
    response = client.get(reverse("submissions:plotly_js"))
    assert response.status_code == 200
    assert response["Content-Type"].startswith("application/javascript")
    assert "max-age" in response["Cache-Control"]
    head = b"".join(response.streaming_content)[:2000]
    assert b"plotly.js" in head


def test_the_page_shows_the_per_measure_problems_and_the_failure(client, scored):
    Submission.objects.filter(pk=scored.pk).update(failure="ME: corners 1 and 2 coincide")
    client.force_login(scored.owner)
    html = _page(client, scored).content.decode()
    assert "Some measures could not be computed" in html
    assert "ME: corners 1 and 2 coincide" in html
    Submission.objects.filter(pk=scored.pk).update(
        status=Status.FAILED, failure="ATE: no ground-truth timestamp falls inside"
    )
    html = _page(client, scored).content.decode()
    assert "Why scoring failed" in html
    assert "ATE: no ground-truth timestamp falls inside" in html


def test_scores_are_grouped_by_measure_headline_first_then_other_sources(client, scored):
    ate = Score.objects.get(submission=scored, measure="ate")
    secondary = Score.objects.create(
        submission=scored,
        measure="ate",
        gt_source="extended",
        gt_key="x",
        engine_version=ate.engine_version,
        headline=False,
        summary=ate.summary,
    )
    client.force_login(scored.owner)
    html = _page(client, scored).content.decode()
    section = html[html.index('id="measure-ate"') : html.index('id="measure-rpe"')]
    # The headline first though the other source's score is newer.
    assert section.index(f'id="score-{ate.pk}"') < section.index(f'id="score-{secondary.pk}"')
    assert "also against GT-extended" in section and "secondary" not in section
    assert section.count('class="badge headline"') == 1


def test_the_page_takes_a_bounded_number_of_queries(client, scored, django_assert_max_num_queries):
    client.force_login(scored.owner)
    _page(client, scored)  # warm the parsed poseGT cache
    with django_assert_max_num_queries(20):
        assert _page(client, scored).status_code == 200


# --------------------------------------------------------------------------------------------
# Downloads


def test_item_downloads_are_attachments_with_the_uploaded_bytes(client, scored, laser):
    client.force_login(scored.owner)
    for item, upload in _uploads(laser).items():
        response = client.get(reverse("submissions:download", args=[scored.pk, item]))
        assert response.status_code == 200
        assert response["X-Content-Type-Options"] == "nosniff"
        assert response["Content-Disposition"] == f'attachment; filename="{upload.name}"'
        stored = scored.files.get(item=item)
        expected = "text/plain; charset=utf-8" if item in DATA_ITEMS else stored.content_type
        assert response["Content-Type"] == expected
        assert b"".join(response.streaming_content) == upload.content


def test_run_downloads_are_attachments_with_the_uploaded_bytes(client, scored, laser):
    client.force_login(scored.owner)
    uploads = {run.kidnap: run.upload for run in _runs(laser)}
    for run in scored.localization_runs.all():
        response = client.get(reverse("submissions:run_download", args=[scored.pk, run.pk]))
        assert response.status_code == 200
        assert response["X-Content-Type-Options"] == "nosniff"
        assert response["Content-Type"] == "text/plain; charset=utf-8"
        upload = uploads[run.kidnap]
        assert response["Content-Disposition"] == f'attachment; filename="{upload.name}"'
        assert b"".join(response.streaming_content) == upload.content


def test_a_missing_item_or_run_is_404(client, scored):
    client.force_login(scored.owner)
    assert (
        client.get(reverse("submissions:download", args=[scored.pk, "source_code"])).status_code
        == 404
    )
    assert (
        client.get(reverse("submissions:run_download", args=[scored.pk, 999_999])).status_code
        == 404
    )


CSV_HEADERS = {
    "ate": ["timestamp", "d_j", "rotation_error"],
    "rpe": ["t1", "t2", "translation_error", "rotation_error"],
    "me": ["gt_id_a", "gt_id_b", "d_gt", "d", "normalized"],
    "sle": ["run", "timestamp", "d", "rotation_error"],
    "rec": ["timestamp", "running_time", "fitted"],
}
CSV_ARRAYS = {
    "ate": ["t", "errors", "rotation_errors"],
    "rpe": ["t1", "t2", "translation_errors", "rotation_errors"],
    "me": ["gt_a", "gt_b", "d_gt", "d", "normalized"],
    "sle": ["run", "t", "errors", "rotation_errors"],
    "rec": ["t", "running_time", "fitted"],
}


def test_score_csv_gives_the_stored_arrays(client, scored):
    client.force_login(scored.owner)
    for score in Score.objects.filter(submission=scored):
        response = client.get(reverse("submissions:score_csv", args=[scored.pk, score.pk]))
        assert response.status_code == 200
        assert response["Content-Type"] == "text/csv; charset=utf-8"
        assert response["Content-Disposition"].startswith("attachment; filename=")
        assert response["X-Content-Type-Options"] == "nosniff"
        text = response.content.decode()
        header = next(csv.reader(io.StringIO(text)))
        assert header == CSV_HEADERS[score.measure]
        values = np.loadtxt(io.StringIO(text), delimiter=",", skiprows=1, ndmin=2)
        arrays = score_arrays(score)
        for column, key in enumerate(CSV_ARRAYS[score.measure]):
            expected = np.asarray(arrays[key], dtype=float)
            if key == "run":
                expected = expected + 1  # numbered as in the page's runs table
            is_time = key in ("t", "t1", "t2")
            np.testing.assert_allclose(
                values[:, column],
                expected,
                rtol=0 if is_time else 1e-10,
                atol=1e-6 if is_time else 0,
            )


def test_score_csv_of_another_bs_is_404(client, scored, seeded, owner, laser):
    other = submission_create_complete(owner=owner, details=_details(laser), files=_uploads(laser))
    score = Score.objects.filter(submission=scored).first()
    client.force_login(owner)
    assert (
        client.get(reverse("submissions:score_csv", args=[other.pk, score.pk])).status_code == 404
    )


# --------------------------------------------------------------------------------------------
# Who sees what


def test_an_unpublished_bs_is_404_for_anonymous_and_other_users_200_once_published(client, scored):
    urls = [
        scored.get_absolute_url(),
        reverse("submissions:status", args=[scored.pk]),
        reverse("submissions:download", args=[scored.pk, Item.TRAJECTORY]),
        reverse("submissions:run_download", args=[scored.pk, scored.localization_runs.first().pk]),
        reverse("submissions:score_csv", args=[scored.pk, scored.scores.first().pk]),
    ]
    other = UserFactory()
    for url in urls:
        assert client.get(url).status_code == 404
    client.force_login(other)
    for url in urls:
        assert client.get(url).status_code == 404
    _publish(scored)
    for url in urls:
        assert client.get(url).status_code == 200
    client.logout()
    for url in urls:
        assert client.get(url).status_code == 200


def test_reviewers_see_a_hidden_bs_but_cannot_publish_it(client, scored):
    reviewer = ReviewerFactory()
    client.force_login(reviewer)
    html = _page(client, scored).content.decode()
    assert scored.title in html
    assert "Publish in the score table" not in html
    response = client.post(reverse("submissions:publish", args=[scored.pk]))
    assert response.status_code == 403
    scored.refresh_from_db()
    assert not scored.published


def test_a_draft_is_404_for_everyone_but_its_owner(client, seeded, owner, laser):
    draft = submission_create(owner=owner, details=_details(laser))
    assert draft.status == Status.DRAFT
    assert client.get(draft.get_absolute_url()).status_code == 404
    for user in (UserFactory(), ReviewerFactory()):
        client.force_login(user)
        assert client.get(draft.get_absolute_url()).status_code == 404
    client.force_login(owner)
    response = client.get(draft.get_absolute_url())
    assert response.status_code == 200
    assert "A draft: only you can see it." in response.content.decode()


# --------------------------------------------------------------------------------------------
# Publish and hide


def test_the_owner_publishes_and_hides(client, scored):
    client.force_login(scored.owner)
    html = _page(client, scored).content.decode()
    assert reverse("submissions:publish", args=[scored.pk]) in html
    assert 'name="csrfmiddlewaretoken"' in html
    response = client.post(reverse("submissions:publish", args=[scored.pk]), follow=True)
    assert response.redirect_chain[-1][0] == scored.get_absolute_url()
    assert "Published" in response.content.decode()
    scored.refresh_from_db()
    assert scored.published
    assert reverse("submissions:hide", args=[scored.pk]) in response.content.decode()
    response = client.post(reverse("submissions:hide", args=[scored.pk]), follow=True)
    assert "Hidden" in response.content.decode()
    scored.refresh_from_db()
    assert not scored.published


def test_publishing_without_ate_is_refused_with_the_reason(client, scored):
    Score.objects.filter(submission=scored, measure="ate").delete()
    client.force_login(scored.owner)
    response = client.post(reverse("submissions:publish", args=[scored.pk]), follow=True)
    html = response.content.decode()
    assert "Publishing was refused: not admissible: ATE is mandatory (D4.1)" in html
    assert "it has no score" in html
    scored.refresh_from_db()
    assert not scored.published


def test_publishing_a_bs_that_is_not_scored_is_refused(client, queued):
    client.force_login(queued.owner)
    response = client.post(reverse("submissions:publish", args=[queued.pk]), follow=True)
    assert "only a scored BS can be published; this one is queued" in response.content.decode()


def test_publish_and_hide_take_post_and_a_login(client, scored):
    for name in ("publish", "hide"):
        url = reverse(f"submissions:{name}", args=[scored.pk])
        response = client.post(url)
        assert response.status_code == 302 and "/accounts/login/" in response["Location"]
        client.force_login(scored.owner)
        assert client.get(url).status_code == 405
        client.logout()


def test_another_user_cannot_publish_a_bs_they_cannot_see(client, scored):
    client.force_login(UserFactory())
    assert client.post(reverse("submissions:publish", args=[scored.pk])).status_code == 404


# --------------------------------------------------------------------------------------------
# Progress


def test_the_page_polls_the_status_while_the_bs_is_queued(client, queued):
    client.force_login(queued.owner)
    html = _page(client, queued).content.decode()
    status_url = reverse("submissions:status", args=[queued.pk])
    assert f'hx-get="{status_url}"' in html
    assert 'hx-trigger="every 2s"' in html
    assert "js/htmx.min.js" in html
    response = client.get(status_url, HTTP_HX_REQUEST="true")
    assert response.status_code == 200
    assert "HX-Refresh" not in response
    assert "queued" in response.content.decode()
    assert 'hx-trigger="every 2s"' in response.content.decode()


def test_the_status_partial_shows_the_measure_and_attempts(client, queued):
    Submission.objects.filter(pk=queued.pk).update(
        status=Status.SCORING, current_measure="rpe", attempts=2
    )
    client.force_login(queued.owner)
    html = client.get(reverse("submissions:status", args=[queued.pk])).content.decode()
    assert "RPE" in html and "attempt 2 of" in html


def test_the_status_partial_asks_for_a_reload_once_the_state_is_final(client, queued):
    client.force_login(queued.owner)
    submission_score(submission_id=queued.pk)
    response = client.get(reverse("submissions:status", args=[queued.pk]), HTTP_HX_REQUEST="true")
    assert response["HX-Refresh"] == "true"
    assert "hx-trigger" not in response.content.decode()
    html = _page(client, queued).content.decode()
    assert "hx-trigger" not in html and "js/htmx.min.js" not in html


def _status_text(client, submission) -> str:
    html = client.get(reverse("submissions:status", args=[submission.pk])).content.decode()
    return " ".join(re.sub(r"<[^>]+>", " ", html).split())


def test_the_status_line_names_the_state_once(client, scored):
    # The badge says "scored" / "failed": the words after it must not say it again.
    client.force_login(scored.owner)
    text = _status_text(client, scored)
    assert text.startswith("scored on 20"), text
    assert "scored scored" not in text
    Submission.objects.filter(pk=scored.pk).update(status=Status.FAILED, failure="ATE: no")
    text = _status_text(client, scored)
    assert text.startswith("failed"), text
    assert "scoring failed" not in text and "failed failed" not in text


# --------------------------------------------------------------------------------------------
# Citations (issue #16): a published BS's "cite this" block


def _cite_block(html: str) -> str:
    match = re.search(r'<section class="citation" id="cite">(.*?)</section>', html, re.S)
    assert match, "no citation block"
    return match.group(1)


def test_a_published_bs_is_cited_with_its_authors_instance_and_the_versions_behind_its_scores(
    client, scored
):
    from scoring.engine import ENGINE_VERSION
    from scoring.engine.latex import latex_text
    from scoring.selectors import current_scores, submission_scores

    assert 'id="cite"' not in _page(client.__class__(), scored).content.decode()  # 404 page
    client.force_login(scored.owner)
    assert 'id="cite"' not in _page(client, scored).content.decode()  # not published yet
    scored = _publish(scored)
    client.logout()
    block = _cite_block(_page(client, scored).content.decode())
    url = "http://testserver" + scored.get_absolute_url()
    current = current_scores(submission_scores(scored)).values()
    labels = sorted({str(v) for score in current for v in score.gt_versions.all()})
    assert labels, "the scored BS has GT versions behind its scores"
    bibtex = re.search(r'<pre id="cite-bibtex">(.*?)</pre>', block, re.S).group(1)
    assert bibtex.startswith(f"@misc{{rawseeds-bs{scored.pk},")
    assert f"author       = {{{scored.authors[0]} and A. N. Other}}" in bibtex
    assert f"title        = {{{{{latex_text(scored.title)}}}}}" in bibtex
    assert f"url          = {{{url}}}" in bibtex
    assert latex_text(str(scored.bp_instance)) in bibtex
    assert latex_text(f"engine {ENGINE_VERSION} against " + "; ".join(labels)) in bibtex
    text = re.search(r'<p id="cite-text">(.*?)</p>', block, re.S).group(1)
    assert text.startswith(escape(f"{scored.authors[0]}, A. N. Other ({scored.published_at.year}"))
    assert text.endswith(url)


def test_the_citation_names_the_portals_public_address_when_it_is_set(client, scored, settings):
    settings.PORTAL_URL = "https://rawseeds.example.org/"
    _publish(scored)
    block = _cite_block(_page(client, scored).content.decode())
    assert "https://rawseeds.example.org" + scored.get_absolute_url() in block
    assert "testserver" not in block


@pytest.mark.skipif(shutil.which("bibtex") is None, reason="bibtex is not installed")
def test_a_hostile_title_and_authors_give_an_entry_bibtex_reads_without_a_warning(scored, tmp_path):
    from scoring.selectors import submission_scores
    from submissions.presenters.citation import citation_of

    scored.title = "SLAM {with} 100% of $cores & #tags_{x}^~ \\ end"
    scored.authors = ["Jörg Müller", "Smith and Sons", "Ōno, Taro"]
    scored.published_at = scored.submitted_at
    citation = citation_of(
        submission=scored, scores=submission_scores(scored), url="https://x.org/solutions/1/"
    )
    (tmp_path / "bs.bib").write_text(citation.bibtex, encoding="ascii")
    (tmp_path / "paper.aux").write_text(
        f"\\citation{{{citation.key}}}\n\\bibstyle{{plain}}\n\\bibdata{{bs}}\n"
    )
    result = subprocess.run(
        ["bibtex", "paper"], cwd=tmp_path, capture_output=True, text=True, timeout=30
    )
    assert result.returncode == 0, result.stdout
    assert "Warning" not in result.stdout and "error" not in result.stdout.lower()
    bbl = (tmp_path / "paper.bbl").read_text()
    # three authors, not four: "Smith and Sons" is one
    assert 'M{\\"u}ller' in bbl or 'M\\"{u}ller' in bbl
    assert "Smith and Sons" in bbl and bbl.count(" and ") == 2
