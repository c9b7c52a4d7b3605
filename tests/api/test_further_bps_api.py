"""The mapping and self-localization BPs through the API: what is not applicable may be left
out, the map choice is part of the details, and the refusals are the form's."""

from __future__ import annotations

import pytest

from submissions.models import GivenMap, Status, Submission
from tests.api.conftest import client_for, details_json, error_of, multipart

pytestmark = pytest.mark.django_db

SOLUTIONS = "/api/v1/solutions/"
MAP_ITEMS = {"features": None, "associations": None, "feature_procedure": None}


def _post(users, laser, capture, details: dict, **files):
    owner = client_for(users["owner"])
    with capture():
        return owner.post(SOLUTIONS, multipart(laser, details, **files), format="multipart")


def test_a_mapping_bs_without_trajectory_nor_rec_is_accepted_where_there_are_corners(
    users, laser, capture
):
    details = details_json(laser, bp="mapping", trajectory_interpolated=False)
    response = _post(users, laser, capture, details, trajectory=None, rec=None, interpolation=None)
    assert response.status_code == 201, response.json()
    body = response.json()
    assert body["status"] == Status.QUEUED and body["missing"] == []
    assert "trajectory" not in body["items"] and "rec" not in body["items"]


def test_a_localization_bs_in_the_mappinggt_leaves_out_items_10_to_12(users, laser, capture):
    details = details_json(laser, bp="localization", given_map="mapping-gt", features_derived=False)
    response = _post(users, laser, capture, details, **MAP_ITEMS)
    assert response.status_code == 201, response.json()
    body = response.json()
    assert body["details"]["given_map"] == "mapping-gt"
    assert Submission.objects.get(pk=body["id"]).given_map == GivenMap.MAPPING_GT


@pytest.mark.parametrize(
    ("changes", "files", "field", "message"),
    [
        (
            {},
            {},
            "given_map",
            "the map the robot localized in is required: the mappingGT drawings of the "
            "location, or a map the BS supplies",
        ),
        ({"given_map": "own"}, {"rec": None}, "rec", "the REC file is required: REC is mandatory"),
        (
            {"given_map": "mapping-gt", "mapping_gt_version": None},
            MAP_ITEMS,
            "mapping_gt_version",
            "item 9 is required: name the mappingGT version that was the map",
        ),
    ],
)
def test_a_localization_bs_is_refused_with_the_form_s_texts(
    users, laser, capture, settings, changes, files, field, message
):
    details = details_json(laser, bp="localization", **changes)
    if files is MAP_ITEMS:
        details["features_derived"] = False
    response = _post(users, laser, capture, details, **files)
    assert response.status_code == 400, response.json()
    error = error_of(response)
    assert (error["field"], error["message"]) == (field, message)
    assert Submission.objects.count() == 0


def test_a_slam_bs_names_no_map(users, laser, capture):
    response = _post(users, laser, capture, details_json(laser, given_map="own"))
    assert response.status_code == 400
    assert error_of(response)["message"] == (
        "Laser SLAM is not solved in a given map: leave the map choice out"
    )
    response = _post(users, laser, capture, details_json(laser, bp="localization", given_map="x"))
    assert response.status_code == 400 and error_of(response)["field"] == "given_map"
