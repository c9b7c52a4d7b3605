"""The BS page reads what scoring stored instead of computing it again: the fit of the features
to the corners is the ATE summary's `corner_fit`, and the charts, once drawn, are kept; so a
look at a scored BS's page opens none of its features and associations files."""

from __future__ import annotations

import pytest
from django.core.files.storage import Storage

from scoring.models import Score
from scoring.services import submission_score
from submissions.models import Item
from submissions.presenters.values import value_of
from submissions.services import submission_create_complete
from tests.submissions.test_page import (  # noqa: F401
    _details,
    _page,
    _uploads,
    laser,
    media_root,
    owner,
    page_media,
    seeded,
    world,
)

pytestmark = pytest.mark.django_db


@pytest.fixture
def fitted_to_corners(seeded, owner, laser):  # noqa: F811
    submission = submission_create_complete(
        owner=owner,
        details=_details(laser, rt_source="fit-corners", rt_value=None),
        files=_uploads(laser),
    )
    submission_score(submission_id=submission.pk)
    return submission


def test_a_look_at_a_scored_bs_opens_none_of_its_map_files(client, fitted_to_corners, monkeypatch):
    client.force_login(fitted_to_corners.owner)
    assert _page(client, fitted_to_corners).status_code == 200  # the charts: drawn and kept
    watched = {
        record.file.name
        for record in fitted_to_corners.files.filter(item__in=[Item.FEATURES, Item.ASSOCIATIONS])
    }
    assert len(watched) == 2
    opened: list[str] = []
    storage_open = Storage.open

    def recording_open(self, name, mode="rb"):
        opened.append(name)
        return storage_open(self, name, mode)

    monkeypatch.setattr(Storage, "open", recording_open)
    html = _page(client, fitted_to_corners).content.decode()
    assert not watched & set(opened), opened
    fit = Score.objects.get(submission=fitted_to_corners, measure="ate").summary["corner_fit"]
    assert "RT fit to the mappingGT corners" in html
    for key in ("residual_rmse", "residual_max", "mirrored_residual_rmse"):
        assert value_of(fit[key]).text in html


def test_the_corner_fit_shown_is_the_one_scoring_stored(client, fitted_to_corners):
    ate = Score.objects.get(submission=fitted_to_corners, measure="ate")
    stored = ate.summary["corner_fit"]
    assert not stored["mirrored_better"]
    # A stored fit unlike the one the files give: the page shows the stored one.
    ate.summary["corner_fit"] = {
        **stored,
        "pairs": 987,
        "residual_rmse": 0.123456,
        "mirrored_residual_rmse": 0.011111,
        "mirrored_better": True,
    }
    ate.save(update_fields=["summary"])
    client.force_login(fitted_to_corners.owner)
    html = _page(client, fitted_to_corners).content.decode()
    assert ">987<" in html
    assert value_of(0.123456).text in html and value_of(0.011111).text in html
    assert "mirrored: the fit of the mirrored features is far better" in html
