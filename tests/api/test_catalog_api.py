"""The catalog through the API: public, read-only, the same for every role."""

from __future__ import annotations

import pytest
from rest_framework.test import APIClient

from catalog.models import BenchmarkProblem, BPInstance, Dataset
from tests.api.conftest import OFFICE, ROLES, client_for, error_of

pytestmark = pytest.mark.django_db


@pytest.mark.parametrize("role", ROLES)
def test_every_role_reads_the_same_catalog(clients, seeded, role):
    client = clients[role]
    bps = client.get("/api/v1/bps/")
    assert bps.status_code == 200
    assert [bp["key"] for bp in bps.json()] == list(
        BenchmarkProblem.objects.values_list("key", flat=True)
    )
    assert len(bps.json()) == 11  # 7 SLAM BPs, mapping, localization, 2 multi-robot BPs
    datasets = client.get("/api/v1/datasets/")
    assert {d["key"] for d in datasets.json()} == set(Dataset.objects.values_list("key", flat=True))
    instances = client.get("/api/v1/instances/")
    assert len(instances.json()) == BPInstance.objects.count()
    assert bps.json() == clients["anonymous"].get("/api/v1/bps/").json()


def test_a_bp_with_its_instances(seeded):
    response = client_for().get("/api/v1/bps/laser/")
    assert response.status_code == 200
    body = response.json()
    assert body["name"] == "Laser SLAM"
    assert body["sensor_streams"] == ["imu", "laser", "odometry"]
    assert body["mandatory_measures"] == ["ate", "rec"]
    assert body["instance_count"] == len(body["instances"])
    assert {
        "key": f"laser/{OFFICE}",
        "bp": "laser",
        "bp_name": "Laser SLAM",
        "dataset": OFFICE,
        "location": "demo-office",
        "environment": "indoor",
        "mandatory_measures": ["ate", "rec"],
    } in body["instances"]


def test_a_dataset_with_its_instances_and_ground_truth(seeded):
    body = client_for().get(f"/api/v1/datasets/{OFFICE}/").json()
    assert body["location"] == {
        "key": "demo-office",
        "name": "Demo office (synthetic)",
        "synthetic": True,
    }
    assert body["synthetic"] is True and body["headline_source"] == "groundtruth"
    assert {i["bp"] for i in body["instances"]} >= {"laser", "monocular"}
    kinds = {series["kind"] for series in body["ground_truth"]}
    assert kinds == {"pose", "relations", "kidnaps", "corners"}
    assert all(series["current_version"] == 1 for series in body["ground_truth"])


def test_instances_filter_by_bp_and_dataset(seeded):
    client = client_for()
    laser = client.get("/api/v1/instances/", {"bp": "laser"}).json()
    assert laser and {i["bp"] for i in laser} == {"laser"}
    one = client.get("/api/v1/instances/", {"bp": "laser", "dataset": OFFICE}).json()
    assert [i["key"] for i in one] == [f"laser/{OFFICE}"]
    unknown = client.get("/api/v1/instances/", {"bp": "warp-drive"})
    assert unknown.status_code == 400
    assert error_of(unknown)["code"] == "invalid_parameter"
    assert error_of(unknown)["field"] == "bp"


@pytest.mark.parametrize(
    "url",
    [
        "/api/v1/bps/warp-drive/",
        "/api/v1/datasets/Nowhere_2000-01-01/",
        "/api/v1/datasets/a%00b/",
        "/api/v1/no-such-endpoint/",
        "/api/v1/bps/laser/extra/",
    ],
)
def test_unknown_things_are_a_json_404(seeded, url):
    response = client_for().get(url)
    assert response.status_code == 404
    assert error_of(response)["code"] == "not_found"


@pytest.mark.parametrize("method", ["post", "put", "patch", "delete"])
def test_the_catalog_is_read_only(users, seeded, method):
    response = getattr(client_for(users["staff"]), method)("/api/v1/bps/", {}, format="json")
    assert response.status_code == 405
    assert error_of(response)["code"] == "method_not_allowed"


def test_a_path_without_its_slash_says_so(seeded):
    response = client_for().get("/api/v1/bps")
    assert response.status_code == 404
    assert error_of(response)["message"] == (
        "no API endpoint /api/v1/bps (the API's paths end with a slash: /api/v1/bps/)"
    )
    posted = APIClient(enforce_csrf_checks=True).post("/api/v1/nowhere/", {})
    assert posted.status_code == 404 and error_of(posted)["code"] == "not_found"


def test_the_instances_list_their_mandatory_measures_by_the_bps_rule(seeded):
    """Mapping: ME where the location has a corner list (the demo office has one), ATE where
    it has none (no RAWSEEDS location has one in a new portal); localization: ATE and REC."""
    client = client_for()
    bp = client.get("/api/v1/bps/mapping/").json()
    assert bp["mandatory_measures"] == ["me?corners", "ate?no-corners"]
    rows = {i["key"]: i for i in client.get("/api/v1/instances/?bp=mapping").json()}
    assert rows[f"mapping/{OFFICE}"]["mandatory_measures"] == ["me"]
    assert rows["mapping/Bicocca_2009-02-25b"]["mandatory_measures"] == ["ate"]
    rows = client.get("/api/v1/instances/?bp=localization").json()
    assert rows and all(row["mandatory_measures"] == ["ate", "rec"] for row in rows)
    assert {row["dataset"] for row in rows} >= {OFFICE, "Bicocca_2009-02-25b"}
