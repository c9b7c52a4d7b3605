"""The BS page shows the ATE against every poseGT source: the headline card first, then each
other source's, each labelled with its source and with its own plots (trajectory over that
poseGT after RT, ATE error over time); on the real GraphSLAM BS on Bicocca_2009-02-25b."""

from __future__ import annotations

import re

import pytest

from scoring.models import Score
from scoring.numbers import figure_text
from tests.bicocca import graphslam_scored
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db


def _ate_cards(html: str) -> list[str]:
    section = re.search(r'<section id="measure-ate">(.*?)</section>', html, re.S).group(1)
    return re.split(r'(?=<div class="score)', section)[1:]


def test_headline_card_first_then_gt_extended_each_with_its_plots(client, rawseeds):
    submission = graphslam_scored(rawseeds, UserFactory())
    html = client.get(submission.get_absolute_url()).content.decode()
    cards = _ate_cards(html)
    assert len(cards) == 2
    headline, extended = cards
    assert 'data-source="groundtruth"' in headline
    assert '<span class="badge headline">headline</span>' in headline
    assert "ATE against the poseGT GROUNDTRUTH" in headline
    assert 'data-source="extended"' in extended
    assert "also against GT-extended" in extended and "secondary" not in html
    assert "ATE against the poseGT GT-extended" in extended
    assert "not independent" in extended  # what the source is, said on its card
    for card, source, name in (
        (headline, "groundtruth", "GROUNDTRUTH"),
        (extended, "extended", "GT-extended"),
    ):
        score = Score.objects.get(submission=submission, measure="ate", gt_source=source)
        assert f"Trajectory over the poseGT {name}, after RT" in card
        assert f"ATE error over time, against {name}" in card
        assert f'id="chart-ate-{score.pk}-trajectory"' in card
        assert f'id="chart-ate-{score.pk}-errors"' in card
        assert figure_text(score.summary["translation"]["mean"]) in card
        assert f"poseGT {name} v1" in card  # the grey line's legend
