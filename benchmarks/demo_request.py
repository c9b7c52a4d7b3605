"""examples/demo-submission as the API takes it, read once: what the load benchmark's
submitters (locustfile.py) and benchmarks/api_submit.py send."""

from __future__ import annotations

import json
import tomllib
from pathlib import Path


def demo_submission(folder: Path) -> tuple[dict, list[tuple[str, str, bytes]], str]:
    """(details, files as (field, file name, bytes), the SLE runs' JSON) of the BS in
    `folder` (its manifest.toml and files)."""
    manifest = tomllib.loads((folder / "manifest.toml").read_text())
    rt = manifest["rt"]
    details = {
        "title": manifest["title"],
        "authors": manifest["authors"],
        "corresponding": manifest["contact"]["corresponding"],
        "faculty": None,
        "bp": manifest["bp"],
        "dataset": manifest["dataset"],
        "sensors": manifest["sensors"],
        "scale_known": manifest["scale_known"],
        "features_derived": "feature_procedure" in manifest["files"],
        "trajectory_interpolated": "interpolation" in manifest["files"],
        "rt": {"source": rt["source"], "x": rt["x"], "y": rt["y"], "theta": rt["theta"]},
        "mapping_gt_version": manifest["mapping_gt_version"],
        "draft": False,
    }
    uploads = list(manifest["files"].items())
    uploads.append(("sle_algorithm", manifest["sle"]["algorithm"]))
    runs = manifest["sle"]["runs"]
    uploads += [(f"sle_run_{n}", run["trajectory"]) for n, run in enumerate(runs)]
    files = [(name, Path(path).name, (folder / path).read_bytes()) for name, path in uploads]
    sle_runs = json.dumps([{"dataset": r["dataset"], "kidnap": r["kidnap"]} for r in runs])
    return details, files, sle_runs
