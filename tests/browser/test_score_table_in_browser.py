"""The score table in real headless Chromium, over the 9 scored, published demo BSs.

A visitor groups the table by dataset through the page's form and sees one group per demo
dataset with the right count; sorts by clicking the ATE header (rows within a group by ATE
mean, both ways), then the SLE header (the campus dataset has no SLE: its rows stay last both
ways, checked grouped by BP, where they share a group with rows that have one); filters by a
text through the form; finds the whole state in the URL and the same view after a reload;
downloads the CSV and JSON exports by clicking their links and finds the view's rows in them;
opens a BS from its title. The expected orders and counts come from the database (the scores
themselves, not the table's read model). The page is kept as `test-artifacts/score-table.png`.
"""

from __future__ import annotations

import csv
import io
import json
import re
from collections import Counter
from urllib.parse import parse_qs, urlsplit

import pytest
from django.urls import reverse
from playwright.sync_api import Page, expect

from portal.demo import DEMO_DATASET_KEYS, demo_benchmark_seed, demo_solutions_seed
from scoring.models import Score
from submissions.models import Status, Submission

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)

STEP_TIMEOUT_MS = 15_000
CAMPUS = "DemoCampus_2026-01-07"
TEXT = "laser"
VIEWPORT = {"width": 1920, "height": 1080}


# --------------------------------------------------------------------------------------------
# What the database says


def _figure(submission_id: int, measure: str) -> float | None:
    """The BS's headline figure for a measure, from its newest headline Score (None if it has
    none, or it failed): ATE and SLE are translation means."""
    score = (
        Score.objects.filter(submission_id=submission_id, measure=measure, headline=True)
        .order_by("-created_at", "-pk")
        .first()
    )
    if score is None or not score.ok:
        return None
    return score.summary["translation"]["mean"]


def _expected_order(ids: list[int], measure: str, *, descending: bool) -> list[int]:
    """`ids` sorted by the measure, missing values last in both directions, then by id."""
    values = {pk: _figure(pk, measure) for pk in ids}
    present = sorted(
        (pk for pk in ids if values[pk] is not None),
        key=lambda pk: (-values[pk] if descending else values[pk], pk),
    )
    return present + sorted(pk for pk in ids if values[pk] is None)


# --------------------------------------------------------------------------------------------
# What the page shows


def _params(url: str) -> dict[str, list[str]]:
    return parse_qs(urlsplit(url).query)


def _view(page: Page) -> list[tuple[str, list[int]]]:
    """The groups on the page (summary text, BS ids of its rows in order)."""
    groups = []
    for group in page.locator("details.group").all():
        summary = " ".join(group.locator("summary").first.inner_text().split())
        ids = [
            int(row_id.removeprefix("bs-"))
            for row_id in group.locator("tr[id^=bs-]").evaluate_all("rs => rs.map(r => r.id)")
        ]
        groups.append((summary, ids))
    return groups


def _cell_value(page: Page, submission_id: int, key: str) -> float | None:
    """The exact figure of a row's cell (its title attribute holds `label: repr unit …`)."""
    cell = page.locator(f"tr#bs-{submission_id} > td[data-column={key}]")
    title = cell.get_attribute("title") or ""
    if title == "not computed":
        return None
    return float(re.match(r"[^:]+: (\S+)", title).group(1))


def _click_header(page: Page, label: str, expected_sort: str | None) -> None:
    """Click a column header (the first group's) and wait for the sorted page."""
    page.locator("table.scores th a", has_text=label).first.click()
    expected = [expected_sort] if expected_sort else None
    page.wait_for_url(lambda url: _params(url).get("sort") == expected)
    arrow = "▼" if (expected_sort or "").startswith("-") else "▲"
    expect(page.locator("table.scores th.sorted").first).to_have_text(
        re.compile(rf"^{re.escape(label)}.*{arrow}$")
    )


def _apply(page: Page) -> None:
    """Submit the form (each use here changes the view, so the URL) and wait for the page."""
    before = page.url
    page.get_by_role("button", name="Apply").click()
    page.wait_for_url(lambda url: url != before)
    page.wait_for_load_state()


def _download(page: Page, label: str) -> tuple[str, str]:
    with page.expect_download() as info:
        page.locator("p", has_text="Export this view").get_by_role(
            "link", name=label, exact=True
        ).click()
    download = info.value
    return download.suggested_filename, download.path().read_text(encoding="utf-8")


# --------------------------------------------------------------------------------------------
# The test, step by step


def test_group_sort_filter_export_and_open_a_bs_from_the_score_table(
    page: Page, live_server, settings, tmp_path, artifacts
):
    page.set_default_timeout(STEP_TIMEOUT_MS)
    page.set_viewport_size(VIEWPORT)  # the table's 17 columns fit: the screenshot shows SLE
    settings.MEDIA_ROOT = tmp_path / "media"
    visible, by_dataset = _seed_the_demo()
    titles = dict(visible.values_list("pk", "title"))
    _open_the_table(page, live_server)
    _group_by_dataset(page, by_dataset)
    _sort_by_ate(page, by_dataset)
    _sort_by_sle(page, visible, by_dataset, titles)
    page.screenshot(path=str(artifacts / "score-table.png"), full_page=True)
    matching, filtered, bps = _filter_by_text(page, visible)
    url = _reload_keeps_the_view(page, filtered)
    shown = [pk for _, ids in filtered for pk in ids]
    _export_the_view(page, shown, titles, url, matching=matching, bps=bps)
    _open_a_bs(page, shown[0], titles)


def _seed_the_demo():
    """The 9 scored, published demo BSs, and their ids by dataset key."""
    demo_benchmark_seed()
    demo_solutions_seed()
    visible = Submission.objects.filter(status=Status.SCORED, published=True)
    assert visible.count() == 9
    by_dataset: dict[str, list[int]] = {}
    for pk, dataset in visible.order_by("pk").values_list("pk", "bp_instance__dataset__key"):
        by_dataset.setdefault(dataset, []).append(pk)
    assert sorted(by_dataset) == sorted(DEMO_DATASET_KEYS)
    return visible, by_dataset


def _open_the_table(page: Page, live_server) -> None:
    """The table, as the navigation opens it: flat, ATE ascending by default."""
    page.goto(live_server.url + "/")
    page.get_by_role("link", name="Score table", exact=True).click()
    expect(page).to_have_url(re.compile(re.escape(reverse("scoring:table")) + "$"))
    expect(page.locator("tr[id^=bs-]")).to_have_count(9)
    expect(page.locator("details.group")).to_have_count(0)


def _group_by_dataset(page: Page, by_dataset: dict[str, list[int]]) -> None:
    """1. Group by dataset through the form: one group per dataset, in key order, its count."""
    page.get_by_label("Group by").select_option("dataset")
    _apply(page)
    assert _params(page.url).get("group") == ["dataset"]
    expect(page.locator("details.group")).to_have_count(3)
    view = _view(page)
    assert [summary for summary, _ in view] == [
        f"Dataset: {key} — {len(by_dataset[key])} BSs" for key in sorted(by_dataset)
    ]
    assert [sorted(ids) for _, ids in view] == [by_dataset[key] for key in sorted(by_dataset)]
    expect(page.locator("main")).to_contain_text("9 BSs in this view, in 3 groups.")
    # The default sort is ATE ascending: its header shows ▲ (the first click reverses it).
    expect(page.locator("table.scores th.sorted").first).to_have_text(re.compile(r"^ATE.*▲$"))
    for key, (_, ids) in zip(sorted(by_dataset), view, strict=True):
        assert ids == _expected_order(by_dataset[key], "ate", descending=False), key


def _sort_by_ate(page: Page, by_dataset: dict[str, list[int]]) -> None:
    """2. Sort by clicking the ATE header: descending, then ascending again."""
    _click_header(page, "ATE mean", "-ate_mean")
    assert _params(page.url).get("group") == ["dataset"]  # the header keeps the grouping
    for key, (_, ids) in zip(sorted(by_dataset), _view(page), strict=True):
        assert ids == _expected_order(by_dataset[key], "ate", descending=True), key
        for pk in ids:  # the cells show the scores' own values
            assert _cell_value(page, pk, "ate_mean") == pytest.approx(_figure(pk, "ate"))
    _click_header(page, "ATE mean", None)  # ascending is the default: no `sort` in the URL
    for key, (_, ids) in zip(sorted(by_dataset), _view(page), strict=True):
        assert ids == _expected_order(by_dataset[key], "ate", descending=False), key


def _sort_by_sle(
    page: Page, visible, by_dataset: dict[str, list[int]], titles: dict[int, str]
) -> None:
    """3. Sort by SLE: the campus dataset has none ("—", "not computed")."""
    _click_header(page, "SLE mean", "sle_mean")
    campus = by_dataset[CAMPUS]
    assert all(_figure(pk, "sle") is None for pk in campus)
    assert all(_figure(pk, "sle") is not None for pk in set(titles) - set(campus))
    for pk in campus:
        assert _cell_value(page, pk, "sle_mean") is None
        expect(page.locator(f"tr#bs-{pk} > td[data-column=sle_mean]")).to_have_text("—")
    for key, (_, ids) in zip(sorted(by_dataset), _view(page), strict=True):
        assert ids == _expected_order(by_dataset[key], "sle", descending=False), key
    # Grouped by BP (through the form, which keeps the sort), missing values share groups
    # with present ones: they come last, ascending and descending.
    by_bp: dict[str, list[int]] = {}
    for pk, bp in visible.order_by("pk").values_list("pk", "bp_instance__bp__key"):
        by_bp.setdefault(bp, []).append(pk)
    page.get_by_label("Group by").select_option("bp")
    _apply(page)
    assert _params(page.url).get("group") == ["bp"]
    assert _params(page.url).get("sort") == ["sle_mean"]
    for descending in (False, True):
        if descending:
            _click_header(page, "SLE mean", "-sle_mean")
        view = _view(page)
        assert len(view) == len(by_bp) == 2
        for (summary, ids), bp in zip(view, ("laser", "monocular"), strict=True):
            assert summary.endswith(f"— {len(by_bp[bp])} BSs"), summary
            assert ids == _expected_order(by_bp[bp], "sle", descending=descending), bp
            missing = [pk for pk in ids if pk in campus]
            assert missing and ids[-len(missing) :] == missing  # the campus rows are last


def _filter_by_text(
    page: Page, visible
) -> tuple[set[int], list[tuple[str, list[int]]], Counter[str]]:
    """4. Filter by a text through the form: only titles or authors holding it remain."""
    page.get_by_label("Title or authors").fill(TEXT)
    _apply(page)
    matching = {
        pk
        for pk, title, authors in visible.values_list("pk", "title", "authors")
        if TEXT in title.lower() or any(TEXT in a.lower() for a in authors)
    }
    assert 0 < len(matching) < 9
    expect(page.locator("tr[id^=bs-]")).to_have_count(len(matching))
    filtered = _view(page)
    shown = [pk for _, ids in filtered for pk in ids]
    assert set(shown) == matching
    bps = Counter(
        Submission.objects.filter(pk__in=matching).values_list("bp_instance__bp__key", flat=True)
    )
    assert [summary.rsplit("— ", 1)[1] for summary, _ in filtered] == [
        f"{bps[bp]} BS{'s' if bps[bp] != 1 else ''}" for bp in ("laser", "monocular") if bps[bp]
    ]
    for _, ids in filtered:
        assert ids == _expected_order(ids, "sle", descending=True)
    expect(page.locator("main")).to_contain_text(f"{len(matching)} BSs in this view")
    return matching, filtered, bps


def _reload_keeps_the_view(page: Page, filtered: list[tuple[str, list[int]]]) -> str:
    """5. The URL holds the whole state; reloading it gives the same view, form included."""
    state = _params(page.url)
    assert {k: v for k, v in state.items() if k != "size"} == {
        "group": ["bp"],
        "sort": ["-sle_mean"],
        "text": [TEXT],
    }, state
    url = page.url
    page.reload()
    assert page.url == url
    assert _view(page) == filtered
    expect(page.get_by_label("Group by")).to_have_value("bp")
    expect(page.get_by_label("then by")).to_have_value("")
    expect(page.get_by_label("Title or authors")).to_have_value(TEXT)
    expect(page.locator("table.scores th.sorted").first).to_have_text(re.compile(r"^SLE.*▼$"))
    fresh = page.context.new_page()
    fresh.goto(url)
    assert _view(fresh) == filtered
    fresh.close()
    return url


def _export_the_view(
    page: Page,
    shown: list[int],
    titles: dict[int, str],
    url: str,
    *,
    matching: set[int],
    bps: Counter[str],
) -> None:
    """6. Export: the CSV and JSON links download the view's rows, in its order."""
    name, text = _download(page, "CSV")
    assert name == "rawseeds-score-table.csv"
    records = list(csv.DictReader(io.StringIO(text)))
    assert [int(r["submission_id"]) for r in records] == shown
    for record in records:
        pk = int(record["submission_id"])
        assert record["title"] == titles[pk]
        assert float(record["ate_mean"]) == pytest.approx(_figure(pk, "ate"))
        sle = _figure(pk, "sle")
        assert (float(record["sle_mean"]) if record["sle_mean"] else None) == pytest.approx(sle)
    name, text = _download(page, "JSON")
    assert name == "rawseeds-score-table.json"
    document = json.loads(text)
    assert document["view"] == {
        "group_by": ["bp"],
        "sort": "-sle_mean",
        "filters": {"text": TEXT},
        "source": None,
    }
    assert document["total"] == document["exported"] == len(matching)
    assert not document["truncated"]
    assert [row["submission_id"] for row in document["rows"]] == shown
    assert [row["title"] for row in document["rows"]] == [titles[pk] for pk in shown]
    assert [(g["key"], g["count"]) for g in document["groups"]] == [
        (bp, bps[bp]) for bp in ("laser", "monocular") if bps[bp]
    ]
    for row in document["rows"]:
        assert row["ate_mean"] == pytest.approx(_figure(row["submission_id"], "ate"))
    assert page.url == url  # a download does not navigate


def _open_a_bs(page: Page, first: int, titles: dict[int, str]) -> None:
    """7. Open a BS from its title in the table."""
    page.locator(f"tr#bs-{first} td.title a").click()
    expect(page).to_have_url(re.compile(re.escape(reverse("submissions:detail", args=[first]))))
    # A first view draws every plot of the BS (cached after): slow on a loaded 2-core machine.
    expect(page.locator("h1")).to_have_text(titles[first], timeout=60_000)
    expect(page).to_have_title(re.compile(re.escape(titles[first])))
