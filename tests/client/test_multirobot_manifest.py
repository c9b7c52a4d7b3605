"""A multi-robot manifest (`bp = "multirobot-slam"`, one [[robots]] per component): read and
checked offline, then submitted by `rawseeds-portal submit` to a live server, which stores
one trajectory per robot with its own item 15."""

from __future__ import annotations

import os
import re
import subprocess
import sys

import pytest

from rawseeds_client.manifest import read_manifest
from submissions.models import RTSource, Status, Submission
from tests.client.conftest import ROOT
from tests.factories import UserFactory
from tests.scoring.test_multirobot_scoring import BICOCCA, multirobot_request, twice

__all__ = ["twice"]  # the fixture, shared

MANIFEST = """\
title = "GraphSLAM twice"
authors = ["G. Grisetti"]
bp = "multirobot-slam"
dataset = "{dataset}"
sensors = ["laser", "odometry"]

[contact]
corresponding = {{ name = "G. Grisetti", email = "g@example.org" }}

[files]
algorithm = "algorithm.md"
full_output = "output.tar.gz"
output_format = "format.md"
rt_explanation = "rt.md"
rec = "rec.txt"

[[robots]]
component = "R1"
trajectory = "robot1.txt"

[[robots]]
component = "R2"
trajectory = "robot2.txt"
rt = {{ source = "value", x = 0.0, y = 0.0, theta = 0.0 }}
"""


def _folder(tmp_path, body: dict, dataset: str = "Bicocca_25b-twice", manifest: str = MANIFEST):
    names = {
        "algorithm": "algorithm.md",
        "full_output": "output.tar.gz",
        "output_format": "format.md",
        "rt_explanation": "rt.md",
        "rec": "rec.txt",
        "robot_0": "robot1.txt",
        "robot_1": "robot2.txt",
    }
    for field, name in names.items():
        (tmp_path / name).write_bytes(body[field].getvalue())
    (tmp_path / "manifest.toml").write_text(manifest.format(dataset=dataset))
    return tmp_path


def test_the_manifest_lists_one_trajectory_per_robot(tmp_path):
    (tmp_path / "robot1.txt").write_text("0 0 0 0\n1 1 0 0\n")
    (tmp_path / "robot2.txt").write_text("0 0 0 0\n1 1 0 0\n")
    for name in ("algorithm.md", "output.tar.gz", "format.md", "rt.md", "rec.txt"):
        (tmp_path / name).write_text("x")
    (tmp_path / "manifest.toml").write_text(MANIFEST.format(dataset="D"))
    manifest, problems = read_manifest(tmp_path)
    assert problems == []
    assert manifest.robots_field() == [
        {"component": "R1", "rt": {"source": "fit-trajectory"}},
        {"component": "R2", "rt": {"source": "value", "x": 0.0, "y": 0.0, "theta": 0.0}},
    ]
    assert ("robot_1", "robot2.txt") in manifest.uploads()
    assert "trajectory" not in manifest.files


def test_a_multirobot_manifest_without_robots_or_with_a_bad_one_says_where(tmp_path):
    for name in ("algorithm.md", "output.tar.gz", "format.md", "rt.md", "rec.txt", "robot1.txt"):
        (tmp_path / name).write_text("x")
    head = MANIFEST.split("[[robots]]")[0].format(dataset="D")
    (tmp_path / "manifest.toml").write_text(head)
    _, problems = read_manifest(tmp_path)
    assert any("give one [[robots]] table per component" in p.reason for p in problems)
    text = (
        head + '[[robots]]\ncomponent = "R1"\ntrajectory = "robot1.txt"\nrt = { source = "valu" }\n'
    )
    (tmp_path / "manifest.toml").write_text(text)
    _, problems = read_manifest(tmp_path)
    [problem] = problems
    assert problem.line == text.count("\n") and "'valu' is not one of" in problem.reason
    laser = MANIFEST.replace('"multirobot-slam"', '"laser"')
    (tmp_path / "manifest.toml").write_text(laser.format(dataset="D"))
    _, problems = read_manifest(tmp_path)
    assert any("[[robots]] go with a multi-robot BP" in p.reason for p in problems)


@pytest.mark.django_db(transaction=True, serialized_rollback=True)
def test_rawseeds_portal_submit_sends_each_robot(rawseeds, live_server, twice, tmp_path):
    user = UserFactory(username="ada")
    user.set_password("correct horse")
    user.save()
    (tmp_path / "bs").mkdir()
    folder = _folder(tmp_path / "bs", multirobot_request(rawseeds, twice))
    env = {**os.environ, "RAWSEEDS_PORTAL_CONFIG": str(tmp_path / "config.toml")}
    env.pop("DJANGO_SETTINGS_MODULE", None)
    client = [sys.executable, "-m", "rawseeds_client"]
    login = [*client, "login", "--url", live_server.url, "--username", "ada", "--password-stdin"]
    done = subprocess.run(
        login, cwd=ROOT, env=env, input="correct horse\n", capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr
    done = subprocess.run(
        [*client, "submit", str(folder), "--no-progress"],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stderr
    bs_id = int(re.search(r"submitted BS (\d+)", done.stdout + done.stderr)[1])
    submission = Submission.objects.get(pk=bs_id)
    assert submission.status in (Status.QUEUED, Status.SCORING, Status.SCORED)
    robots = list(submission.robot_trajectories.order_by("component__order"))
    assert [r.component.name for r in robots] == [f"R1 {BICOCCA}", f"R2 {BICOCCA}"]
    assert [r.rt_source for r in robots] == [RTSource.FIT_TRAJECTORY, RTSource.VALUE]
    assert (robots[1].rt_x, robots[1].rt_y, robots[1].rt_theta) == (0.0, 0.0, 0.0)
    assert [r.original_name for r in robots] == ["robot1.txt", "robot2.txt"]
