"""A new measure is one module: a toy measure registered here (no migration, no edit anywhere
else) is scored by the real pipeline and shows in the score table (page, selector, sorting,
bests), on the BS page (its stats, its CSV), in the API and in the three exports; once
unregistered, everything is as before. And the registry holds D4.1's five, in its order."""

from __future__ import annotations

import csv
import io
import json
import re
from functools import partial

import numpy as np
import plotly.graph_objects as go
import pytest
from django.urls import reverse

from catalog.models import BPInstance, Location
from groundtruth.models import GroundTruthKind
from groundtruth.services import ground_truth_series_get_or_create
from portal.demo import demo_benchmark_seed, demo_solutions
from scoring import measures
from scoring.charts import Chart, figure_html
from scoring.engine.stats import stats
from scoring.material import submission_material
from scoring.measures.base import (
    ChartInput,
    CsvColumn,
    MeasureColumn,
    MeasureSpec,
    StatsBlock,
    stats_vector,
)
from scoring.measures.run import Computed, MeasureRun
from scoring.models import Score, TableEntry
from scoring.numbers import figure_latex, figure_text
from scoring.score_table import columns_for, csv_header, score_table
from scoring.services import submission_score
from submissions.models import Status
from submissions.services import Details, Upload, submission_create_complete, submission_publish
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db
DATASET = "DemoOffice_2026-01-05a"
TOY = "plen"


# --------------------------------------------------------------------------------------------
# The toy: the estimate's path length over the headline poseGT's, and its steps


def _score_path_length(run: MeasureRun) -> None:
    source = run.truth.headline_source
    if source is None:
        return
    version = run.truth.pose_versions[source]
    run.store(TOY, source, [version], compute=partial(_compute_path_length, run, source))


def _compute_path_length(run: MeasureRun, source: str) -> Computed:
    estimate = run.material.trajectory
    steps = np.linalg.norm(np.diff(estimate.xy, axis=0), axis=1)
    truth = np.linalg.norm(np.diff(run.truth.pose(source).xy, axis=0), axis=1)
    summary = {"ratio": float(steps.sum() / truth.sum()), "steps": stats(steps).to_dict()}
    return summary, {"t": estimate.t[1:], "steps": steps}


def _steps_chart(chart_input: ChartInput) -> list[Chart]:
    arrays = chart_input.arrays
    figure = go.Figure(go.Scatter(x=arrays["t"], y=arrays["steps"], mode="lines"))
    return [Chart("Steps", figure_html(figure, f"{chart_input.div_key}-steps"))]


TOY_SPEC = MeasureSpec(
    key=TOY,
    label="PLR",
    name="Path Length Ratio",
    score=_score_path_length,
    figures=lambda summary: {"plen_ratio": summary["ratio"]},
    vectors=lambda summary: {"plen": stats_vector(summary["steps"])},
    columns=(MeasureColumn("plen_ratio", "Path length ratio", "", 3, "PLR", vector="plen"),),
    stats_blocks=(StatsBlock("steps", "step length", "m"),),
    csv_columns=(CsvColumn("timestamp", "t", "%.6f"), CsvColumn("step", "steps", "%.12g")),
    charts=_steps_chart,
)


@pytest.fixture
def toy():
    measures.register(TOY_SPEC)
    yield TOY_SPEC
    if TOY in measures.keys():
        measures.unregister(TOY)


@pytest.fixture(autouse=True)
def media(settings, tmp_path):
    settings.MEDIA_ROOT = tmp_path / "media"


@pytest.fixture
def demo():
    demo_benchmark_seed()
    return {s.kind.value: s for s in demo_solutions(dataset_key=DATASET)}


def _scored(owner, solution):
    """A BS of a demo solution, submitted, scored by the worker's service, published."""
    files = {item: Upload(name, content) for item, (name, content) in solution.uploads().items()}
    files.pop("sle_algorithm", None)
    corners = ground_truth_series_get_or_create(
        kind=GroundTruthKind.CORNERS, location=Location.objects.get(key="demo-office")
    ).versions.get(number=1)
    details = Details(
        bp_instance=BPInstance.objects.get(bp__key=solution.bp_key, dataset__key=DATASET),
        title=solution.title,
        authors=["A. Author"],
        corresponding_name="A. Author",
        corresponding_email="author@example.org",
        sensor_streams=list(solution.sensor_streams),
        scale_known=solution.scale_known,
        rt_source=solution.rt_source.value,
        rt_value=(solution.rt.x, solution.rt.y, solution.rt.theta)
        if solution.scale_known
        else None,
        mapping_gt_version=corners.number if "features" in files else None,
        features_derived="feature_procedure" in files,
        trajectory_interpolated="interpolation" in files,
    )
    submission = submission_create_complete(owner=owner, details=details, files=files)
    submission_score(submission_id=submission.pk)
    submission.refresh_from_db()
    assert submission.status == Status.SCORED, submission.failure
    return submission_publish(submission=submission, user=owner)


def _ratio(submission) -> float:
    score = Score.objects.get(submission=submission, measure=TOY)
    assert score.ok, score.error
    return score.summary["ratio"]


def _row_order(html: str) -> list[int]:
    return [int(pk) for pk in re.findall(r'<tr id="bs-(\d+)"', html)]


# --------------------------------------------------------------------------------------------


def test_the_registry_is_d41s_five_in_order_with_ate_and_rec_mandatory():
    assert measures.keys() == ("ate", "rpe", "me", "sle", "rec")
    assert measures.mandatory() == ("ate", "rec")
    assert [spec.label for spec in measures.registered()] == ["ATE", "RPE", "ME", "SLE", "REC"]
    with pytest.raises(ValueError, match="registered already"):
        measures.register(measures.get("ate"))
    with pytest.raises(measures.UnknownMeasure):
        measures.get(TOY)


def test_a_registered_measure_is_scored_and_shown_everywhere(toy, demo, client):
    owner = UserFactory()
    laser = _scored(owner, demo["laser-slam"])
    dead = _scored(owner, demo["dead-reckoning"])
    ratios = {laser.pk: _ratio(laser), dead.pk: _ratio(dead)}
    assert ratios[laser.pk] != ratios[dead.pk]
    _shows_in_the_table(client, laser, ratios)
    _shows_in_the_exports(client, ratios)
    _shows_on_the_bs_page(client, laser)
    body = client.get(f"/api/v1/solutions/{laser.pk}/").json()
    assert list(body["scores"]) == ["ate", "rpe", "me", "rec", TOY]
    assert body["scores"][TOY]["ratio"] == ratios[laser.pk]


def _shows_in_the_table(client, laser, ratios: dict[int, float]) -> None:
    """The row, the selector (sorted on in SQL both ways, the bests) and the page."""
    lowest = min(ratios, key=ratios.get)
    ascending = sorted(ratios, key=ratios.get)
    entry = TableEntry.objects.get(submission=laser)
    assert entry.figures["plen_ratio"] == ratios[laser.pk]
    assert entry.vectors["plen"][0] == pytest.approx(
        Score.objects.get(submission=laser, measure=TOY).summary["steps"]["mean"]
    )
    table = score_table(user=None, sort="plen_ratio")
    assert [row.submission_id for row in table.rows] == ascending
    assert {row.submission_id: row.figures["plen_ratio"] for row in table.rows} == ratios
    assert table.overall.best["plen_ratio"].submission_id == lowest
    descending = score_table(user=None, sort="-plen_ratio")
    assert [row.submission_id for row in descending.rows] == ascending[::-1]
    grouped = score_table(user=None, group_by=["dataset"], sort="plen_ratio")
    assert grouped.groups[0].best["plen_ratio"].submission_id == lowest

    page = client.get(reverse("scoring:table") + "?sort=-plen_ratio").content.decode()
    assert "Path length ratio" in page
    assert _row_order(page) == ascending[::-1]
    for pk, ratio in ratios.items():
        cell = rf'data-column="plen_ratio"><details><summary>{re.escape(figure_text(ratio))}'
        assert re.search(rf'<tr id="bs-{pk}".*?{cell}', page, re.S)


def _shows_in_the_exports(client, ratios: dict[int, float]) -> None:
    url = reverse("scoring:table")
    records = list(csv.DictReader(io.StringIO(client.get(url + "?format=csv").getvalue().decode())))
    assert {int(r["submission_id"]): float(r["plen_ratio"]) for r in records} == ratios
    assert all(r["plen_ratio_std"] != "" for r in records)
    document = json.loads(client.get(url + "?format=json&sort=plen_ratio").getvalue())
    assert [row["plen_ratio"] for row in document["rows"]] == sorted(ratios.values())
    column = next(c for c in document["columns"] if c["key"] == "plen_ratio")
    assert column["label"] == "Path length ratio" and column["lower_is_better"] is True
    latex = client.get(url + "?format=latex&sort=plen_ratio").getvalue().decode()
    assert "PLR" in latex.split(r"\midrule")[0]
    assert rf"\textbf{{{figure_latex(min(ratios.values()))}}}" in latex


def _shows_on_the_bs_page(client, laser) -> None:
    """The measure's group, its stats block, its per-item CSV."""
    detail = client.get(reverse("submissions:detail", args=[laser.pk])).content.decode()
    assert 'id="measure-plen"' in detail and "Path Length Ratio" in detail
    assert "step length" in detail
    toy_score = Score.objects.get(submission=laser, measure=TOY)
    steps_csv = client.get(reverse("submissions:score_csv", args=[laser.pk, toy_score.pk]))
    lines = steps_csv.content.decode().splitlines()
    assert lines[0] == "timestamp,step"
    # A step per pose after the first.
    assert len(lines) == len(submission_material(laser).trajectory.t)


@pytest.fixture
def built_in_columns():
    """The columns and CSV header before the toy is registered."""
    return [c.key for c in columns_for()], csv_header()


def test_unregistering_a_measure_leaves_everything_as_before(built_in_columns, toy, demo, client):
    columns, header = built_in_columns
    assert [c.key for c in columns_for()] != columns and "plen_ratio" in csv_header()
    owner = UserFactory()
    with_toy = _scored(owner, demo["laser-slam"])
    measures.unregister(TOY)

    assert measures.keys() == ("ate", "rpe", "me", "sle", "rec")
    assert [c.key for c in columns_for()] == columns and csv_header() == header
    without = _scored(owner, demo["laser-slam"])
    assert not Score.objects.filter(submission=without, measure=TOY).exists()
    assert "plen_ratio" not in TableEntry.objects.get(submission=without).figures
    page = client.get(reverse("scoring:table")).content.decode()
    assert "Path length ratio" not in page and set(_row_order(page)) == {with_toy.pk, without.pk}
    # The score stored while it was registered stays, and the BS page leaves it out.
    assert Score.objects.filter(submission=with_toy, measure=TOY).exists()
    detail = client.get(reverse("submissions:detail", args=[with_toy.pk]))
    assert detail.status_code == 200 and 'id="measure-plen"' not in detail.content.decode()
