"""The helpers page (submissions/views/helpers.py): corners from segments, RT from associations."""

from __future__ import annotations

import time
import tracemalloc

import numpy as np
import pytest
from django.core.files.uploadedfile import SimpleUploadedFile
from django.urls import reverse

from groundtruth.models import GroundTruthKind, GroundTruthVersion
from groundtruth.selectors import version_parse
from portal.demo import demo_benchmark_seed
from scoring.engine import readers
from scoring.engine.maps import MAX_CORNERS, MAX_SEGMENTS
from scoring.engine.se2 import rotate
from submissions.models import Submission
from submissions.presenters.values import value_of
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db

URL = reverse("submissions:helpers")
# A 4 x 3 m room, its walls drawn a little short of the corners.
ROOM = b"# x1 y1 x2 y2\n0.1 0 3.9 0\n4 0.1 4 2.9\n3.9 3 0.1 3\n0 2.9 0 0.1\n"
ROOM_3D = b"0.1 0 0 3.9 0 2.5\n4 0.1 0 4 2.9 2.5\n3.9 3 0 0.1 3 2.5\n0 2.9 0 0 0.1 2.5\n"


def _media_files(settings) -> set[str]:
    return {str(p) for p in settings.MEDIA_ROOT.rglob("*") if p.is_file()}


@pytest.fixture
def user_client(client):
    client.force_login(UserFactory())
    return client


def _corners_post(client, content: bytes, *, download: bool = False, **fields):
    data = {
        "helper": "corners",
        "corners-segments": SimpleUploadedFile("room.txt", content),
        "corners-tolerance": fields.get("tolerance", "0.5"),
        "corners-min_angle_deg": fields.get("min_angle_deg", "20"),
    }
    data["corners_file" if download else "corners_show"] = "1"
    return client.post(URL, data)


def test_the_helpers_page_needs_a_login(client):
    response = client.get(URL)
    assert response.status_code == 302 and "/accounts/login/" in response["Location"]


def test_the_helpers_page_offers_both_helpers(user_client):
    seeded = demo_benchmark_seed()
    html = user_client.get(URL).content.decode()
    assert 'name="corners-segments"' in html and 'name="rt-features"' in html
    for location in seeded.locations:
        assert f'value="{location.key}"' in html


@pytest.mark.parametrize("content", [ROOM, ROOM_3D], ids=["2d", "3d"])
def test_a_four_segment_room_gives_its_four_corners(user_client, content):
    response = _corners_post(user_client, content)
    assert response.status_code == 200
    result = response.context["corners_result"]
    assert len(result) == 4
    got = sorted(map(tuple, np.round(result.corners.xy, 9).tolist()))
    assert got == [(0.0, 0.0), (0.0, 3.0), (4.0, 0.0), (4.0, 3.0)]
    html = response.content.decode()
    assert "4 corners" in html
    assert 'id="helper-segments" class="plotly-graph-div"' in html
    for x, y in got:
        assert f"{x:.6f} {y:.6f}" in html  # the corner file shown on the page


def test_the_corner_file_is_an_attachment_the_readers_accept(user_client, settings):
    response = _corners_post(user_client, ROOM, download=True)
    assert _media_files(settings) == set()  # nothing stored
    assert response.status_code == 200
    assert response["Content-Disposition"] == 'attachment; filename="corners-from-room.txt"'
    assert response["Content-Type"] == "text/plain; charset=utf-8"
    assert response["X-Content-Type-Options"] == "nosniff"
    corners = readers.read_landmarks(response.content, name="corners.txt")
    assert sorted(map(tuple, corners.xy.tolist())) == [(0, 0), (0, 3), (4, 0), (4, 3)]


def test_a_bad_segment_file_shows_file_line_reason_beside_the_field(user_client):
    response = _corners_post(user_client, b"0 0 4 0\n4 0 4 abc\n")
    assert response.status_code == 400
    html = response.content.decode()
    assert 'class="errorlist"' in html
    assert "room.txt:2: " in html
    assert "corners_result" not in response.context or not response.context["corners_result"]


def _random_walls(count: int, size: float) -> bytes:
    ends = np.random.default_rng(0).uniform(0.0, size, (count, 4))
    return "".join(f"{a:.4f} {b:.4f} {c:.4f} {d:.4f}\n" for a, b, c, d in ends).encode()


def test_the_issues_quadratic_request_is_refused_beside_its_fields(user_client):
    response = _corners_post(
        user_client, _random_walls(1000, 100.0), tolerance="1000000", min_angle_deg="0.1"
    )
    assert response.status_code == 400
    errors = response.context["corners_form"].errors
    assert "less than or equal to 10" in " ".join(errors["tolerance"])
    assert "greater than or equal to 1" in " ".join(errors["min_angle_deg"])
    assert not response.context.get("corners_result")


def test_walls_too_close_for_the_corner_bound_are_refused_with_the_reason(user_client):
    # Within the form's bounds, 1,000 walls in a 10 m square are 500,000 candidate pairs.
    response = _corners_post(
        user_client, _random_walls(1000, 10.0), tolerance="10", min_angle_deg="1"
    )
    assert response.status_code == 400
    html = response.content.decode()
    assert 'class="errorlist"' in html
    assert "room.txt: " in html and "can make more than the limit of 5000 corners" in html
    assert not response.context.get("corners_result")


def test_no_corner_file_without_corners(user_client):
    response = _corners_post(user_client, b"0 0 4 0\n5 0 9 0\n", download=True)
    assert response.status_code == 400
    assert "no corners" in response.content.decode()


# --------------------------------------------------------------------------------------------
# RT from associations


def _corners():
    demo_benchmark_seed()
    version = GroundTruthVersion.objects.filter(
        series__kind=GroundTruthKind.CORNERS, series__location__key="demo-office"
    ).get()
    return version, version_parse(version)


def _map_files(corners, *, x: float, y: float, theta: float, scale: float = 1.0, mirror=False):
    """Features such that corners = scale·R(theta)·features + (x, y), ids 1000 + corner id."""
    chosen = np.arange(0, len(corners), 3)
    gt_ids = corners.ids[chosen].astype(np.int64)
    features = rotate(corners.xy[chosen] - np.array([x, y]), -theta) / scale
    if mirror:
        features = features * np.array([1.0, -1.0])
    rec_ids = gt_ids + 1000
    feature_text = "".join(
        f"{i} {fx:.9f} {fy:.9f}\n" for i, (fx, fy) in zip(rec_ids, features, strict=True)
    )
    association_text = "".join(f"{g} {r}\n" for g, r in zip(gt_ids, rec_ids, strict=True))
    return feature_text.encode(), association_text.encode(), len(chosen)


def _rt_post(client, features: bytes, associations: bytes, **fields):
    data = {
        "helper": "rt",
        "rt-location": fields.get("location", "demo-office"),
        "rt-version": fields.get("version", ""),
        "rt-features": SimpleUploadedFile("features.txt", features),
        "rt-associations": SimpleUploadedFile("associations.txt", associations),
    }
    if fields.get("scale_unknown"):
        data["rt-scale_unknown"] = "on"
    return client.post(URL, data)


def test_features_with_a_known_rt_give_it_back(user_client, settings):
    version, corners = _corners()
    features, associations, pairs = _map_files(corners, x=2.5, y=-1.25, theta=0.7)
    before = _media_files(settings)
    response = _rt_post(user_client, features, associations)
    assert response.status_code == 200
    result = response.context["rt_result"]
    rt = result["fit"].rt
    assert rt.x == pytest.approx(2.5, abs=1e-6)
    assert rt.y == pytest.approx(-1.25, abs=1e-6)
    assert rt.theta == pytest.approx(0.7, abs=1e-9)
    assert rt.scale == 1.0
    assert result["fit"].residuals.max() < 1e-6
    assert not result["fit"].mirrored_better
    html = response.content.decode()
    assert value_of(rt.x).text in html and value_of(rt.theta).text in html
    assert version.get_absolute_url() in html
    assert html.count("<tr><td>") >= pairs  # one residual row per association
    assert 'id="helper-map" class="plotly-graph-div"' in html
    assert "Not mirrored" in html
    # Nothing stored: the media folder holds the seeded ground truth only, and there is no BS.
    assert _media_files(settings) == before
    assert Submission.objects.count() == 0


def test_an_unknown_scale_is_fitted(user_client):
    _, corners = _corners()
    features, associations, _ = _map_files(corners, x=-3.0, y=4.0, theta=-2.0, scale=2.5)
    response = _rt_post(user_client, features, associations, scale_unknown=True)
    rt = response.context["rt_result"]["fit"].rt
    assert rt.scale == pytest.approx(2.5, rel=1e-9)
    assert rt.theta == pytest.approx(-2.0, abs=1e-9)


def test_mirrored_features_are_flagged(user_client):
    _, corners = _corners()
    features, associations, _ = _map_files(corners, x=1.0, y=2.0, theta=0.3, mirror=True)
    response = _rt_post(user_client, features, associations)
    assert response.context["rt_result"]["fit"].mirrored_better
    assert 'id="mirrored"' in response.content.decode()


def test_a_bad_features_file_shows_file_line_reason_beside_the_field(user_client):
    _, corners = _corners()
    _, associations, _ = _map_files(corners, x=0.0, y=0.0, theta=0.0)
    response = _rt_post(user_client, b"1 0 0\n2 1.5 x\n", associations)
    assert response.status_code == 400
    errors = response.context["rt_form"].errors
    assert list(errors) == ["features"]
    assert errors["features"][0].startswith("features.txt:2: ")
    assert "features.txt:2: " in response.content.decode()


def test_an_unknown_id_in_the_associations_shows_its_line(user_client):
    _, corners = _corners()
    features, associations, _ = _map_files(corners, x=0.0, y=0.0, theta=0.0)
    bad = associations + b"999999 424242\n"
    line = bad.count(b"\n")
    response = _rt_post(user_client, features, bad)
    assert response.status_code == 400
    message = response.context["rt_form"].errors["associations"][0]
    assert message == f"associations.txt:{line}: rec_id 424242 is not in features.txt"


def test_an_unknown_mappinggt_version_is_refused(user_client):
    _, corners = _corners()
    features, associations, _ = _map_files(corners, x=0.0, y=0.0, theta=0.0)
    response = _rt_post(user_client, features, associations, version="7")
    assert response.status_code == 400
    assert "no mappingGT version 7" in response.context["rt_form"].errors["version"][0]


def _worst_accepted_map() -> bytes:
    """The most segments and the most corners the bounds accept: a staircase of 1 m walls,
    alternately along x and y, each meeting the next (MAX_CORNERS corners), and lone walls
    2 m apart up to MAX_SEGMENTS."""
    stairs = MAX_CORNERS + 1
    step = np.where((np.arange(stairs) % 2 == 0)[:, None], [1.0, 0.0], [0.0, 1.0])
    start = np.vstack([[0.0, 0.0], np.cumsum(step, axis=0)[:-1]])
    lone = np.column_stack(
        [np.zeros(MAX_SEGMENTS - stairs), -10.0 - 2.0 * np.arange(MAX_SEGMENTS - stairs)]
    )
    ends = np.vstack([np.hstack([start, start + step]), np.hstack([lone, lone + [1.0, 0.0]])])
    return "".join(f"{a:g} {b:g} {c:g} {d:g}\n" for a, b, c, d in ends).encode()


def test_the_worst_accepted_corner_request_answers_with_bounded_memory(user_client):
    content = _worst_accepted_map()
    # Timed once as the portal runs, then again under tracemalloc (which slows it) for memory.
    started = time.perf_counter()
    response = _corners_post(user_client, content)
    elapsed = time.perf_counter() - started
    tracemalloc.start()
    try:
        _corners_post(user_client, content)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert response.status_code == 200
    assert len(response.context["corners_result"]) == MAX_CORNERS
    # Figures for docs/reliability.md (seen with `-s`); only the memory is asserted.
    print(
        f"\nworst accepted corners request: {MAX_SEGMENTS} segments, {MAX_CORNERS} corners,"
        f" {elapsed:.2f} s, peak {peak / 2**20:.0f} MiB traced,"
        f" page {len(response.content) / 2**20:.1f} MiB"
    )
    assert peak < 100 * 2**20
