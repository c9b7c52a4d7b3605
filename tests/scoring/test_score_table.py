"""The score table: grouping, sorting, filters, visibility, exports, the query bound, and the
comparison page; on rows made directly (factories_table) and on the real demo data."""

from __future__ import annotations

import csv
import io
import json
import re

import numpy as np
import pytest
from django.core.cache import cache
from django.db import connection
from django.test.utils import CaptureQueriesContext
from django.urls import reverse

from scoring.charts import MAX_COMPARE_POINTS, error_figure, trajectory_figure
from scoring.engine import ENGINE_VERSION
from scoring.engine.latex import latex_text
from scoring.models import TableEntry
from scoring.score_table import (
    EXPORT_MAX_ROWS,
    GROUP_FIELDS,
    TableParamError,
    TableParams,
    columns_for,
    csv_header,
    figure_columns_for,
    row_json,
    score_table,
    table_csv,
    table_json,
    table_latex,
    table_params_from_query,
)
from scoring.views.cells import row_view
from scoring.views.compare import Compared
from tests.factories import CuratorFactory, ReviewerFactory, UserFactory
from tests.scoring.factories_table import many_scored, scored_bs

pytestmark = pytest.mark.django_db

TABLE = "/table/"
# Queries of one table page whatever its rows: catalog choices (4), the groups' aggregates,
# the best entries (window), the page's rows, the sensor options, plus session, user and
# role look-ups of a logged-in reviewer, and whether a signed-in user sees only the public
# rows (then the cached public table is theirs).
MAX_QUERIES = 14


def ids(table) -> list[int]:
    return [row.submission_id for row in table.rows]


def titles(table) -> list[str]:
    return [row.title for row in table.rows]


def whole(user=None, **kwargs):
    return score_table(user=user, page=1, page_size=EXPORT_MAX_ROWS, **kwargs)


# --------------------------------------------------------------------------------------------
# Sorting


def test_the_default_sort_is_ate_ascending_with_missing_last():
    scored_bs(title="b", ate_mean=0.3)
    scored_bs(title="none", ate_mean=None, admissible=False)
    scored_bs(title="a", ate_mean=0.1)
    scored_bs(title="c", ate_mean=0.2)
    assert titles(whole()) == ["a", "c", "b", "none"]


@pytest.mark.parametrize("column", [c.key for c in figure_columns_for() if c.key != "me_mean"])
@pytest.mark.parametrize("descending", [False, True])
def test_missing_figures_sort_last_in_both_directions(column, descending):
    for title, value in (("mid", 0.2), ("gap1", None), ("low", 0.1), ("gap2", None), ("hi", 0.3)):
        scored_bs(title=title, **{column: value})
    table = whole(sort=("-" if descending else "") + column)
    expected = ["hi", "mid", "low"] if descending else ["low", "mid", "hi"]
    assert titles(table)[:3] == expected
    assert sorted(titles(table)[3:]) == ["gap1", "gap2"]
    assert all(row.figures[column] is None for row in table.rows[3:])


@pytest.mark.parametrize("descending", [False, True])
def test_me_sorts_on_its_absolute_mean_with_missing_last(descending):
    for title, value in (
        ("minus-big", -0.5),
        ("gap", None),
        ("plus-small", 0.01),
        ("minus-small", -0.02),
        ("plus-big", 0.3),
    ):
        scored_bs(title=title, me_mean=value)
    table = whole(sort="-me_mean" if descending else "me_mean")
    expected = ["plus-small", "minus-small", "plus-big", "minus-big"]
    assert titles(table) == (expected[::-1] if descending else expected) + ["gap"]


@pytest.mark.parametrize("descending", [False, True])
def test_empty_text_and_dates_sort_last_too(descending):
    scored_bs(title="shape-none", rec_realtime_factor=None, admissible=False)
    scored_bs(title="linear", rec_shape="linear")
    scored_bs(title="super", rec_shape="super-linear")
    prefix = "-" if descending else ""
    assert titles(whole(sort=prefix + "rec_shape"))[-1] == "shape-none"
    scored_bs(title="no-gt", gt_versions=[])
    assert titles(whole(sort=prefix + "gt_versions"))[-1] == "no-gt"
    undated = scored_bs(title="undated")
    TableEntry.objects.filter(pk=undated.pk).update(submitted_at=None)
    assert titles(whole(sort=prefix + "submitted_at"))[-1] == "undated"


@pytest.mark.parametrize("column", [c.key for c in columns_for()])
def test_every_column_sorts_both_ways(column):
    many_scored(20)
    ascending, descending = whole(sort=column), whole(sort="-" + column)
    assert len(ascending.rows) == len(descending.rows) == 20
    values = [row.value(column) for row in ascending.rows]
    present = [v for v in values if v is not None]
    if column == "me_mean":
        present = [abs(v) for v in present]
    if column not in ("bp", "location", "gt_versions"):  # sorted by order / key, not label
        assert present == sorted(present)
    # Missing values end both orders.
    assert values[len(present) :] == [None] * (len(values) - len(present))
    back = [row.value(column) for row in descending.rows]
    assert back[len(present) :] == [None] * (len(values) - len(present))


def test_ties_break_on_the_bs_id_so_pages_are_stable():
    made = [scored_bs(ate_mean=0.5).submission_id for _ in range(5)]
    assert ids(whole()) == sorted(made)
    pages = [score_table(user=None, page=page, page_size=2) for page in (1, 2, 3)]
    assert [pk for table in pages for pk in ids(table)] == sorted(made)


# --------------------------------------------------------------------------------------------
# Grouping


def _two_datasets():
    """Two datasets (Bicocca indoor, Bovisa outdoor), two BPs, figures chosen per group."""
    rows = {
        "bic-laser-a": dict(
            bp="laser", dataset="Bicocca_2009-02-25a", ate_mean=0.30, me_mean=-0.01, sle_mean=None
        ),
        "bic-laser-b": dict(
            bp="laser", dataset="Bicocca_2009-02-25a", ate_mean=0.10, me_mean=0.05, sle_mean=0.4
        ),
        "bic-mono": dict(
            bp="monocular",
            dataset="Bicocca_2009-02-25a",
            ate_mean=0.50,
            sensors=("monocular",),
            me_mean=0.002,
            sle_mean=None,
        ),
        "bov-laser": dict(
            bp="laser",
            dataset="Bovisa_2008-09-01",
            ate_mean=0.20,
            sensors=("laser", "gps", "odometry"),
            rpe_translation=0.02,
        ),
        "bov-mono": dict(
            bp="monocular",
            dataset="Bovisa_2008-09-01",
            ate_mean=None,
            sensors=("monocular",),
            admissible=False,
            rpe_translation=0.01,
        ),
    }
    return {title: scored_bs(title=title, **values) for title, values in rows.items()}


@pytest.mark.parametrize(
    ("field", "labels"),
    [
        ("dataset", {"Bicocca_2009-02-25a": 3, "Bovisa_2008-09-01": 2}),
        ("location", {"Bicocca": 3, "Bovisa": 2}),
        ("bp", {"Laser SLAM": 3, "Monocular SLAM": 2}),
        ("environment", {"indoor": 3, "outdoor": 2}),
        ("sensors", {"laser + odometry": 2, "gps + laser + odometry": 1, "monocular": 2}),
    ],
)
def test_grouping_by_each_field_counts_the_whole_view(field, labels):
    _two_datasets()
    table = score_table(user=None, group_by=[field], page=1, page_size=2)
    assert {g.label: g.count for g in table.groups} == labels
    assert table.total == 5 and len(table.rows) == 2  # groups are the view's, not the page's
    assert all(g.field == field for g in table.groups)
    # Rows come group after group: the page's rows are in the order of the groups.
    order = [g.path for g in table.groups]
    everything = whole(group_by=[field])
    positions = [order.index(row.group_path) for row in everything.rows]
    assert positions == sorted(positions)


def test_group_bests_are_the_minimum_of_each_measure_me_by_absolute_value():
    made = _two_datasets()
    table = whole(group_by=["dataset"])
    bicocca, bovisa = table.groups
    assert bicocca.label == "Bicocca_2009-02-25a"
    best = bicocca.best
    assert best["ate_mean"].submission_id == made["bic-laser-b"].submission_id
    assert best["ate_mean"].title == "bic-laser-b" and best["ate_mean"].value == 0.10
    assert best["me_mean"].submission_id == made["bic-mono"].submission_id
    assert best["me_mean"].value == 0.002
    assert best["sle_mean"].submission_id == made["bic-laser-b"].submission_id
    # A measure nobody in the group has has no best; the group's best ATE skips the missing.
    assert "rpe_translation" not in best
    assert bovisa.best["ate_mean"].submission_id == made["bov-laser"].submission_id
    assert bovisa.best["rpe_translation"].submission_id == made["bov-mono"].submission_id
    assert "sle_mean" not in bovisa.best
    # The flat view's bests are the whole view's.
    flat = whole()
    assert flat.overall.count == 5
    assert flat.overall.best["ate_mean"].submission_id == made["bic-laser-b"].submission_id
    assert flat.overall.best["me_mean"].submission_id == made["bic-mono"].submission_id


def test_bests_are_over_the_whole_filtered_view_not_the_page():
    made = _two_datasets()
    table = score_table(user=None, group_by=["dataset"], sort="-ate_mean", page=1, page_size=1)
    assert ids(table) == [made["bic-mono"].submission_id]
    assert table.groups[0].best["ate_mean"].submission_id == made["bic-laser-b"].submission_id
    assert table.overall.best["rpe_translation"].submission_id == made["bov-mono"].submission_id


def test_bp_within_dataset_nests_with_rolled_up_counts_and_bests():
    made = _two_datasets()
    scored_bs(title="bov-laser-2", bp="laser", dataset="Bovisa_2008-09-01", ate_mean=0.15)
    table = whole(group_by=["dataset", "bp"])
    assert [(g.label, g.count) for g in table.groups] == [
        ("Bicocca_2009-02-25a", 3),
        ("Bovisa_2008-09-01", 3),
    ]
    bicocca = table.groups[0]
    assert [(c.label, c.count, c.field) for c in bicocca.children] == [
        ("Laser SLAM", 2, "bp"),
        ("Monocular SLAM", 1, "bp"),
    ]
    laser, mono = bicocca.children
    assert laser.best["ate_mean"].title == "bic-laser-b"
    assert laser.best["me_mean"].title == "bic-laser-a"  # |-0.01| < 0.05
    assert mono.best["me_mean"].title == "bic-mono"
    assert bicocca.best["me_mean"].title == "bic-mono"  # the best of the bests
    assert bicocca.best["ate_mean"].submission_id == made["bic-laser-b"].submission_id
    bovisa_laser = table.groups[1].children[0]
    assert bovisa_laser.best["ate_mean"].title == "bov-laser-2"
    # Rows: Bicocca laser (sorted by ATE), Bicocca monocular, Bovisa laser, Bovisa monocular.
    assert titles(table) == [
        "bic-laser-b",
        "bic-laser-a",
        "bic-mono",
        "bov-laser-2",
        "bov-laser",
        "bov-mono",
    ]
    assert table.overall.count == 6
    # The page's rows under their groups.
    shape = [
        (
            pg.group.label,
            [(child.group.label, [r.title for r in child.rows]) for child in pg.children],
        )
        for pg in table.page_groups
    ]
    assert shape[0] == (
        "Bicocca_2009-02-25a",
        [("Laser SLAM", ["bic-laser-b", "bic-laser-a"]), ("Monocular SLAM", ["bic-mono"])],
    )


def test_sorting_happens_within_groups():
    _two_datasets()
    table = whole(group_by=["bp"], sort="-ate_mean")
    assert titles(table) == ["bic-laser-a", "bov-laser", "bic-laser-b", "bic-mono", "bov-mono"]


def test_an_empty_view_has_no_rows_and_no_groups():
    table = score_table(user=None, group_by=["dataset", "bp"], page=3, page_size=10)
    assert (table.total, table.rows, table.groups, table.page, table.num_pages) == (0, [], [], 1, 1)


def test_a_page_past_the_last_is_the_last():
    many_scored(7)
    table = score_table(user=None, page=99, page_size=3)
    assert (table.page, table.num_pages, len(table.rows)) == (3, 3, 1)
    assert (table.first_index, table.last_index) == (7, 7)


# --------------------------------------------------------------------------------------------
# Filters


@pytest.mark.parametrize(
    ("filters", "expected"),
    [
        ({"bp": "monocular"}, {"bic-mono", "bov-mono"}),
        ({"dataset": "Bovisa_2008-09-01"}, {"bov-laser", "bov-mono"}),
        ({"location": "bicocca"}, {"bic-laser-a", "bic-laser-b", "bic-mono"}),
        ({"environment": "outdoor"}, {"bov-laser", "bov-mono"}),
        ({"sensors": "gps+laser+odometry"}, {"bov-laser"}),
        ({"text": "LASER-A"}, {"bic-laser-a"}),
        ({"text": "Zed"}, {"bov-mono"}),  # in the authors
        ({"bp": "laser", "location": "bicocca"}, {"bic-laser-a", "bic-laser-b"}),
        ({"bp": "stereo"}, set()),
    ],
)
def test_filters_narrow_the_rows_and_the_groups(filters, expected):
    _two_datasets()
    TableEntry.objects.filter(title="bov-mono").update(authors="Zed Zebra")
    table = whole(group_by=["dataset"], filters=filters)
    assert set(titles(table)) == expected
    assert sum(g.count for g in table.groups) == len(expected) == table.total


def test_an_unknown_filter_or_group_is_an_error():
    with pytest.raises(TableParamError):
        whole(filters={"owner": "x"})
    with pytest.raises(TableParamError):
        whole(group_by=["title"])
    with pytest.raises(TableParamError):
        whole(group_by=["bp", "dataset", "location"])
    with pytest.raises(TableParamError):
        whole(sort="-nothing")


# --------------------------------------------------------------------------------------------
# Visibility


@pytest.fixture
def hidden_world():
    owner, other = UserFactory(), UserFactory()
    published = scored_bs(title="public", owner=owner)
    hidden = scored_bs(title="secret-own", owner=owner, published=False)
    others_hidden = scored_bs(title="secret-other", owner=other, published=False)
    return {
        "owner": owner,
        "other": other,
        "published": published,
        "hidden": hidden,
        "others_hidden": others_hidden,
    }


@pytest.mark.parametrize(
    ("who", "expected"),
    [
        ("anonymous", {"public"}),
        ("stranger", {"public"}),
        ("owner", {"public", "secret-own"}),
        ("other", {"public", "secret-other"}),
        ("reviewer", {"public", "secret-own", "secret-other"}),
        ("staff", {"public", "secret-own", "secret-other"}),
    ],
)
def test_hidden_bss_are_seen_by_their_author_reviewers_and_staff(
    hidden_world, client, who, expected
):
    users = {
        "anonymous": None,
        "stranger": UserFactory(),
        "owner": hidden_world["owner"],
        "other": hidden_world["other"],
        "reviewer": ReviewerFactory(),
        "staff": CuratorFactory(),
    }
    user = users[who]
    table = whole(user=user, group_by=["dataset"])
    assert set(titles(table)) == expected
    assert table.groups[0].count == len(expected)
    assert {row.title for row in table.rows if row.hidden} == expected - {"public"}
    # The page, its exports and the comparison say the same.
    if user is not None:
        client.force_login(user)
    page = client.get(TABLE).content.decode()
    assert ("secret-own" in page) == ("secret-own" in expected)
    assert ("secret-other" in page) == ("secret-other" in expected)
    assert page.count('class="badge hidden"') == len(expected) - 1
    exported = json.loads(client.get(TABLE, {"format": "json"}).getvalue())
    assert {row["title"] for row in exported["rows"]} == expected
    compare = client.get(
        reverse("scoring:compare", args=["laser", "Bicocca_2009-02-25a"]),
        {"bs": [hidden_world["hidden"].submission_id]},
    )
    assert ("secret-own" in compare.content.decode()) == ("secret-own" in expected)


def test_bests_never_reveal_a_hidden_bs(hidden_world):
    TableEntry.objects.filter(title="secret-own").update(ate_mean=0.0001)
    assert whole(group_by=["dataset"]).groups[0].best["ate_mean"].title == "public"
    mine = whole(user=hidden_world["owner"], group_by=["dataset"])
    assert mine.groups[0].best["ate_mean"].title == "secret-own"


def test_the_page_marks_a_bs_being_rescored(client):
    scored_bs(title="being re-scored", rescoring=True)
    scored_bs(title="settled")
    page = client.get(TABLE).content.decode()
    assert page.count("re-scoring…</span>") == 1
    row = re.search(r'<tr id="bs-\d+" class="[^"]*rescoring">.*?</tr>', page, re.S).group()
    assert "being re-scored" in row


# --------------------------------------------------------------------------------------------
# Parameters and the page


def test_the_url_state_round_trips():
    query = {
        "group": ["dataset", "bp"],
        "sort": "-me_mean",
        "bp": "laser",
        "location": "bicocca",
        "environment": "indoor",
        "sensors": "odometry+laser",
        "text": "slam",
        "page": "2",
        "size": "30",
    }
    params = table_params_from_query(query)
    assert params == TableParams(
        group_by=("dataset", "bp"),
        sort="-me_mean",
        filters={
            "bp": "laser",
            "location": "bicocca",
            "environment": "indoor",
            "sensors": "laser+odometry",
            "text": "slam",
        },
        page=2,
        page_size=30,
    )
    from django.http import QueryDict

    assert table_params_from_query(QueryDict(params.query())) == params
    assert table_params_from_query({}) == TableParams()
    assert TableParams().query() == ""
    # Empty values are an unset form field; comma-separated groups are accepted too.
    blank = {"group": ["", "bp,dataset"], "bp": "", "text": "  "}
    assert table_params_from_query(blank) == TableParams(group_by=("bp", "dataset"))


@pytest.mark.parametrize(
    "query",
    [
        {"sort": "owner"},
        {"sort": "--ate_mean"},
        {"group": "title"},
        {"group": ["bp", "bp"]},
        {"group": ["bp", "dataset", "location"]},
        {"bp": "teleportation"},
        {"dataset": "Nowhere_2001"},
        {"location": "mars"},
        {"environment": "underwater"},
        {"sensors": "laser+sixth-sense"},
        {"page": "0"},
        {"page": "two"},
        {"page": "-1"},
        {"size": "0"},
        {"size": "100000"},
        {"format": "xlsx"},
        {"text": "x" * 201},
        {"sort": ["title", "authors"]},
        {"colour": "blue"},
    ],
)
def test_bad_parameters_are_a_clear_400(client, query):
    with pytest.raises(TableParamError) as error:
        table_params_from_query(query)
    assert error.value.param in {*query, "group", "sort"}
    response = client.get(TABLE, query)
    assert response.status_code == 400
    assert error.value.param in response.content.decode()


def test_sort_headers_keep_the_other_parameters_and_toggle(client):
    scored_bs()
    response = client.get(TABLE, {"group": "dataset", "bp": "laser", "text": "BS"})
    headers = {h.column.key: h for h in response.context["headers"]}
    ate = table_params_from_query(_query(headers["ate_mean"].url))
    assert ate.sort == "-ate_mean"  # sorted ascending now: the next click reverses
    assert ate.group_by == ("dataset",) and ate.filters == {"bp": "laser", "text": "BS"}
    assert table_params_from_query(_query(headers["sle_mean"].url)).sort == "sle_mean"
    assert table_params_from_query(_query(headers["submitted_at"].url)).sort == "-submitted_at"
    assert headers["ate_mean"].state == "asc"


def _query(url: str):
    from django.http import QueryDict

    return QueryDict(url.removeprefix("?"))


def test_cells_show_the_whole_vector_on_hover_and_expansion(client):
    entry = scored_bs(title="vec", ate_mean=0.25, sle_mean=None)
    page = client.get(TABLE).content.decode()
    row = re.search(rf'<tr id="bs-{entry.submission_id}".*?</tr>', page, re.S).group()
    _, _, low, high = entry.vectors["ate"]
    assert f"mean − 3σ {low:.4g}" in row  # in the title attribute
    assert f"<dt>mean + 3σ</dt><dd>{high:.4g}</dd>" in row  # in the <details>
    assert row.count("<details>") == 3  # ATE, REC and the GT versions; the others are missing
    assert reverse("submissions:detail", args=[entry.submission_id]) in row
    assert '<td class="num missing" title="not computed" data-column="sle_mean">—</td>' in row


def test_the_page_collapses_groups_into_details(client):
    _two_datasets()
    page = client.get(TABLE, {"group": ["dataset", "bp"]}).content.decode()
    assert page.count('<details class="group" open') == 2 + 4
    assert "Dataset: Bicocca_2009-02-25a" in page and "BP: Monocular SLAM" in page
    assert "compare the best" in page


# --------------------------------------------------------------------------------------------
# Exports


def _csv_rows(text: str) -> list[dict[str, str]]:
    return list(csv.DictReader(io.StringIO(text)))


def test_csv_export_has_every_row_of_the_view_with_its_figures():
    made = _two_datasets()
    TableEntry.objects.filter(pk=made["bic-mono"].pk).update(title='Mono, "quoted"\nnext line')
    table = whole(group_by=["dataset"], sort="ate_mean")
    records = _csv_rows(table_csv(table))
    assert list(records[0]) == list(csv_header())
    assert [int(r["submission_id"]) for r in records] == ids(table)
    for record, row in zip(records, table.rows, strict=True):
        assert record["title"] == row.title
        assert record["dataset"] == row.dataset and record["sensors"] == row.sensors
        for column in figure_columns_for():
            value = row.figures[column.key]
            assert record[column.key] == ("" if value is None else repr(value))
            if value is not None:
                assert float(record[column.key]) == value  # full precision
        assert record["admissible"] == ("yes" if row.admissible else "no")
        assert record["gt_versions"] == "; ".join(row.gt_versions)


def test_csv_export_defuses_spreadsheet_formulas():
    scored_bs(title='=HYPERLINK("http://evil")', authors="+1, @x")
    record = _csv_rows(table_csv(whole()))[0]
    assert record["title"].startswith("'=") and record["authors"].startswith("'+")


def test_json_export_has_rows_with_vectors_and_the_groups():
    _two_datasets()
    table = whole(group_by=["dataset", "bp"], sort="-ate_mean")
    document = json.loads(table_json(table))
    assert document["view"] == {
        "group_by": ["dataset", "bp"],
        "sort": "-ate_mean",
        "filters": {},
        "source": None,
    }
    assert document["total"] == document["exported"] == 5 and not document["truncated"]
    assert document["rows"] == [json.loads(json.dumps(row_json(r))) for r in table.rows]
    first = document["rows"][0]
    assert first["vectors"]["ate"] == table.rows[0].vectors["ate"]
    assert {c["key"] for c in document["columns"]} == {c.key for c in columns_for()}
    bicocca = document["groups"][0]
    assert (bicocca["key"], bicocca["count"]) == ("Bicocca_2009-02-25a", 3)
    assert [(g["key"], g["count"]) for g in bicocca["groups"]] == [("laser", 2), ("monocular", 1)]
    assert bicocca["best"]["ate_mean"]["title"] == "bic-laser-b"
    assert document["best"]["me_mean"]["title"] == "bic-mono"
    assert first["sle_mean"] is None or isinstance(first["sle_mean"], float)


def _latex_table_lines(text: str) -> tuple[str, list[str]]:
    body = text[text.index(r"\begin{tabular}") : text.index(r"\end{tabular}")]
    spec = re.match(r"\\begin\{tabular\}\{([lrc]+)\}", body).group(1)
    lines = [line for line in body.splitlines()[1:] if line.endswith(r"\\")]
    return spec, lines


def _braces_balanced(text: str) -> bool:
    depth = 0
    for char in re.sub(r"\\[{}]", "", text):
        depth += {"{": 1, "}": -1}.get(char, 0)
        if depth < 0:
            return False
    return depth == 0


@pytest.mark.parametrize("group_by", [[], ["dataset"], ["dataset", "bp"]])
def test_latex_export_is_a_booktabs_tabular_ready_for_a_paper(group_by):
    made = _two_datasets()
    nasty = "A&B 50% $x$ #1 under_score {braces} ~tilde ^caret back\\slash"
    TableEntry.objects.filter(pk=made["bic-laser-a"].pk).update(title=nasty)
    table = whole(group_by=group_by)
    text = table_latex(table)
    assert _braces_balanced(text)
    assert text.count(r"\begin{tabular}") == text.count(r"\end{tabular}") == 1
    for rule in (r"\toprule", r"\midrule", r"\bottomrule"):
        assert rule in text
    assert text.index(r"\toprule") < text.index(r"\midrule") < text.index(r"\bottomrule")
    spec, lines = _latex_table_lines(text)
    columns = len(spec)
    data_lines = [line for line in lines if r"\multicolumn" not in line]
    assert len(data_lines) == 1 + 5  # the header and one line per BS
    for line in data_lines:
        assert len(re.findall(r"(?<!\\)&", line)) == columns - 1, line
    headers = [line for line in lines if r"\multicolumn" in line]
    expected_headers = {0: 0, 1: 2, 2: 2 + 4}[len(group_by)]
    assert len(headers) == expected_headers
    for line in headers:
        assert line.startswith(rf"\multicolumn{{{columns}}}{{l}}")
    escaped = (
        r"A\&B 50\% \$x\$ \#1 under\_score \{braces\} \textasciitilde{}tilde "
        r"\textasciicircum{}caret back\textbackslash{}slash"
    )
    assert escaped in text
    # Units in the header, figures as the page writes them, -- for a missing figure, the
    # group's best in bold.
    header = data_lines[0]
    assert "ATE [m]" in header and "SLE [m]" in header and "[rad]" in header
    laser_b = next(line for line in data_lines if line.startswith("bic-laser-b"))
    assert r"\textbf{0.1} " in laser_b and ("{0.4}" in laser_b or " 0.4 " in laser_b)
    assert " -- " in next(line for line in data_lines if line.startswith("bic-mono"))
    for key in group_by:  # a grouped field is a header, not a column
        assert GROUP_FIELDS[key].label not in header.split(" & ")


def test_the_latex_summary_counts_one_bs_in_the_singular():
    _two_datasets()
    one = table_latex(whole(filters={"text": "LASER-A"}))
    assert "1 of 1 BS;" in one and "BSs" not in one
    assert "5 of 5 BSs;" in table_latex(whole())


def test_latex_text_escapes_the_ten_specials():
    assert latex_text("&%$#_{}~^\\") == (
        r"\&\%\$\#\_\{\}\textasciitilde{}\textasciicircum{}\textbackslash{}"
    )


def test_exports_are_attachments_of_the_whole_view_not_the_page(client):
    many_scored(30)
    datasets = TableEntry.objects.values("dataset").distinct().count()
    query = {"group": "dataset", "sort": "-ate_mean", "size": "5", "page": "2"}
    page = client.get(TABLE, query)
    assert len(page.context["table"].rows) == 5
    for export, content_type in (
        ("csv", "text/csv"),
        ("json", "application/json"),
        ("latex", "application/x-tex"),
    ):
        response = client.get(TABLE, {**query, "format": export})
        assert response.status_code == 200
        assert response["Content-Type"].startswith(content_type)
        assert response["Content-Disposition"].startswith("attachment; filename=")
        body = response.getvalue().decode()
        if export == "csv":
            assert len(_csv_rows(body)) == 30
        elif export == "json":
            assert len(json.loads(body)["rows"]) == 30
        else:
            assert len(_latex_table_lines(body)[1]) == 1 + 30 + datasets  # header, rows, groups
    links = dict(page.context["export_links"])
    assert table_params_from_query(_query(links["CSV"])).format == "csv"
    assert "page=" not in links["CSV"]


# --------------------------------------------------------------------------------------------
# The query bound


@pytest.mark.parametrize("who", ["anonymous", "reviewer"])
@pytest.mark.parametrize("group", [[], ["dataset", "bp"], ["sensors"]])
def test_a_page_costs_the_same_queries_with_30_or_300_rows(
    client, django_assert_max_num_queries, who, group
):
    many_scored(300)
    if who == "reviewer":
        client.force_login(ReviewerFactory())
    counts = []
    for size in (30, 300):
        cache.clear()  # both afresh: the view's summary is shared by its pages (cached)
        with django_assert_max_num_queries(MAX_QUERIES):
            with CaptureQueriesContext(connection) as queries:
                response = client.get(TABLE, {"group": group, "size": str(size)})
        assert response.status_code == 200
        assert len(response.context["table"].rows) == size
        counts.append(len(queries))
    assert counts[0] == counts[1]
    with django_assert_max_num_queries(MAX_QUERIES):
        export = client.get(TABLE, {"group": group, "format": "json"})
        body = export.getvalue()  # streamed: its rows are read as it is sent
    assert len(json.loads(body)["rows"]) == 300


# --------------------------------------------------------------------------------------------
# The comparison page


def test_compare_refuses_bad_parameters_and_unknown_instances(client):
    url = reverse("scoring:compare", args=["laser", "Bicocca_2009-02-25a"])
    assert client.get(url, {"bs": "one"}).status_code == 400
    assert client.get(url, {"bs": [str(i) for i in range(1, 11)]}).status_code == 400
    assert client.get(url, {"colour": "red"}).status_code == 400
    missing = reverse("scoring:compare", args=["laser", "Nowhere_2001"])
    assert client.get(missing).status_code == 404


def test_compare_offers_the_visible_bss_of_the_instance(client):
    here = scored_bs(title="here", bp="laser", dataset="Bicocca_2009-02-25a")
    scored_bs(title="elsewhere", bp="laser", dataset="Bicocca_2009-02-25b")
    secret = scored_bs(title="secret", bp="laser", dataset="Bicocca_2009-02-25a", published=False)
    url = reverse("scoring:compare", args=["laser", "Bicocca_2009-02-25a"])
    response = client.get(url, {"bs": [here.submission_id, secret.submission_id]})
    assert [row.title for row, _ in response.context["candidates"]] == ["here"]
    assert response.context["missing"] == [secret.submission_id]
    assert [c.row.row.title for c in response.context["compared"]] == ["here"]
    # No ATE arrays (no scores stored by the factory): a table, no charts.
    assert response.context["charts"] == []
    assert "secret" not in response.content.decode()


# --------------------------------------------------------------------------------------------
# The real demo data


def test_the_demo_data_in_the_table_and_the_comparison(client, settings, tmp_path):
    from portal.demo import demo_benchmark_seed, demo_solutions_seed
    from submissions.models import Submission
    from submissions.services import submission_hide

    settings.MEDIA_ROOT = tmp_path / "media"
    demo_benchmark_seed()
    seeded = demo_solutions_seed()
    assert len(seeded) == 9

    table = whole(group_by=["dataset", "bp"])
    assert table.total == 9
    assert [(g.label, g.count) for g in table.groups] == [
        ("DemoCampus_2026-01-07", 3),
        ("DemoOffice_2026-01-05a", 3),
        ("DemoOffice_2026-01-05b", 3),
    ]
    for dataset in table.groups:
        laser, mono = dataset.children
        assert (laser.label, laser.count, mono.label, mono.count) == (
            "Laser SLAM",
            2,
            "Monocular SLAM",
            1,
        )
        # The laser SLAM beats dead reckoning on ATE, and is the dataset's best.
        assert laser.best["ate_mean"].title.startswith("Demo laser SLAM")
        assert dataset.best["ate_mean"].title.startswith("Demo laser SLAM")
        assert dataset.best["rec_realtime_factor"].title.startswith("Demo dead reckoning")
    for row in table.rows:
        assert row.admissible and not row.hidden and not row.rescoring
        assert row.vectors["ate"][0] == row.figures["ate_mean"]
        assert any(label.startswith("poseGT") for label in row.gt_versions)
        assert row.engine_versions == [ENGINE_VERSION]
    # The LaTeX export says where its view is and which versions made its numbers.
    settings.PORTAL_URL = "https://rawseeds.example.org"
    latex = client.get(TABLE, {"group": "bp", "format": "latex", "page": "2"}).getvalue().decode()
    header = [line for line in latex.splitlines() if line.startswith("%")]
    assert f"% View: https://rawseeds.example.org{TABLE}?group=bp" in header
    assert f"% Scoring engine versions behind the numbers: {ENGINE_VERSION}" in header
    labels = sorted({label for row in table.rows for label in row.gt_versions})
    assert "% Ground-truth versions behind the numbers: " + "; ".join(labels) in header
    # The campus has no localization runs: its SLE is missing and sorts last both ways.
    for sort in ("sle_mean", "-sle_mean"):
        flat = whole(sort=sort)
        assert [row.dataset for row in flat.rows[-3:]] == ["DemoCampus_2026-01-07"] * 3
        assert all(row.figures["sle_mean"] is not None for row in flat.rows[:6])

    # The page, with a hidden BS: gone for everyone but its author (and reviewers).
    laser_slam = Submission.objects.get(
        title__startswith="Demo laser SLAM on DemoOffice_2026-01-05a"
    )
    submission_hide(submission=laser_slam, user=laser_slam.owner)
    assert whole().total == 8
    assert whole(user=laser_slam.owner).total == 9
    page = client.get(TABLE, {"group": ["dataset", "bp"]})
    assert page.status_code == 200 and laser_slam.title not in page.content.decode()
    assert (
        latex_text(laser_slam.title)
        not in client.get(TABLE, {"format": "latex"}).getvalue().decode()
    )

    # The comparison: one trajectory and one error line per chosen BS, over the poseGT.
    client.force_login(laser_slam.owner)
    chosen = list(
        Submission.objects.filter(bp_instance=laser_slam.bp_instance)
        .order_by("pk")
        .values_list("pk", flat=True)
    )
    assert len(chosen) == 2
    url = reverse("scoring:compare", args=["laser", "DemoOffice_2026-01-05a"])
    response = client.get(url, {"bs": chosen})
    assert response.status_code == 200
    names = [f"#{pk} " for pk in chosen]
    assert len(response.context["trajectory_traces"]) == len(chosen)
    assert len(response.context["error_traces"]) == len(chosen)
    for name, trace in zip(names, response.context["trajectory_traces"], strict=True):
        assert trace.startswith(name)
    html = response.content.decode()
    assert html.count("data-plotly-for=") == 2 and re.search(r"poseGT \S+ v1", html)
    assert reverse("submissions:plotly_js") in html
    side = response.context["side_by_side"]
    ate = next(line for line in side if line.label.startswith("ATE mean vs "))
    assert [cell.best for cell in ate.cells].count(True) == 1
    # One BS alone draws its own line; an anonymous visitor cannot choose the hidden one.
    client.logout()
    response = client.get(url, {"bs": chosen})
    assert len(response.context["trajectory_traces"]) == 1
    assert response.context["missing"] == [laser_slam.pk]


def test_compare_lines_are_downsampled_to_the_bound():
    n = 10_000
    t = 1_700_000_000.0 + np.arange(n) * 0.02
    path = np.column_stack([np.cos(t / 50), np.sin(t / 50)])
    rows = [scored_bs(title=f"long {i}") for i in range(3)]
    compared = [
        Compared(
            row=row_view(whole().rows[i]),
            color="#000",
            arrays={
                "t": t,
                "estimate_xy": path + i,
                "ground_truth_xy": path,
                "errors": np.full(n, 0.1 * i),
            },
            pose_version=None,
        )
        for i in range(len(rows))
    ]
    trajectory, errors = trajectory_figure(compared), error_figure(compared)
    assert [trace.meta for trace in trajectory.data] == ["poseGT", "bs", "bs", "bs"]
    assert len(errors.data) == 3
    for trace in (*trajectory.data, *errors.data):
        assert len(trace.x) <= MAX_COMPARE_POINTS


def test_the_home_page_and_the_nav_link_to_the_table(client):
    page = client.get("/").content.decode()
    assert f'href="{reverse("scoring:table")}"' in page
    assert "coming with the submissions" not in page
    assert client.get(TABLE).status_code == 200  # the table needs no data to render


def test_a_nul_character_in_a_parameter_is_a_400_not_a_database_error(client):
    response = client.get("/table/", {"text": "laser\x00"})
    assert response.status_code == 400
    assert "NUL" in response.content.decode()


# --------------------------------------------------------------------------------------------
# The table's layout: what keeps it within a 1,366 px screen


def _headers(table_html: str) -> list[str]:
    return [
        re.sub(r"<[^>]+>|\s+", " ", th).strip()
        for th in re.findall(r"<th\b.*?</th>", table_html, re.S)
    ]


def test_a_grouped_by_column_is_left_out_inside_its_groups(client):
    _two_datasets()
    flat = client.get(TABLE).content.decode()
    assert any(h.startswith("Dataset") for h in _headers(flat))
    page = client.get(TABLE, {"group": ["dataset", "bp"]}).content.decode()
    tables = re.findall(r'<table class="scores">.*?</table>', page, re.S)
    assert len(tables) == 4
    for table in tables:
        shown = _headers(table)
        assert not any(h.startswith(("Dataset", "BP")) for h in shown), shown
        assert len(shown) == len(columns_for()) - 2
        # The best-of-group row spans what is left of the columns before the figures.
        assert 'colspan="5"' in table
        for row in re.findall(r'<tr id="bs-.*?</tr>', table, re.S):
            assert row.count("<td") == len(columns_for()) - 2
            assert "Bicocca_" not in row.split("data-column")[0]  # no dataset cell


def test_authors_show_the_first_author_et_al_with_the_whole_list_on_hover(client):
    many = scored_bs(title="many", authors="Ada Lovelace, Alan Turing, Grace Hopper")
    one = scored_bs(title="one", authors="Ada Lovelace")
    page = client.get(TABLE).content.decode()
    for entry, shown in ((many, "Ada Lovelace et al."), (one, "Ada Lovelace")):
        row = re.search(rf'<tr id="bs-{entry.submission_id}".*?</tr>', page, re.S).group()
        cell = re.search(r'<td class="authors" title="([^"]*)">([^<]*)</td>', row)
        assert cell.groups() == (entry.authors, shown)


def test_long_headers_are_compact_with_the_whole_label_as_their_title(client):
    scored_bs(title="x")
    page = client.get(TABLE).content.decode()
    shown = _headers(page)
    assert "REC RTF" in shown and "GT" in shown and "Adm." in shown
    assert 'title="REC real-time factor; lower is better"' in page
    assert 'title="GT versions"' in page


def test_the_compare_legend_shows_a_title_as_typed():
    from scoring.views.compare import trace_name

    entry = scored_bs(title='Laser "GraphSLAM" & <b>friends</b>')
    row = row_view(whole().rows[0]).row
    assert row.submission_id == entry.submission_id
    name = trace_name(row)
    # plotly.js turns &amp; &lt; &gt; back into characters, but shows &quot; as it is.
    assert name == f'#{entry.submission_id} Laser "GraphSLAM" &amp; &lt;b&gt;friends&lt;/b&gt;'


def test_the_rows_written_in_python_escape_every_text_a_submitter_typed(client):
    # The table's rows are written by scoring.views.rows_html, not a template: its escaping is
    # ours to keep. Title, authors and GT version labels come from submitters and curators.
    hostile = '<img src=x onerror="alert(1)">&'
    entry = scored_bs(
        title=f"T {hostile}", authors=f"A {hostile}, B", gt_versions=[f"poseGT {hostile}"]
    )
    page = client.get(TABLE).content.decode()
    assert "<img" not in page and 'onerror="alert' not in page
    escaped = "&lt;img src=x onerror=&quot;alert(1)&quot;&gt;&amp;"
    assert f'<a href="/solutions/{entry.submission_id}/">T {escaped}</a>' in page
    assert f'title="A {escaped}, B">A {escaped} et al.</td>' in page
    assert f"<li>poseGT {escaped}</li>" in page
