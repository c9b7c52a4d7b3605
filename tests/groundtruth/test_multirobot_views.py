"""The curator's multi-robot page: only curators; Check shows the verdict, the conflicts, the
chart and the suggested shifts, which a button fills in; Save refuses an inconsistent dataset
and creates a consistent one. The dataset's page and the API show its components and verdict."""

from __future__ import annotations

import re

import pytest

from catalog.models import Dataset
from tests.factories import CuratorFactory, ReviewerFactory, UserFactory
from tests.groundtruth.test_multirobot import GROUNDTRUTH, A, B, store_pose

pytestmark = pytest.mark.django_db

URL = "/ground-truth/multirobot/"


@pytest.fixture
def bicocca_pair(rawseeds):
    content = (rawseeds / GROUNDTRUTH).read_bytes()
    store_pose(A, content)
    store_pose(B, content)


def _post(client, *, action, shifts=(0.0, 0.0), key="Bicocca_multi-1", **extra):
    data = {
        "key": key,
        "description": "25b twice",
        "window_s": "10",
        "cell_m": "1",
        "components-TOTAL_FORMS": str(len(shifts)),
        "components-INITIAL_FORMS": "0",
        "components-MIN_NUM_FORMS": "2",
        "components-MAX_NUM_FORMS": "8",
        "action": action,
        **extra,
    }
    for i, (dataset, shift) in enumerate(zip((A, B, B, A), shifts, strict=False)):
        data[f"components-{i}-dataset"] = dataset
        data[f"components-{i}-shift_s"] = str(shift)
        data[f"components-{i}-range_m"] = "30"
    return client.post(URL, data)


@pytest.mark.parametrize("who", ["anonymous", "submitter", "reviewer"])
def test_only_curators_open_the_page(client, who):
    user = {"anonymous": None, "submitter": UserFactory, "reviewer": ReviewerFactory}[who]
    if user:
        client.force_login(user())
    expected = 302 if user is None else 403
    assert client.get(URL).status_code == expected
    assert _post(client, action="check").status_code == expected


def test_the_empty_page_has_two_rows_with_the_engines_defaults(client):
    client.force_login(CuratorFactory())
    page = client.get(URL).content.decode()
    assert page.count('name="components-0-') == 3 and 'name="components-2-' not in page
    assert 'name="window_s" value="10.0"' in page and 'name="cell_m" value="1.0"' in page
    assert 'name="components-0-range_m" value="30.0"' in page
    assert "{{" not in page and "{%" not in page


def test_add_row_keeps_the_rows_and_adds_one(client, bicocca_pair):
    client.force_login(CuratorFactory())
    response = _post(client, action="add_row", shifts=(0.0, 42.5))
    page = response.content.decode()
    assert response.status_code == 200
    assert 'name="components-2-dataset"' in page
    assert 'name="components-1-shift_s" value="42.5"' in page
    assert "errorlist" not in page  # the new, empty row is not an error yet


def test_check_shows_the_conflicts_the_chart_and_suggested_shifts(client, bicocca_pair):
    client.force_login(CuratorFactory())
    response = _post(client, action="check")
    page = response.content.decode()
    assert response.status_code == 200
    assert 'class="verdict bad">inconsistent' in page
    rows = re.findall(r"<tr><td>R1 Bicocca_2009-02-25a / R2 Bicocca_2009-02-25b</td>", page)
    assert len(rows) > 0  # the conflicts table, one row per conflict
    assert 'id="consistency-chart"' in page and 'data-plotly-for="consistency-chart"' in page
    assert "plotly" in page and 'id="use-suggested"' in page
    suggested = re.search(r'name="suggested-1" value="([^"]+)"', page).group(1)
    assert float(suggested) != 0.0
    assert not Dataset.objects.filter(multirobot=True).exists()  # Check stores nothing

    # The button fills them in: the same form with the suggested shifts, checked again.
    response = _post(
        client, action="use_suggested", **{"suggested-0": "0.0", "suggested-1": suggested}
    )
    page = response.content.decode()
    assert 'class="verdict ok">consistent' in page
    assert f'name="components-1-shift_s" value="{float(suggested)}"' in page
    assert "No conflict" in page


def test_save_refuses_an_inconsistent_dataset_and_says_why(client, bicocca_pair):
    client.force_login(CuratorFactory())
    response = _post(client, action="save")
    page = response.content.decode()
    assert response.status_code == 400
    assert "the components are inconsistent (D4.1)" in page
    assert 'id="use-suggested"' in page  # and how to fix it
    assert not Dataset.objects.filter(key="Bicocca_multi-1").exists()


def test_save_refuses_components_of_two_locations(client):
    client.force_login(CuratorFactory())
    response = client.post(
        URL,
        {
            "key": "Mixed",
            "window_s": "10",
            "cell_m": "1",
            "components-TOTAL_FORMS": "2",
            "components-INITIAL_FORMS": "0",
            "components-0-dataset": A,
            "components-0-shift_s": "0",
            "components-0-range_m": "30",
            "components-1-dataset": "Bovisa_2008-10-04",
            "components-1-shift_s": "0",
            "components-1-range_m": "30",
            "action": "save",
        },
    )
    assert response.status_code == 400
    assert "the components must be of one location" in response.content.decode()


def test_save_creates_a_consistent_dataset_shown_on_its_page_and_in_the_api(client, bicocca_pair):
    client.force_login(CuratorFactory())
    response = _post(client, action="save", shifts=(0.0, 500.0))
    assert response.status_code == 302
    dataset = Dataset.objects.get(key="Bicocca_multi-1")
    assert response["Location"] == dataset.get_absolute_url()
    page = client.get(dataset.get_absolute_url()).content.decode()
    assert 'class="verdict ok">consistent' in page
    assert ">R2</td>" in page and ">500</td>" in page and "Multi-robot SLAM" in page
    assert "Multi-robot mapping" in page
    listing = client.get(URL).content.decode()
    assert "R2 Bicocca_2009-02-25b (500)" in listing

    body = client.get("/api/v1/datasets/").json()
    multi = next(d for d in body if d["key"] == "Bicocca_multi-1")
    assert multi["multirobot"] is True
    assert multi["components"] == [
        {"order": 1, "dataset": A, "shift_s": 0.0, "range_m": 30.0},
        {"order": 2, "dataset": B, "shift_s": 500.0, "range_m": 30.0},
    ]
    assert multi["consistency"]["verdict"] == "consistent"
    assert multi["consistency"]["conflicts"] == 0
    assert (multi["consistency"]["window_s"], multi["consistency"]["cell_m"]) == (10.0, 1.0)
    session = next(d for d in body if d["key"] == A)
    assert session["multirobot"] is False and session["components"] == []
    assert session["consistency"] is None
    detail = client.get(f"/api/v1/datasets/{dataset.key}/").json()
    assert detail["components"] == multi["components"]
    assert sorted(i["bp"] for i in detail["instances"]) == [
        "multirobot-mapping",
        "multirobot-slam",
    ]


def test_the_admin_shows_the_components_to_read(client, bicocca_pair, django_user_model):
    curator = CuratorFactory()
    client.force_login(curator)
    assert _post(client, action="save", shifts=(0.0, 500.0)).status_code == 302
    dataset = Dataset.objects.get(key="Bicocca_multi-1")
    admin = django_user_model.objects.create_superuser("root", "root@example.org", "x")
    client.force_login(admin)
    page = client.get(f"/admin/catalog/dataset/{dataset.pk}/change/").content.decode()
    inline = page[page.index('id="components-group"') :]
    assert "Bicocca_2009-02-25b" in inline and "500.0" in inline
    assert 'name="components-0-shift_s"' not in page  # to read, not to edit past the check
