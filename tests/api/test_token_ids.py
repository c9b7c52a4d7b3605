"""Feature and corner ids are tokens (`c12`, `L3`, `door_2`), through the portal: a BS whose
features carry such ids is accepted by the API, scored like the same BS with numbers, and its
page, ME arrays and per-pair CSV show the ids as written; a corner amendment's diff names them."""

from __future__ import annotations

import dataclasses

import pytest
from django.test import Client
from django.urls import reverse

from groundtruth.diff import corners_diff
from scoring.engine.data import Landmarks
from tests.api.conftest import client_for, details_json, multipart, submitted, with_token_ids

pytestmark = pytest.mark.django_db


def test_a_bs_with_token_ids_is_scored_as_the_same_bs_with_numbers(
    users, laser, django_capture_on_commit_callbacks
):
    renamed = with_token_ids(laser)
    assert b"door_" in renamed.features and b"door_" in renamed.associations
    with django_capture_on_commit_callbacks(execute=False):
        numbers = submitted(users["owner"], laser, title="Numbers")
        tokens = submitted(users["owner"], renamed, title="Tokens")
    me_numbers = numbers.scores.get(measure="me", headline=True)
    me_tokens = tokens.scores.get(measure="me", headline=True)
    assert me_tokens.ok, me_tokens.error
    assert me_tokens.summary == me_numbers.summary  # the same ME, pairs and scale

    client = Client()
    client.force_login(users["owner"])
    page = client.get(tokens.get_absolute_url())
    assert page.status_code == 200
    assert "door_" in page.content.decode()  # the map's hover text names the features

    api = client_for(users["owner"])
    arrays = api.get(f"/api/v1/solutions/{tokens.pk}/scores/{me_tokens.pk}/arrays/").json()
    assert {type(value) for value in arrays["gt_a"]} == {str}
    csv = client.get(reverse("submissions:score_csv", args=[tokens.pk, me_tokens.pk]))
    assert csv.status_code == 200
    header, first = b"".join(getattr(csv, "streaming_content", None) or [csv.content]).split(b"\n")[
        :2
    ]
    assert header.startswith(b"gt_id_a,gt_id_b,")
    assert first.split(b",")[0].decode() in set(arrays["gt_a"])


def test_the_api_accepts_features_with_token_ids(users, laser, capture):
    renamed = with_token_ids(laser)
    with capture():
        response = client_for(users["owner"]).post(
            "/api/v1/solutions/", multipart(renamed, details_json(renamed)), format="multipart"
        )
    assert response.status_code == 201, response.json()


def test_the_api_refuses_an_id_with_a_control_character_by_its_line(users, laser, capture):
    bad = dataclasses.replace(laser, features=b"c1 0 0\nc\x012 1 1\n")
    with capture():
        response = client_for(users["owner"]).post(
            "/api/v1/solutions/", multipart(bad, details_json(bad)), format="multipart"
        )
    assert response.status_code == 400
    error = response.json()["error"]
    assert (error["file"], error["line"]) == ("features.txt", 2)
    assert "control character U+0001" in error["reason"]


def test_a_corner_amendment_diff_names_token_ids():
    old = Landmarks(ids=["c1", "c2", "7"], xy=[[0, 0], [1, 0], [2, 0]])
    new = Landmarks(ids=["c1", "c2", "7.0", "door_2"], xy=[[0, 0], [1, 0.5], [2, 0], [3, 3]])
    diff = corners_diff(old, new)
    assert diff["added"] == ["door_2"] and diff["removed"] == []
    assert [moved["id"] for moved in diff["moved"]] == ["c2"]
    assert diff["unchanged"] == 2  # `7.0` is the corner `7`
