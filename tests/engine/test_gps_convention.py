"""RTK-GPS ground truth in the portal's convention (default) and the RAWSEEDS toolkit's
(`scoring.engine.gps`), on the real Bovisa_2008-10-04 with `EKF Monocular.csv`: the figures
the issue measured with the toolkit, and the toolkit's construction rebuilt here by plain
Python from the NMEA lines, independently of the reader."""

from __future__ import annotations

import json

import numpy as np
import pytest
from pyproj import Transformer

from scoring.engine import GPSConvention, MeasureError, Trajectory, ate, gps_frame, readers
from scoring.engine.cli import main

BOVISA = "Bovisa_2008-10-04"


@pytest.fixture(scope="module")
def files(rawseeds):
    folder = rawseeds / BOVISA
    return folder / f"{BOVISA}-GPS.csv", folder / "EKF Monocular.csv"


@pytest.fixture(scope="module")
def estimate(files):
    return readers.read_estimate(files[1])


def _toolkit_by_hand(path, span) -> tuple[np.ndarray, np.ndarray]:
    """The toolkit's fixes: (t at $GPGST, xy from the first kept fix inside `span`)."""
    times, lat, lon, gga = [], [], [], None
    for line in path.read_text().splitlines():
        stamp, sentence = line.split(",", 1)
        fields = sentence.strip().split("*")[0].split(",")
        if fields[0] == "$GPGGA":
            la = int(fields[2][:2]) + float(fields[2][2:]) / 60
            lo = int(fields[4][:3]) + float(fields[4][3:]) / 60
            gga = (la, lo)  # Bovisa: north and east, no sign to apply
        elif fields[0] == "$GPGST" and gga and max(float(fields[6]), float(fields[7])) < 0.2:
            times.append(float(stamp))
            lat.append(gga[0])
            lon.append(gga[1])
            gga = None
    t = np.array(times)
    # Milan: UTM zone 32 north.
    utm = Transformer.from_crs("EPSG:4326", "EPSG:32632", always_xy=True)
    east, north = (np.asarray(v) for v in utm.transform(np.array(lon), np.array(lat)))
    first = np.flatnonzero((t >= span[0]) & (t <= span[1]))[0]
    return t, np.column_stack([east - east[first], north - north[first]])


def test_the_portal_convention_is_the_default_and_gives_its_figure(files, estimate):
    gt = readers.read_ground_truth(files[0])
    same = gps_frame(gt, estimate, GPSConvention.PORTAL)
    assert same is gt
    np.testing.assert_array_equal(gt.xy[0], [0.0, 0.0])  # the file's first kept fix
    assert round(ate(estimate, gt).translation.mean, 5) == 5.61280


def test_the_toolkit_convention_gives_the_toolkits_figure(files, estimate):
    gt = readers.read_ground_truth(files[0], gps_convention=GPSConvention.TOOLKIT)
    framed = gps_frame(gt, estimate, GPSConvention.TOOLKIT)
    t, xy = _toolkit_by_hand(files[0], (estimate.t[0], estimate.t[-1]))
    np.testing.assert_array_equal(framed.t, t)
    np.testing.assert_allclose(framed.xy, xy, rtol=0, atol=1e-8)
    assert round(ate(estimate, framed).translation.mean, 5) == 5.61222


def test_the_clock_moves_the_ate_and_the_origin_moves_the_rt(files, estimate):
    portal = readers.read_ground_truth(files[0])
    toolkit = readers.read_ground_truth(files[0], gps_convention=GPSConvention.TOOLKIT)
    delay = toolkit.t - portal.t  # the same fixes, each $GPGST after its $GPGGA
    assert 0 < delay.min() and delay.max() < 0.05
    assert round(float(delay.mean()), 4) == 0.0094
    np.testing.assert_array_equal(toolkit.xy, portal.xy)
    moved = gps_frame(portal, estimate, GPSConvention.TOOLKIT)
    here, there = ate(estimate, portal), ate(estimate, moved)
    # A fitted RT absorbs the origin: the same errors, an RT moved by the origin's shift.
    np.testing.assert_allclose(there.errors, here.errors, atol=1e-9)
    shift = portal.xy[np.flatnonzero(portal.t >= estimate.t[0])[0]]
    assert there.rt.x - here.rt.x == pytest.approx(-shift[0], abs=1e-6)
    assert there.rt.y - here.rt.y == pytest.approx(-shift[1], abs=1e-6)
    assert (round(there.rt.x - here.rt.x, 2), round(there.rt.y - here.rt.y, 2)) == (0.69, 0.30)


def test_the_toolkit_origin_needs_a_fix_inside_the_estimate(files, estimate):
    gt = readers.read_ground_truth(files[0], gps_convention=GPSConvention.TOOLKIT)
    later = Trajectory(t=estimate.t + 1e6, xy=estimate.xy, theta=estimate.theta)
    with pytest.raises(MeasureError, match="no kept GPS fix lies inside") as raised:
        gps_frame(gt, later, GPSConvention.TOOLKIT)
    assert raised.value.file == gt.name


def test_a_ground_truth_that_is_not_gps_is_left_as_it_is(estimate):
    poses = Trajectory(t=estimate.t, xy=estimate.xy + 5.0, theta=estimate.theta)
    assert gps_frame(poses, estimate, GPSConvention.TOOLKIT) is poses


@pytest.mark.parametrize(("convention", "mean"), [("portal", 5.61280), ("toolkit", 5.61222)])
def test_the_command_line_offers_both(files, capsys, convention, mean):
    gt, est = files
    argv = ["ate", "--gt", str(gt), "--est", str(est), "--gps-convention", convention]
    assert main(argv) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["gps_convention"] == convention
    assert round(printed["translation"]["mean"], 5) == mean


def test_the_command_line_refuses_another_convention(files, capsys):
    gt, est = files
    with pytest.raises(SystemExit) as raised:
        main(["ate", "--gt", str(gt), "--est", str(est), "--gps-convention", "evo"])
    assert raised.value.code == 2
    assert "--gps-convention" in capsys.readouterr().err
