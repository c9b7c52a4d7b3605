"""A Benchmark Solution submitted through the browser form, in real headless Chromium.

The first test does what a researcher does: signs up, fills the six steps of the form with the
demo laser SLAM's files, submits, watches the BS page until it reads "scored" (a real Celery
worker scores it) and sees the plots; the page is kept as `test-artifacts/bs-page.png`. The
scores stored, and shown, equal `python -m scoring` run on the same files.
The second test uploads a broken trajectory and sees the engine's `file:line: reason` next to
the field, with nothing stored.
"""

from __future__ import annotations

import io
import json
import re
import subprocess
import sys
import time
import zipfile
from pathlib import Path

import pytest
from playwright.sync_api import Page, expect

from catalog.models import BPInstance
from groundtruth.models import GroundTruthKind, GroundTruthSeries
from groundtruth.selectors import series_current_version, version_content
from portal.demo import demo_benchmark_seed, demo_solutions
from scoring.models import Score
from submissions.models import Item, RTSource, Status, Submission, SubmissionFile
from submissions.presenters.values import value_of
from tests.browser.journeys import draw_charts

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)

DEMO_DATASET = "DemoOffice_2026-01-05a"
PASSWORD = "Corridor-Kidnap-2026!"
STEP_TIMEOUT_MS = 20_000
SCORED_TIMEOUT_MS = 120_000
REPO = Path(__file__).resolve().parents[2]
PLOTS = 7  # ATE: trajectory and errors; RPE; ME: histogram and map; SLE; REC


# --------------------------------------------------------------------------------------------
# Helpers


def _cli(*args: str) -> dict:
    out = subprocess.run(
        [sys.executable, "-m", "scoring", *args],
        cwd=REPO,
        capture_output=True,
        text=True,
        check=True,
        timeout=60,
    )
    return json.loads(out.stdout)


def _write(folder: Path, name: str, content: bytes) -> str:
    path = folder / name
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(content)
    return str(path)


def _sle_zip(solution) -> bytes:
    """The runs laid out as the SLE step documents: `<dataset key>/<kidnap timestamp>.csv`."""
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for run in solution.localization_runs:
            archive.writestr(f"{run.dataset_key}/{run.kidnap_timestamp:.6f}.csv", run.trajectory)
    return buffer.getvalue()


def _sign_up(page: Page, base_url: str, username: str) -> None:
    page.goto(base_url + "/")
    page.get_by_role("link", name="Sign up").click()
    page.fill("#id_username", username)
    page.fill("#id_email", f"{username}@example.org")
    page.fill("#id_password1", PASSWORD)
    page.fill("#id_password2", PASSWORD)
    page.get_by_role("button", name="Create account").click()
    expect(page.locator("header .who")).to_have_text(username)


def _fill_details(page: Page, *, instance: BPInstance, title: str, streams) -> None:
    page.get_by_role("link", name="Submit a BS").click()
    expect(page).to_have_url(re.compile(r"/solutions/new/$"))
    page.fill("#id_title", title)
    page.fill("#id_authors", "A. Researcher\nB. Researcher")
    page.fill("#id_corresponding_name", "A. Researcher")
    expect(page.locator("#id_corresponding_email")).not_to_have_value("")  # from the account
    page.select_option("#id_bp_instance", value=str(instance.pk))
    for stream in streams:
        page.check(f"input[name=sensor_streams][value={stream}]")


def _save(page: Page, button: str, next_step: str) -> None:
    page.get_by_role("button", name=button).click()
    expect(page).to_have_url(re.compile(rf"/edit/{next_step}/$"))
    expect(page.locator("#refused")).to_have_count(0)
    expect(page.locator(".errorlist")).to_have_count(0)


def _approx_equal(stored: dict, expected: dict, keys) -> None:
    for key in keys:
        assert stored[key] == pytest.approx(expected[key]), key


# --------------------------------------------------------------------------------------------
# The whole flow


def test_sign_up_submit_the_demo_laser_slam_and_see_it_scored_with_plots(
    page: Page, live_server, start_worker, tmp_path, artifacts
):
    page.set_default_timeout(STEP_TIMEOUT_MS)
    demo_benchmark_seed()
    start_worker()
    solution = next(
        s for s in demo_solutions(dataset_key=DEMO_DATASET) if s.key == "demo-laser-slam"
    )
    assert solution.rt_source.value == RTSource.VALUE and solution.scale_known
    uploads = {
        item: _write(tmp_path / "upload", name, content)
        for item, (name, content) in solution.uploads().items()
    }
    sle_zip = _write(tmp_path / "upload", "sle-runs.zip", _sle_zip(solution))
    instance = BPInstance.objects.get(bp__key=solution.bp_key, dataset__key=DEMO_DATASET)
    title = "Laser SLAM submitted in a browser"

    _sign_up(page, live_server.url, "browser-researcher")
    _fill_details(page, instance=instance, title=title, streams=solution.sensor_streams)
    _save(page, "Save and continue", "method")

    # Items 5, 7, 8, 15; the RT as a submitted value; scale known; interpolated (item 14).
    page.set_input_files("#id_algorithm", uploads["algorithm"])
    page.set_input_files("#id_full_output", uploads["full_output"])
    page.set_input_files("#id_output_format", uploads["output_format"])
    page.check("#id_scale_known")
    assert "interpolation" in uploads  # the demo says how it interpolated: item 14 is asked
    page.check("#id_trajectory_interpolated")
    page.check(f"input[name=rt_source][value={RTSource.VALUE}]")
    page.fill("#id_rt_x", repr(solution.rt.x))
    page.fill("#id_rt_y", repr(solution.rt.y))
    page.fill("#id_rt_theta", repr(solution.rt.theta))
    page.set_input_files("#id_rt_explanation", uploads["rt_explanation"])
    _save(page, "Save and continue", "map")

    # Item 9 (version 1), 10, 11; the demo gives item 12, so the features were derived, and
    # item 12 is asked once that is saved.
    page.select_option("#id_mapping_gt_version", value="1")
    page.set_input_files("#id_features", uploads["features"])
    page.set_input_files("#id_associations", uploads["associations"])
    assert "feature_procedure" in uploads
    expect(page.locator("#item12-not-asked")).to_be_visible()
    page.check("#id_features_derived")
    _save(page, "Save draft", "map")
    expect(page.locator("#stored-features")).to_contain_text("features.txt")
    page.set_input_files("#id_feature_procedure", uploads["feature_procedure"])
    _save(page, "Save and continue", "trajectory")

    page.set_input_files("#id_trajectory", uploads["trajectory"])
    page.set_input_files("#id_rec", uploads["rec"])
    page.set_input_files("#id_interpolation", uploads["interpolation"])
    _save(page, "Save and continue", "sle")

    page.set_input_files("#id_sle_algorithm", uploads["sle_algorithm"])
    page.set_input_files("#id_sle_archive", sle_zip)
    _save(page, "Save and continue", "review")

    expect(page.locator("#complete")).to_be_visible()
    expect(page.locator("#step-review")).to_have_attribute("data-state", "ready")
    runs = len(solution.localization_runs)
    expect(page.locator("#review-sle_runs")).to_contain_text(f"{runs} of {runs} expected")
    page.get_by_role("button", name="Submit", exact=True).click()

    # The BS page polls its status block and reloads itself once the state is final.
    expect(page).to_have_url(re.compile(r"/solutions/\d+/$"))
    started = time.monotonic()
    expect(page.locator("#bs-status .state")).to_have_text(
        Status.SCORED.label, timeout=SCORED_TIMEOUT_MS
    )
    plots = page.locator("div.chart .js-plotly-plot")
    expect(page.locator("div.chart div[id^=chart-]")).to_have_count(PLOTS)
    assert draw_charts(page) == []  # each drawn by plotly.js once scrolled into view
    expect(plots).to_have_count(PLOTS, timeout=STEP_TIMEOUT_MS)
    expect(page.locator("div.chart div[id^=chart-]")).to_have_count(PLOTS)
    expect(page.locator("div.chart .plot-container")).to_have_count(PLOTS)
    print(f"scored and drawn {time.monotonic() - started:.1f} s after submitting")
    page.screenshot(path=str(artifacts / "bs-page.png"), full_page=True)

    submission = Submission.objects.get(owner__username="browser-researcher", title=title)
    assert submission.status == Status.SCORED, submission.failure
    assert page.url.endswith(submission.get_absolute_url())
    given = {Item(item) for item in submission.files.values_list("item", flat=True)}
    assert given == {Item(item) for item in uploads}
    assert submission.localization_runs.count() == runs
    scores = {s.measure: s for s in Score.objects.filter(submission=submission, headline=True)}
    assert set(scores) == {"ate", "rpe", "me", "sle", "rec"}
    assert all(score.ok for score in scores.values()), {m: s.error for m, s in scores.items()}

    # The same files through `python -m scoring`: the stored trajectory, the stored poseGT and
    # relations (the current versions), the RT as typed into the form.
    stored = submission.files.get(item=Item.TRAJECTORY)
    with stored.file.storage.open(stored.file.name, "rb") as handle:
        trajectory = handle.read()
    assert trajectory == solution.trajectory
    est = _write(tmp_path / "cli", "trajectory.csv", trajectory)

    def current(kind: str) -> str:
        series = GroundTruthSeries.objects.get(kind=kind, dataset__key=DEMO_DATASET)
        version = series_current_version(series)
        return _write(tmp_path / "cli", version.original_name, version_content(version))

    rt = f"{solution.rt.x!r},{solution.rt.y!r},{solution.rt.theta!r}"
    ate = _cli("ate", "--gt", current(GroundTruthKind.POSE), "--est", est, "--rt", rt)
    rpe = _cli("rpe", "--est", est, "--relations", current(GroundTruthKind.RELATIONS))
    ate_summary = scores["ate"].summary
    for part in ("translation", "rotation"):
        _approx_equal(ate_summary[part], ate[part], ate[part].keys())
        _approx_equal(scores["rpe"].summary[part], rpe[part], rpe[part].keys())
    assert ate_summary["rt"] == pytest.approx(ate["rt"])
    assert scores["rpe"].summary["relations_used"] == rpe["relations_used"]

    # The page shows the ATE and RPE means as page.py formats them (`value_of`: 4 significant
    # digits), with the exact stored value in the title.
    for measure, result in (("ate", ate), ("rpe", rpe)):
        row = page.locator(f"#score-{scores[measure].pk} table.stats tbody tr").first
        mean = row.locator("td").nth(1)  # label, mean, std, ...
        expect(mean).to_have_text(value_of(result["translation"]["mean"]).text)
        exact = float(mean.get_attribute("title"))
        assert exact == pytest.approx(result["translation"]["mean"])


# --------------------------------------------------------------------------------------------
# A refused file


def test_a_bad_trajectory_shows_file_line_reason_next_to_the_field_and_is_not_stored(
    page: Page, live_server, shared_media, tmp_path
):
    page.set_default_timeout(STEP_TIMEOUT_MS)
    instance = BPInstance.objects.get(bp__key="laser", dataset__key="Bicocca_2009-02-25b")
    _sign_up(page, live_server.url, "browser-typo")
    _fill_details(page, instance=instance, title="A typo", streams=("laser", "odometry"))
    _save(page, "Save and continue", "method")
    page.locator("#step-trajectory a").click()
    expect(page).to_have_url(re.compile(r"/edit/trajectory/$"))

    bad = _write(tmp_path, "name.csv", b"1.0, 0, 0, 0\n2.0, 1, 0, 0\n3.0, abc, 0, 0\n")
    page.set_input_files("#id_trajectory", bad)
    page.get_by_role("button", name="Save draft").click()

    expect(page.locator("#refused")).to_be_visible()
    expect(page.locator("#field-trajectory #id_trajectory_error")).to_have_text(
        "name.csv:3: field 2 is not a number: 'abc' (the x column)"
    )
    expect(page.locator("#field-trajectory")).to_have_class(re.compile(r"\bhas-error\b"))
    expect(page.locator("#stored-trajectory")).to_have_count(0)
    submission = Submission.objects.get(owner__username="browser-typo")
    assert submission.status == Status.DRAFT
    assert not SubmissionFile.objects.filter(submission=submission, item=Item.TRAJECTORY).exists()
