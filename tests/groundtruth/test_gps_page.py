"""The GPS ground-truth pages say how the portal reads RTK-GPS and how the RAWSEEDS toolkit
does, with the figures the engine gives on the real Bovisa_2008-10-04 (computed here, not
copied), and only on GPS series."""

import io

import pytest
from django.core.management import call_command
from django.urls import reverse

from groundtruth.models import GroundTruthSeries
from scoring.engine import GPSConvention, ate, gps_frame, readers

pytestmark = pytest.mark.django_db

BOVISA = "Bovisa_2008-10-04"


@pytest.fixture
def bovisa(rawseeds, media_root):
    call_command("import_rawseeds", str(rawseeds / BOVISA), stdout=io.StringIO())
    return rawseeds / BOVISA


def _figures(folder) -> dict[str, str]:
    est = readers.read_estimate(folder / "EKF Monocular.csv")
    read = {
        c: readers.read_ground_truth(folder / f"{BOVISA}-GPS.csv", gps_convention=c)
        for c in GPSConvention
    }
    portal = ate(est, read[GPSConvention.PORTAL])
    toolkit = ate(est, gps_frame(read[GPSConvention.TOOLKIT], est, GPSConvention.TOOLKIT))
    delay = (read[GPSConvention.TOOLKIT].t - read[GPSConvention.PORTAL].t).mean()
    dx, dy = abs(toolkit.rt.x - portal.rt.x), abs(toolkit.rt.y - portal.rt.y)
    return {
        "portal": f"{portal.translation.mean:.5f} m",
        "toolkit": f"{toolkit.translation.mean:.5f} m",
        "delay": f"{delay * 1000:.1f} ms",
        "rt": f"by {dx:.2f} m and {dy:.2f} m",
    }


def test_the_gps_series_and_version_pages_say_how_gps_is_read(client, bovisa):
    series = GroundTruthSeries.objects.get(dataset__key=BOVISA, kind="pose", source="gps")
    figures = _figures(bovisa)
    for url in (
        reverse("groundtruth:series", args=[series.pk]),
        reverse("groundtruth:version", args=[series.pk, 1]),
    ):
        page = client.get(url).content.decode()
        assert "How RTK-GPS ground truth is read" in page
        for text in figures.values():
            assert text in page
        assert "--gps-convention toolkit" in page


def test_other_series_pages_do_not(client, bovisa):
    relations = GroundTruthSeries.objects.get(dataset__key=BOVISA, kind="relations")
    page = client.get(reverse("groundtruth:series", args=[relations.pk])).content.decode()
    assert "How RTK-GPS ground truth is read" not in page
