"""manage.py import_rawseeds on the real RAWSEEDS session folders."""

import io

import pytest
from django.core.management import CommandError, call_command

from catalog.models import Dataset
from groundtruth.models import GroundTruthSeries, GroundTruthVersion

pytestmark = pytest.mark.django_db


def _import(folder, *args) -> str:
    out = io.StringIO()
    call_command("import_rawseeds", str(folder), *args, stdout=out)
    return out.getvalue()


def test_both_real_sessions_import_and_say_what_they_took(rawseeds):
    out = _import(rawseeds / "Bicocca_2009-02-25b")
    assert "took Bicocca_2009-02-25b-GROUNDTRUTH.csv as poseGT (groundtruth)" in out
    assert "took Bicocca_2009-02-25b-GT-extended.csv as poseGT (extended)" in out
    assert "took Bicocca_2009-02-25b.relations as RPE relations" in out
    assert "ignored GraphSLAM Laser.csv" in out
    out = _import(rawseeds / "Bovisa_2008-10-04")
    assert "took Bovisa_2008-10-04-GPS.csv as poseGT (gps)" in out
    assert "ignored EKF Monocular.csv" in out
    rows = {
        (v.series.dataset.key, v.series.kind, v.series.source): v.rows
        for v in GroundTruthVersion.objects.select_related("series__dataset")
    }
    gps_fixes = sum(
        1
        for line in (rawseeds / "Bovisa_2008-10-04" / "Bovisa_2008-10-04-GPS.csv").open()
        if "$GPGST" in line and float(line.split(",")[7]) < 0.2 and float(line.split(",")[8]) < 0.2
    )
    assert rows == {
        ("Bicocca_2009-02-25b", "pose", "groundtruth"): 5829,
        ("Bicocca_2009-02-25b", "pose", "extended"): 6580,
        ("Bicocca_2009-02-25b", "relations", ""): 9514,
        ("Bovisa_2008-10-04", "pose", "gps"): gps_fixes,
        ("Bovisa_2008-10-04", "relations", ""): 13339,
    }
    assert all(
        v.number == 1 and v.author_name == "RAWSEEDS import"
        for v in GroundTruthVersion.objects.all()
    )


def test_importing_twice_stores_nothing_new(rawseeds):
    _import(rawseeds / "Bovisa_2008-10-04")
    out = _import(rawseeds / "Bovisa_2008-10-04")
    assert "skipped Bovisa_2008-10-04-GPS.csv: already" in out
    assert GroundTruthVersion.objects.count() == 2


def test_a_bad_file_stops_the_import_with_file_and_line_and_stores_nothing(tmp_path, media_root):
    folder = tmp_path / "Bicocca_2009-02-26b"
    folder.mkdir()
    (folder / "Bicocca_2009-02-26b.relations").write_text("1 2 0.1 0 0 0 0 0\n")
    (folder / "Bicocca_2009-02-26b-GT-extended.csv").write_text("1.0, 0, 0, 0\n1.0, 1, 0, 0\n")
    with pytest.raises(CommandError) as error:
        _import(folder)
    assert "Bicocca_2009-02-26b-GT-extended.csv:2: duplicate timestamp" in str(error.value)
    assert GroundTruthSeries.objects.count() == 0
    assert not media_root.exists() or not any(p.is_file() for p in media_root.rglob("*"))


def test_an_unknown_session_is_refused(tmp_path):
    folder = tmp_path / "Atlantis_2030-01-01"
    folder.mkdir()
    with pytest.raises(CommandError, match="not a dataset of the catalog"):
        _import(folder)


def test_an_amending_import_needs_a_justification(tmp_path):
    folder = tmp_path / "Bicocca_2009-02-27a"
    folder.mkdir()
    path = folder / "Bicocca_2009-02-27a.kidnaps"
    path.write_text("10.0\n20.0\n")
    _import(folder)
    path.write_text("10.0\n30.0\n")
    with pytest.raises(CommandError, match="justification"):
        _import(folder)
    out = _import(folder, "--justification", "20.0 was outside the GT area")
    assert "v2" in out
    assert Dataset.objects.get(key="Bicocca_2009-02-27a").gt_series.get().versions.count() == 2
