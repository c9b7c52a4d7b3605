"""`rawseeds-portal` as a researcher runs it: a subprocess against a live server with a real
Celery worker. It submits the example folder, waits for the scoring, and prints the scores
that `python -m scoring` computes on the same files and the stored ground-truth versions; a
failed BS is said plainly and copied into a new draft."""

from __future__ import annotations

import json
import os
import re
import stat
import subprocess
import sys
import tomllib

import pytest

from catalog.models import Dataset
from groundtruth.models import GroundTruthKind, GroundTruthSeries
from groundtruth.selectors import series_current_version, version_content
from portal.demo import demo_benchmark_seed, demo_solutions
from submissions.models import Status, Submission
from tests.client.conftest import ROOT
from tests.factories import UserFactory, failed_submission

pytestmark = [pytest.mark.django_db(transaction=True, serialized_rollback=True), pytest.mark.slow]

EXAMPLE = ROOT / "examples" / "demo-submission"
PASSWORD = "correct horse battery staple"
# Loaded first by every client process (PYTHONPATH): Django and the portal cannot be imported
# there, only the standard library, requests and scoring.engine.
ISOLATION = """
import sys

PORTAL = {"django", "rest_framework", "portal", "catalog", "groundtruth", "submissions"}


class Refuse:
    def find_spec(self, name, path=None, target=None):
        top = name.partition(".")[0]
        engine = name in ("scoring", "scoring.engine") or name.startswith("scoring.engine.")
        if top in PORTAL or (top == "scoring" and not engine):
            raise ImportError(f"the client imported {name}: it must run without the portal")
        return None


sys.meta_path.insert(0, Refuse())
"""
# What the stored score says of its provenance; everything else is the engine's summary.
PROVENANCE = {
    "gt_source",
    "gt_source_name",
    "gt_versions",
    "engine_version",
    "score_id",
    "error",
    "arrays_url",
}


def _run(args: list[str], env: dict[str, str], stdin: str = "") -> subprocess.CompletedProcess:
    return subprocess.run(
        args, cwd=ROOT, env=env, input=stdin, capture_output=True, text=True, timeout=600
    )


def _scoring(*args: str) -> dict:
    done = _run([sys.executable, "-m", "scoring", *args], dict(os.environ))
    assert done.returncode == 0, done.stderr
    return json.loads(done.stdout)


def _current(kind: str, *, dataset: Dataset | None = None, location=None):
    series = GroundTruthSeries.objects.get(kind=kind, dataset=dataset, location=location)
    return series_current_version(series)


def _ids(refs: list[dict]) -> list[dict]:
    """The ids of GT version references (beside them the API names each version)."""
    return [{key: ref[key] for key in ("series", "number", "id")} for ref in refs]


def _summary(score: dict) -> dict:
    return {key: value for key, value in score.items() if key not in PROVENANCE}


def test_submit_the_example_and_get_the_scores_of_python_m_scoring(
    live_server, start_worker, tmp_path
):
    demo_benchmark_seed()
    user = UserFactory(username="ada")
    user.set_password(PASSWORD)
    user.save()
    start_worker()

    config = tmp_path / "client" / "config.toml"
    isolated = tmp_path / "isolated"
    isolated.mkdir()
    (isolated / "sitecustomize.py").write_text(ISOLATION)
    env = {**os.environ, "RAWSEEDS_PORTAL_CONFIG": str(config), "PYTHONPATH": str(isolated)}
    env.pop("DJANGO_SETTINGS_MODULE", None)  # the client needs no Django
    client = [sys.executable, "-m", "rawseeds_client"]

    done = _run(
        [*client, "login", "--url", live_server.url, "--username", "ada", "--password-stdin"],
        env,
        stdin="not the password\n",
    )
    assert (done.returncode, done.stderr) == (2, "wrong username or password\n")
    assert not config.exists()
    done = _run(
        [*client, "login", "--url", live_server.url, "--username", "ada", "--password-stdin"],
        env,
        stdin=PASSWORD + "\n",
    )
    assert done.returncode == 0, done.stderr
    assert stat.S_IMODE(config.stat().st_mode) == 0o600
    stored = tomllib.loads(config.read_text())
    assert stored["url"] == live_server.url and stored["token"]

    done = _run([*client, "submit", str(EXAMPLE), "--wait", "--json", "--timeout", "300"], env)
    assert done.returncode == 0, done.stderr
    scores = json.loads(done.stdout)  # nothing but the JSON on stdout
    assert "uploading [" in done.stderr and "100%" in done.stderr
    # The status is the API's answer: a worker may have claimed the BS before it was written.
    match = re.search(r"submitted BS (\d+) \((?:queued|scoring|scored)\): (\S+)", done.stderr)
    assert match, done.stderr
    bs_id = int(match[1])
    assert match[2] == f"{live_server.url}/solutions/{bs_id}/"
    assert list(scores) == ["ate", "rpe", "me", "sle", "rec"]
    assert all(score["error"] is None for score in scores.values())

    # The same files, scored offline against the stored ground-truth versions.
    manifest = tomllib.loads((EXAMPLE / "manifest.toml").read_text())
    files = {item: str(EXAMPLE / name) for item, name in manifest["files"].items()}
    rt = ",".join(repr(manifest["rt"][key]) for key in ("x", "y", "theta"))
    mapping = Dataset.objects.get(key=manifest["dataset"])
    localization = Dataset.objects.get(key=manifest["sle"]["runs"][0]["dataset"])
    versions = {
        "pose": _current(GroundTruthKind.POSE, dataset=mapping),
        "relations": _current(GroundTruthKind.RELATIONS, dataset=mapping),
        "corners": _current(GroundTruthKind.CORNERS, location=mapping.location),
        "localization_pose": _current(GroundTruthKind.POSE, dataset=localization),
        "kidnaps": _current(GroundTruthKind.KIDNAPS, dataset=localization),
    }
    gt = {}
    for name, version in versions.items():
        gt[name] = tmp_path / f"gt-{name}-v{version.number}.txt"
        gt[name].write_bytes(version_content(version))
    assert versions["corners"].number == manifest["mapping_gt_version"]

    def refs(*names: str) -> list[dict]:
        chosen = sorted((versions[n] for n in names), key=lambda v: (v.series.kind, v.pk))
        return [{"series": v.series_id, "number": v.number, "id": v.pk} for v in chosen]

    expected = _scoring("ate", "--gt", str(gt["pose"]), "--est", files["trajectory"], "--rt", rt)
    assert scores["ate"]["gt_source"] == expected.pop("gt_source") == "groundtruth"
    assert _summary(scores["ate"]) == expected
    assert _ids(scores["ate"]["gt_versions"]) == refs("pose")

    expected = _scoring("rpe", "--est", files["trajectory"], "--relations", str(gt["relations"]))
    assert _summary(scores["rpe"]) == expected
    assert scores["rpe"]["gt_source"] == "relations"
    assert _ids(scores["rpe"]["gt_versions"]) == refs("relations")

    expected = _scoring(
        "me",
        "--corners",
        str(gt["corners"]),
        "--features",
        files["features"],
        "--associations",
        files["associations"],
    )
    me = _summary(scores["me"])
    assert me.pop("dropped_associations") == []  # the portal's own addition: none dropped
    assert me == expected
    assert _ids(scores["me"]["gt_versions"]) == refs("corners")

    runs = [
        arg
        for run in manifest["sle"]["runs"]
        for arg in ("--run", f"{run['kidnap']:.6f}:{EXAMPLE / run['trajectory']}")
    ]
    kidnaps = len(version_content(versions["kidnaps"]).split())
    expected = _scoring(
        "sle",
        "--gt",
        str(gt["localization_pose"]),
        "--rt",
        rt,
        *runs,
        "--expected-runs",
        str(kidnaps),
    )
    sle = _summary(scores["sle"])
    # The per-run table names each run's file as stored and its dataset; the figures match.
    names = ("dataset", "file")
    strip = [{k: v for k, v in run.items() if k not in names} for run in sle.pop("runs")]
    assert strip == [
        {k: v for k, v in run.items() if k not in names} for run in expected.pop("runs")
    ]
    assert sle == expected
    assert expected["runs_provided"] == expected["runs_expected"] == 10
    assert _ids(scores["sle"]["gt_versions"]) == refs("localization_pose", "kidnaps")

    expected = _scoring("rec", "--rec", files["rec"])
    assert _summary(scores["rec"]) == expected
    assert scores["rec"]["gt_versions"] == []

    # The human form prints the same figures.
    done = _run([*client, "list", "--json"], env)
    assert done.returncode == 0, done.stderr
    (mine,) = json.loads(done.stdout)
    assert (mine["id"], mine["status"], mine["published"]) == (bs_id, "scored", False)
    done = _run([*client, "list"], env)
    assert done.returncode == 0 and re.search(rf"^{bs_id}\s+scored\s+no\s+laser", done.stdout, re.M)

    done = _run([*client, "publish", str(bs_id)], env)
    assert done.returncode == 0, done.stderr
    assert done.stdout == f"published BS {bs_id}: it is in the score table\n"

    done = _run([*client, "table", "--format", "json", "--group-by", "dataset"], env)
    assert done.returncode == 0, done.stderr
    table = json.loads(done.stdout)
    assert table["view"]["group_by"] == ["dataset"]
    (row,) = [row for row in table["rows"] if row["submission_id"] == bs_id]
    assert row["title"] == manifest["title"]
    assert row["ate_mean"] == pytest.approx(scores["ate"]["translation"]["mean"])
    assert table["exported"] == len(table["rows"]) == table["total"]

    done = _run([*client, "table"], env)
    assert done.returncode == 0, done.stderr
    assert manifest["title"] in done.stdout

    # A second publish is fine; an unknown BS is the API's 404, reported, exit 1.
    done = _run([*client, "publish", "999999"], env)
    assert done.returncode == 1
    assert done.stderr.strip()


def test_a_failed_bs_is_said_plainly_and_copied_into_a_new_draft(live_server, tmp_path):
    demo_benchmark_seed()
    user = UserFactory(username="grace")
    user.set_password(PASSWORD)
    user.save()
    office = demo_solutions(dataset_key="DemoOffice_2026-01-05a")
    solution = next(s for s in office if s.key == "demo-laser-slam")
    failed = failed_submission(user, solution, failure="ATE: no ground-truth timestamp inside")
    config = tmp_path / "client" / "config.toml"
    isolated = tmp_path / "isolated"
    isolated.mkdir()
    (isolated / "sitecustomize.py").write_text(ISOLATION)
    env = {**os.environ, "RAWSEEDS_PORTAL_CONFIG": str(config), "PYTHONPATH": str(isolated)}
    env.pop("DJANGO_SETTINGS_MODULE", None)
    client = [sys.executable, "-m", "rawseeds_client"]
    login = [*client, "login", "--url", live_server.url, "--username", "grace", "--password-stdin"]
    assert _run(login, env, stdin=PASSWORD + "\n").returncode == 0

    done = _run([*client, "status", str(failed.pk)], env)
    assert done.returncode == 1, done.stderr
    assert done.stdout == (
        f"BS {failed.pk}: Scoring failed: ATE: no ground-truth timestamp inside. It will not "
        "be retried; copy it into a new draft, fix the files and submit again. "
        f"(rawseeds-portal copy {failed.pk})\n"
    )

    done = _run([*client, "copy", str(failed.pk)], env)
    assert done.returncode == 0, done.stderr
    draft = Submission.objects.get(copied_from=failed)
    assert done.stdout == (
        f"copied BS {failed.pk} into the new draft {draft.pk}: "
        f"{live_server.url}/solutions/{draft.pk}/\n"
    )
    assert draft.status == Status.DRAFT and draft.owner == user
    assert draft.files.count() == failed.files.count() == len(solution.uploads())
    assert draft.localization_runs.count() == len(solution.localization_runs)
    failed.refresh_from_db()
    assert failed.status == Status.FAILED

    done = _run([*client, "copy", str(draft.pk)], env)  # a draft is changed, not copied
    assert (done.returncode, done.stderr) == (
        2,
        "the BS is draft: a draft is changed, not copied\n",
    )
