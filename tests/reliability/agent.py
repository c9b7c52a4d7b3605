"""Seeds a private database for the fault-injection tests: `python -m tests.reliability.agent`.

Runs as its own process with the portal's test settings pointed at the private servers (the
test process's own Django talks to the suite's shared test database). It stores a long
synthetic poseGT for one dataset, writes two estimates of it, and makes a submitter with an
API token; it prints what the tests need as JSON.
"""

from __future__ import annotations

import argparse
import io
import json
from pathlib import Path

import numpy as np

DATASET = "Bicocca_2009-02-26a"
T0 = 1.2356e9


def _path(t: np.ndarray) -> np.ndarray:
    s = (t - T0) / 90.0
    return np.column_stack([30 * np.cos(s), 15 * np.sin(2 * s), np.sin(s)])


def _csv(t: np.ndarray, poses: np.ndarray) -> bytes:
    out = io.StringIO()
    np.savetxt(out, np.column_stack([t, poses]), fmt="%.6f", delimiter=", ")
    return out.getvalue().encode()


def seed(folder: Path, hours: float) -> dict[str, object]:
    import django

    django.setup()
    from catalog.models import Dataset
    from groundtruth.models import GroundTruthKind
    from groundtruth.services import ground_truth_amend, ground_truth_series_get_or_create
    from portal.tokens import token_create
    from tests.factories import UserFactory

    rng = np.random.default_rng(7)
    # As tests/scoring/test_worker.py: a 50 Hz poseGT and a 75 Hz estimate over all of it
    # take seconds to score, long enough to kill a worker or cut a link mid-way.
    gt_t = T0 + np.arange(int(3600 * hours * 50)) / 50.0
    series = ground_truth_series_get_or_create(
        kind=GroundTruthKind.POSE, dataset=Dataset.objects.get(key=DATASET), source="extended"
    )
    ground_truth_amend(
        series=series, content=_csv(gt_t, _path(gt_t)), file_name="gt.csv", author=None
    )
    heavy_t = T0 + 0.003 + np.arange(int(3600 * hours * 75)) / 75.0
    light_t = T0 + 0.003 + np.arange(600) / 10.0  # one minute: scored in a moment
    for name, t in (("heavy.csv", heavy_t), ("light.csv", light_t)):
        noisy = _path(t) + rng.normal(0, 0.05, (len(t), 3))
        (folder / name).write_bytes(_csv(t, noisy))
    owner = UserFactory(username="faults", email="faults@example.org")
    _, key = token_create(user=owner, name="fault-injection")
    return {"token": key, "owner": owner.pk, "dataset": DATASET}


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("folder", type=Path, help="where the estimates are written")
    parser.add_argument("--hours", type=float, default=1.0)
    args = parser.parse_args()
    print(json.dumps(seed(args.folder, args.hours)))


if __name__ == "__main__":
    main()
