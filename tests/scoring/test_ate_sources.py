"""Every poseGT source in the score table, the compare page and the exports: `?source=` picks
the ATE column's source (default: each dataset's headline), the header names it, sorting,
bests and exports follow it; the CSV has the D4.1 vectors; LaTeX writes tiny and huge figures
as the page does. On rows made directly (factories_table) and on the real GraphSLAM BS."""

from __future__ import annotations

import csv
import io
import json
import re

import pytest
from django.urls import reverse

from scoring.numbers import figure_latex, figure_text
from scoring.score_table import (
    EXPORT_MAX_ROWS,
    TableParamError,
    csv_header,
    score_table,
    table_csv,
    table_latex,
    table_params_from_query,
)
from tests.bicocca import ATE_EXTENDED_M, ATE_GROUNDTRUTH_M, BICOCCA, graphslam_scored
from tests.factories import UserFactory
from tests.scoring.factories_table import scored_bs

pytestmark = pytest.mark.django_db

TABLE = "/table/"
DATASET = "Bicocca_2009-02-25a"  # poseGT sources: GROUNDTRUTH (headline), GT-extended


def whole(**kwargs):
    return score_table(user=None, page=1, page_size=EXPORT_MAX_ROWS, **kwargs)


@pytest.fixture
def three():
    """a: best against GROUNDTRUTH, b: best against GT-extended, c: no GT-extended ATE."""
    return {
        "a": scored_bs(title="a", dataset=DATASET, ate_mean=0.1, ate_extended=0.9).submission_id,
        "b": scored_bs(title="b", dataset=DATASET, ate_mean=0.5, ate_extended=0.2).submission_id,
        "c": scored_bs(title="c", dataset=DATASET, ate_mean=0.3).submission_id,
    }


def _header(html: str) -> str:
    """The text of the ATE column's header (its link)."""
    match = re.search(r'<a href="\?[^"]*sort=-?ate_mean[^"]*">(ATE mean.*?)</a>', html)
    assert match, "no ATE header"
    return " ".join(re.sub(r"<[^>]+>", "", match.group(1)).split())


# --------------------------------------------------------------------------------------------
# The read


def test_the_ate_column_follows_the_chosen_source_in_figures_sort_and_bests(three):
    headline = whole()
    assert [r.title for r in headline.rows] == ["a", "c", "b"]
    assert [r.figures["ate_mean"] for r in headline.rows] == [0.1, 0.3, 0.5]
    assert {r.ate_source for r in headline.rows} == {"groundtruth"}
    assert headline.overall.best["ate_mean"].submission_id == three["a"]

    extended = whole(source="extended")
    assert [r.title for r in extended.rows] == ["b", "a", "c"]  # missing last
    assert [r.figures["ate_mean"] for r in extended.rows] == [0.2, 0.9, None]
    assert {r.ate_source for r in extended.rows} == {"extended"}
    assert extended.overall.best["ate_mean"].submission_id == three["b"]
    assert extended.overall.best["ate_mean"].value == 0.2
    descending = whole(source="extended", sort="-ate_mean")
    assert [r.title for r in descending.rows] == ["a", "b", "c"]
    # Every source's figure travels with the row whatever the view's.
    assert extended.rows[0].ate_by_source == {"groundtruth": 0.5, "gps": None, "extended": 0.2}


def test_grouped_bests_follow_the_source(three):
    scored_bs(title="d", dataset="Bicocca_2009-02-25b", ate_mean=0.05, ate_extended=0.6)
    table = whole(source="extended", group_by=["dataset"])
    best = {g.key: g.best["ate_mean"].title for g in table.groups}
    assert best == {DATASET: "b", "Bicocca_2009-02-25b": "d"}


def test_an_unknown_source_is_refused_by_name():
    with pytest.raises(TableParamError, match="no poseGT source 'laser'; known: groundtruth"):
        table_params_from_query({"source": "laser"})


# --------------------------------------------------------------------------------------------
# The page


def test_the_page_names_the_source_in_the_header_and_keeps_it_in_every_link(client, three):
    default = client.get(TABLE).content.decode()
    assert _header(default) == "ATE mean (m) vs GROUNDTRUTH"
    assert '<option value="extended">GT-extended</option>' in default

    # Grouped by BP: the dataset column (the compare link) stays in the rows.
    response = client.get(TABLE, {"source": "extended", "group": "bp"})
    html = response.content.decode()
    assert _header(html) == "ATE mean (m) vs GT-extended"
    assert '<option value="extended" selected>GT-extended</option>' in html
    cell = re.search(rf'<tr id="bs-{three["b"]}".*?</tr>', html, re.S).group(0)
    assert 'title="ATE mean against GT-extended: 0.2 m' in cell
    # Sort links, exports and the compare links keep the source.
    links = re.findall(r'href="(\?[^"]*)"', html)
    assert links and all("source=extended" in link for link in links)
    assert f"?bs={three['b']}&amp;source=extended" in html


def test_a_mixed_view_says_headline_and_each_cell_its_source(client):
    scored_bs(title="indoor", dataset=DATASET, ate_mean=0.1)
    scored_bs(title="outdoor", dataset="Bovisa_2008-10-04", ate_mean=2.0)
    html = client.get(TABLE).content.decode()
    assert _header(html) == "ATE mean (m) vs headline poseGT"
    assert 'title="ATE mean against RTK-GPS: 2.0 m' in html
    assert 'title="ATE mean against GROUNDTRUTH: 0.1 m' in html


def test_a_bad_source_on_the_page_is_a_400(client):
    response = client.get(TABLE, {"source": "nonsense"})
    assert response.status_code == 400
    assert "no poseGT source" in response.content.decode()


# --------------------------------------------------------------------------------------------
# Exports


def test_csv_has_the_d41_vectors_and_every_source(client, three):
    text = client.get(TABLE, {"format": "csv", "source": "extended"}).getvalue().decode()
    rows = list(csv.DictReader(io.StringIO(text)))
    assert list(rows[0]) == list(csv_header())
    for name in (
        "ate_mean_std",
        "ate_mean_ci3_low",
        "ate_mean_ci3_high",
        "me_mean_std",
        "rpe_translation_ci3_high",
        "sle_mean_ci3_low",
        "rec_total_s",
        "rec_growth_exponent",
        "ate_source",
        "ate_groundtruth",
        "ate_extended",
    ):
        assert name in rows[0]
    b = next(row for row in rows if row["title"] == "b")
    # The factory's vector: std = mean / 2, mean ∓ 3 std; the view's source in ate_mean.
    assert (b["ate_mean"], b["ate_mean_std"]) == ("0.2", "0.1")
    assert float(b["ate_mean_ci3_low"]) == pytest.approx(-0.1)
    assert float(b["ate_mean_ci3_high"]) == pytest.approx(0.5)
    assert (b["ate_source"], b["ate_groundtruth"], b["ate_extended"]) == ("extended", "0.5", "0.2")
    assert b["rec_total_s"] == "50.0" and b["rec_growth_exponent"] == "1.0"
    c = next(row for row in rows if row["title"] == "c")
    assert c["ate_mean"] == c["ate_mean_std"] == c["ate_extended"] == ""
    headline = list(csv.DictReader(io.StringIO(table_csv(whole()))))
    assert {row["ate_source"] for row in headline} == {"groundtruth"}
    assert next(r for r in headline if r["title"] == "b")["ate_mean"] == "0.5"


def test_json_export_says_the_source(client, three):
    document = json.loads(client.get(TABLE, {"format": "json", "source": "extended"}).getvalue())
    assert document["view"]["source"] == "extended"
    column = next(c for c in document["columns"] if c["key"] == "ate_mean")
    assert column["label"] == "ATE mean vs GT-extended" and column["vector"] == "ate_extended"
    b = next(row for row in document["rows"] if row["title"] == "b")
    assert b["ate_mean"] == 0.2 and b["vectors"]["ate_extended"][0] == 0.2
    assert b["ate_by_source"] == {"groundtruth": 0.5, "gps": None, "extended": 0.2}


@pytest.mark.parametrize(
    ("value", "text", "latex"),
    [
        (1.24e-07, "1.24e-07", r"$1.24\times10^{-7}$"),
        (-3.5e-09, "-3.5e-09", r"$-3.5\times10^{-9}$"),
        (0.38581, "0.3858", "0.3858"),
        (-0.0123, "-0.0123", "$-$0.0123"),
        (12345.678, "12345.7", "12345.7"),
        (2.5e20, "2.5e+20", r"$2.5\times10^{20}$"),
        (-0.0, "0", "0"),
        (None, "—", "--"),
        (float("nan"), "nan", "--"),
    ],
)
def test_one_rule_writes_a_figure_on_the_page_and_in_latex(value, text, latex):
    assert figure_text(value) == text
    assert figure_latex(value) == latex


def test_latex_writes_tiny_and_huge_figures_in_scientific_notation():
    scored_bs(title="tiny", me_mean=1.24e-07, rec_realtime_factor=2.5e20, rpe_rotation=-3.1e-5)
    latex = table_latex(whole())
    line = next(line for line in latex.splitlines() if line.startswith("tiny"))
    assert r"\textbf{$1.24\times10^{-7}$}" in line  # the best (only) ME
    assert r"\textbf{$2.5\times10^{20}$}" in line
    assert r"\textbf{$-3.1\times10^{-5}$}" in line
    assert "0.0000" not in latex


def test_latex_names_the_source_in_the_header(three):
    latex = table_latex(whole(source="extended"))
    assert r"ATE [m] vs GT-extended" in latex
    assert "ATE against GT-extended poseGT" in latex
    assert r"\textbf{0.2}" in latex  # b's, the best against GT-extended


# --------------------------------------------------------------------------------------------
# The compare page


def test_the_compare_page_follows_the_source(client, three):
    url = reverse("scoring:compare", args=["laser", DATASET])
    ids = [("bs", three["a"]), ("bs", three["b"])]
    default = client.get(url, ids).content.decode()
    assert "ATE mean vs GROUNDTRUTH" in default
    assert ">headline poseGT (GROUNDTRUTH)</option>" in default
    extended = client.get(url, [*ids, ("source", "extended")]).content.decode()
    assert "ATE mean vs GT-extended" in extended
    assert '<option value="extended" selected>GT-extended</option>' in extended
    side = re.search(r"<td>ATE mean vs GT-extended \(m\)</td>(.*?)</tr>", extended, re.S).group(1)
    cells = re.findall(r'<td class="([^"]*)"[^>]*>([0-9.]+)', side)
    assert cells == [("num", "0.9"), ("num best", "0.2")]
    assert client.get(url, [*ids, ("source", "sonar")]).status_code == 400


def test_the_compare_page_shows_the_source_it_is_drawn_against_even_one_the_dataset_lacks(
    client,
):
    outdoor = "Bovisa_2008-10-04"  # GPS only: no GT-extended
    bs = scored_bs(title="outdoor", dataset=outdoor, ate_mean=2.0).submission_id
    url = reverse("scoring:compare", args=["laser", outdoor])
    html = client.get(url, {"bs": bs, "source": "extended"}).content.decode()
    assert "ATE mean vs GT-extended" in html
    assert '<option value="extended" selected>GT-extended (none on this dataset)</option>' in html
    assert " selected>" not in html.replace('value="extended" selected>', "")


# --------------------------------------------------------------------------------------------
# The real BS


def test_graphslam_laser_against_both_sources_in_table_and_compare(client, rawseeds):
    submission = graphslam_scored(rawseeds, UserFactory())
    html = client.get(TABLE, {"dataset": BICOCCA}).content.decode()
    assert _header(html) == "ATE mean (m) vs GROUNDTRUTH"
    assert f"<summary>{figure_text(ATE_GROUNDTRUTH_M)}</summary>" in html
    html = client.get(TABLE, {"dataset": BICOCCA, "source": "extended"}).content.decode()
    assert _header(html) == "ATE mean (m) vs GT-extended"
    assert f"<summary>{figure_text(ATE_EXTENDED_M)}</summary>" in html
    row = whole(source="extended").rows[0]
    assert row.figures["ate_mean"] == pytest.approx(ATE_EXTENDED_M, abs=5e-5)
    assert row.ate_by_source["groundtruth"] == pytest.approx(ATE_GROUNDTRUTH_M, abs=5e-6)
    # The row names the GT version behind each source's figure.
    assert {f"poseGT ({source}) of {BICOCCA} v1" for source in ("groundtruth", "extended")} <= set(
        row.gt_versions
    )

    url = reverse("scoring:compare", args=["laser", BICOCCA])
    page = client.get(url, {"bs": submission.pk, "source": "extended"}).content.decode()
    assert "Trajectories over the poseGT (GT-extended), after RT" in page
    assert "ATE error over time, against GT-extended" in page
    assert "poseGT GT-extended v1" in page  # the grey line's legend
