"""`rawseeds-portal` shows the ATE against every poseGT source, each labelled: `submit --wait`
and `show` print one heading per source (the headline marked), `table` has the source's
column; on the real GraphSLAM BS on Bicocca_2009-02-25b."""

from __future__ import annotations

import csv
import io
import os
import re
import subprocess
import sys

import pytest
from rest_framework.test import APIClient

from portal.tokens import token_create
from rawseeds_client.output import scores_text
from submissions.services import submission_hide, submission_publish
from tests.bicocca import ATE_EXTENDED_M, ATE_GROUNDTRUTH_M, graphslam_scored
from tests.client.conftest import ROOT
from tests.factories import UserFactory


def _headings(text: str) -> list[str]:
    return [line for line in text.splitlines() if not line.startswith(" ")]


@pytest.mark.django_db
def test_scores_text_has_a_labelled_heading_per_source(rawseeds):
    submission = graphslam_scored(rawseeds, UserFactory())
    body = APIClient().get(f"/api/v1/solutions/{submission.pk}/").json()
    text = scores_text(body["scores"], body["scores_by_source"])
    headings = _headings(text)
    assert [h.split(";")[0] for h in headings] == [
        "ATE  against GROUNDTRUTH (headline)",
        "ATE  against GT-extended",
        "RPE  against relations",
        "REC  engine " + body["scores"]["rec"]["engine_version"],
    ]
    means = [float(m) for m in re.findall(r"^  translation +mean (\S+)", text, re.M)]
    assert means[:2] == [
        pytest.approx(ATE_GROUNDTRUTH_M, abs=5e-6),
        pytest.approx(ATE_EXTENDED_M, abs=5e-5),
    ]
    # Without the sources (an older portal) it is the headline alone, unmarked.
    assert _headings(scores_text(body["scores"]))[0].startswith("ATE  against GROUNDTRUTH;")


@pytest.mark.slow
@pytest.mark.django_db(transaction=True, serialized_rollback=True)
def test_show_and_table_print_every_source(live_server, rawseeds, tmp_path):
    owner = UserFactory()
    submission = graphslam_scored(rawseeds, owner)
    _, key = token_create(user=owner, name="tests")
    env = {**os.environ, "RAWSEEDS_PORTAL_CONFIG": str(tmp_path / "config.toml")}
    env.pop("DJANGO_SETTINGS_MODULE", None)
    client = [sys.executable, "-m", "rawseeds_client"]

    def run(*args: str, stdin: str = "", exit_code: int = 0) -> str:
        done = subprocess.run(
            [*client, *args],
            cwd=ROOT,
            env=env,
            input=stdin,
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert done.returncode == exit_code, done.stderr
        return done.stdout if exit_code == 0 else done.stderr

    run("login", "--url", live_server.url, "--token-stdin", stdin=key + "\n")
    shown = run("show", str(submission.pk))
    assert shown.splitlines()[0] == f"BS {submission.pk}: GraphSLAM Laser"
    assert "ATE  against GROUNDTRUTH (headline)" in shown
    assert "ATE  against GT-extended" in shown

    rows = list(csv.DictReader(io.StringIO(run("table", "--source", "extended"))))
    assert len(rows) == 1
    assert rows[0]["ate_source"] == "extended"
    assert float(rows[0]["ate_mean"]) == pytest.approx(ATE_EXTENDED_M, abs=5e-5)
    assert float(rows[0]["ate_groundtruth"]) == pytest.approx(ATE_GROUNDTRUTH_M, abs=5e-6)
    headline = list(csv.DictReader(io.StringIO(run("table"))))
    assert headline[0]["ate_source"] == "groundtruth"
    assert float(headline[0]["ate_mean"]) == pytest.approx(ATE_GROUNDTRUTH_M, abs=5e-6)

    # `cite`: only a published BS has a citation (the page's and the API's).
    submission_hide(submission=submission, user=owner)
    assert "not published" in run("cite", str(submission.pk), exit_code=1)
    submission_publish(submission=submission, user=owner)
    bibtex = run("cite", str(submission.pk))
    assert bibtex.startswith(f"@misc{{rawseeds-bs{submission.pk},")
    assert "title        = {{GraphSLAM Laser}}" in bibtex
    line = run("cite", "--text", str(submission.pk)).strip()
    assert line.endswith(f"{live_server.url}/solutions/{submission.pk}/")
