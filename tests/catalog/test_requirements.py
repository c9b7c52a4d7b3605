"""What each item is for a BP instance, from its BP's rule alone (no database: unsaved BPs
declared as the catalog declares them)."""

from __future__ import annotations

import re

import pytest
from django.urls import reverse

from catalog import rawseeds
from catalog.models import BenchmarkProblem
from catalog.requirements import Need, bp_need_rows, item_needs


def _bp(key: str) -> BenchmarkProblem:
    rows = rawseeds.FURTHER_BENCHMARK_PROBLEMS + rawseeds.MULTIROBOT_BENCHMARK_PROBLEMS
    for bp_key, name, mandatory, recommended, _ in rows:
        if bp_key == key:
            return BenchmarkProblem(
                key=key, name=name, mandatory_measures=mandatory, recommended_measures=recommended
            )
    # A SLAM BP lists none: the registry's default, ATE and REC.
    return BenchmarkProblem(key=key, name=key, recommended_measures=["me", "rpe", "sle"])


def _needs(key: str, *, has_corners: bool, given_map: str = "") -> dict[str, str]:
    needs = item_needs(_bp(key), has_corners=has_corners, given_map=given_map)
    return {item: need.need for item, need in needs.items()}


def test_a_slam_bp_needs_its_trajectory_and_rec_and_recommends_its_map():
    assert _needs("laser", has_corners=True) == {
        "trajectory": Need.MANDATORY,
        "rec": Need.MANDATORY,
        "features": Need.RECOMMENDED,
        "associations": Need.RECOMMENDED,
        "given_map": Need.NOT_APPLICABLE,
    }


def test_mapping_needs_its_map_where_there_are_corners_and_its_trajectory_elsewhere():
    with_corners = _needs("mapping", has_corners=True)
    assert with_corners["features"] == with_corners["associations"] == Need.MANDATORY
    assert with_corners["trajectory"] == Need.RECOMMENDED  # ATE and RPE recommended
    assert with_corners["rec"] == Need.INFORMATIVE
    without = _needs("mapping", has_corners=False)
    assert without["trajectory"] == Need.MANDATORY
    assert without["associations"] == without["features"] == Need.INFORMATIVE
    assert without["rec"] == Need.INFORMATIVE


@pytest.mark.parametrize("has_corners", [True, False])
def test_localization_needs_trajectory_rec_and_the_map_choice(has_corners):
    needs = _needs("localization", has_corners=has_corners)
    assert needs["trajectory"] == needs["rec"] == needs["given_map"] == Need.MANDATORY


def test_the_mappinggt_as_the_map_makes_the_map_items_not_applicable():
    needs = item_needs(_bp("localization"), has_corners=True, given_map="mapping-gt")
    assert not needs["features"].applicable and not needs["associations"].applicable
    assert "ME is not computed" in needs["associations"].why
    own = _needs("localization", has_corners=True, given_map="own")
    assert own["features"] == own["associations"] == Need.INFORMATIVE  # ME not in its rule


def test_the_reasons_name_the_measures_of_the_rule():
    needs = item_needs(_bp("mapping"), has_corners=True)
    assert needs["features"].why == "ME mandatory (the location has a corner list)"
    assert needs["trajectory"].why == "optional here: it gives ATE and RPE, recommended"
    assert "informative" in needs["rec"].why
    slam = item_needs(_bp("laser"), has_corners=True)
    assert slam["trajectory"].why == "ATE mandatory" and slam["rec"].why == "REC mandatory"


def test_a_bp_page_row_gives_both_kinds_of_location():
    rows = {row.label: row for row in bp_need_rows(_bp("mapping"))}
    assert "the map the robot localized in" not in rows  # mapping names no given map
    assert rows["13 · trajectory"].with_corners.need == Need.RECOMMENDED
    assert rows["13 · trajectory"].without_corners.need == Need.MANDATORY
    assert rows["10 · map estimate (features)"].with_corners.need == Need.MANDATORY
    localization = [row.label for row in bp_need_rows(_bp("localization"))]
    assert localization[0] == "the map the robot localized in"


@pytest.mark.django_db
def test_each_bp_page_says_what_a_bs_gives_from_its_rule(client):
    page = client.get(reverse("catalog:bp", args=["mapping"])).content.decode()
    table = page.split('id="needs-table"')[1].split("</table>")[0]
    trajectory = table.split("13 · trajectory")[1].split("</tr>")[0]
    assert re.findall(r'class="need need-([a-z-]+)"', trajectory) == ["recommended", "mandatory"]
    assert "ME mandatory (the location has a corner list)" in table
    page = client.get(reverse("catalog:bp", args=["localization"])).content.decode()
    assert "the map the robot localized in" in page and 'id="given-map-note"' in page
    page = client.get(reverse("catalog:bp", args=["laser"])).content.decode()
    assert "ATE mandatory" in page and 'id="given-map-note"' not in page
