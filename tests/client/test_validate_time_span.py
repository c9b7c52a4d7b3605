"""`rawseeds-portal validate` asks a live portal for the dataset's time span and refuses what
the portal's review page refuses, in the same words; without a portal it says it skipped that.
"""

from __future__ import annotations

import pytest

from rawseeds_client.cli import main
from rawseeds_client.manifest import shown_path
from submissions.scoreability import submission_scoring_problems
from tests.bicocca import BICOCCA, counted_from_zero, laser_draft, store_pose_ground_truth
from tests.client.conftest import readme_manifest
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db(transaction=True, serialized_rollback=True)


@pytest.fixture
def no_config(monkeypatch, tmp_path):
    monkeypatch.setenv("RAWSEEDS_PORTAL_CONFIG", str(tmp_path / "none.toml"))


@pytest.fixture
def from_zero(rawseeds) -> bytes:
    return counted_from_zero(rawseeds)


def _portal_says(trajectory: bytes) -> str:
    """What the portal's review page says of this trajectory (after its file name)."""
    draft = laser_draft(UserFactory(), {"trajectory": ("trajectory.csv", trajectory)})
    (problem,) = submission_scoring_problems(draft)
    return problem.message.removeprefix("trajectory.csv: ")


def test_validate_refuses_a_trajectory_counted_from_zero_as_the_portal_does(
    live_server, rawseeds, folder, from_zero, no_config, capsys
):
    store_pose_ground_truth(rawseeds, sources=("extended",))
    root = folder(**{"trajectory.csv": from_zero})
    assert main(["validate", str(root), "--url", live_server.url]) == 2
    out, err = capsys.readouterr()
    reason = _portal_says(from_zero)
    assert reason.startswith("its timestamps span 0.000000 … 1755.224620 s, but the dataset")
    assert "timestamps are expected in the dataset's Unix seconds" in reason
    assert err == f"{shown_path(root / 'trajectory.csv')}: {reason}\n1 problem\n"
    assert out == ""


def test_validate_names_an_instance_without_pose_gt(live_server, folder, no_config, capsys):
    root = folder()
    assert main(["validate", str(root), "--url", live_server.url]) == 2
    err = capsys.readouterr().err
    assert err == (
        f"{shown_path(root / 'manifest.toml')}: Laser SLAM on {BICOCCA}: the dataset {BICOCCA} "
        "has no poseGT yet, and ATE (mandatory) needs one: a BS of this BP instance cannot be "
        "scored until a curator stores it\n1 problem\n"
    )


def test_validate_without_a_portal_says_it_skipped_the_time_checks(
    folder, from_zero, no_config, capsys
):
    root = folder(**{"trajectory.csv": from_zero})
    assert main(["validate", str(root)]) == 0
    out = capsys.readouterr().out
    assert out.splitlines()[-1] == (
        "skipped the checks against the dataset's time span (trajectory, poseGT overlap, REC in "
        "Unix time, ground truth of the BP instance): no portal URL (give --url, or run "
        "`rawseeds-portal login`); the portal makes them on submit"
    )


def test_validate_asks_the_portal_what_a_mapping_bs_needs_on_its_dataset(
    live_server, rawseeds, folder, no_config, capsys
):
    """Bicocca has no corner list: the mapping BP's rule makes ATE mandatory there, so the
    trajectory the manifest may leave out offline is required (the portal's rule, resolved)."""
    store_pose_ground_truth(rawseeds, sources=("extended",))
    text = readme_manifest().replace('bp = "laser"', 'bp = "mapping"', 1)
    text = "\n".join(
        line for line in text.splitlines() if not line.startswith(("trajectory =", "rec ="))
    )
    root = folder(manifest=text, **{"trajectory.csv": None, "rec.csv": None})
    assert main(["validate", str(root)]) == 0  # offline: the manifest's own rules pass
    capsys.readouterr()
    assert main(["validate", str(root), "--url", live_server.url]) == 2
    assert capsys.readouterr().err == (
        f"{shown_path(root / 'manifest.toml')}: files.trajectory (item 13) is required: ATE is "
        f"mandatory for mapping on {BICOCCA}\n1 problem\n"
    )
