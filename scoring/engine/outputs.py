"""What a measure leaves besides its JSON: the per-item arrays a score keeps (the portal stores
them with the score; `--save-results` writes them into a results file) and what only its
charts need (`--plot`). numpy only: plotting and saving live in their own modules.

Array names are the portal's, one row per scored item:
- ATE: `t` (M,) s, `errors` (M,) m, `estimate_xy` and `ground_truth_xy` (M, 2) m in the GT
  frame, `rotation_errors` (M,) rad where the poseGT has orientation.
- RPE: `t1`, `t2` (K,) s, `translation_errors` (K,) m, `rotation_errors` (K,) rad.
- ME: `gt_a`, `gt_b` (P,) ids (text), `d_gt`, `d` (P,) m, `normalized` (P,).
- SLE: `t` (S,) s, `errors` (S,) m, `run` (S,) run index, `rotation_errors` (S,) rad.
- REC: `t` (R,) s, `running_time` (R,) s, `fitted` (R,) s (a·t^b at t).
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # types only: `rawseeds-score rec` need not import the other measures
    from scoring.engine.align import RT
    from scoring.engine.ate import ATEResult
    from scoring.engine.data import Associations, Landmarks, Trajectory
    from scoring.engine.me import MEResult
    from scoring.engine.rec import RECResult
    from scoring.engine.rpe import RPEResult
    from scoring.engine.sle import SLEResult

MEASURES = ("ate", "rpe", "me", "sle", "rec")


@dataclass(frozen=True)
class MeasureOutput:
    """One measure's result as the command line keeps it.

    measure: one of MEASURES; summary: the JSON block printed for it; arrays: its per-item
    arrays (above); context: what only its charts need, never saved (the poseGT's whole line,
    the map's files).
    """

    measure: str
    summary: Mapping[str, object]
    arrays: Mapping[str, np.ndarray]
    context: Mapping[str, object] = field(default_factory=dict)


def json_default(value: object) -> object:
    """numpy numbers and arrays as JSON (`json.dump(..., default=json_default)`)."""
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    if isinstance(value, np.ndarray):
        return value.tolist()
    raise TypeError(f"not JSON serialisable: {type(value).__name__}")


def ate_arrays(result: ATEResult) -> dict[str, np.ndarray]:
    arrays = {
        "t": result.t,
        "errors": result.errors,
        "estimate_xy": result.estimate_xy,
        "ground_truth_xy": result.ground_truth_xy,
    }
    if result.rotation_errors is not None:
        arrays["rotation_errors"] = result.rotation_errors
    return arrays


def rpe_arrays(result: RPEResult) -> dict[str, np.ndarray]:
    return {
        "t1": result.t1,
        "t2": result.t2,
        "translation_errors": result.translation_errors,
        "rotation_errors": result.rotation_errors,
    }


def me_arrays(result: MEResult) -> dict[str, np.ndarray]:
    return {
        "gt_a": result.gt_a,
        "gt_b": result.gt_b,
        "d_gt": result.d_gt,
        "d": result.d,
        "normalized": result.normalized_values,
    }


def sle_arrays(result: SLEResult) -> dict[str, np.ndarray]:
    arrays = {"t": result.t, "errors": result.errors, "run": result.run_of_error}
    if result.rotation_errors is not None:
        arrays["rotation_errors"] = result.rotation_errors
    return arrays


def rec_arrays(result: RECResult) -> dict[str, np.ndarray]:
    return {"t": result.t, "running_time": result.running_time, "fitted": result.fitted(result.t)}


def ate_output(
    result: ATEResult, ground_truth: Trajectory, summary: Mapping[str, object]
) -> MeasureOutput:
    """ATE's output; its charts draw the estimate over the whole poseGT line."""
    context = {
        "gt_t": ground_truth.t,
        "gt_xy": ground_truth.xy,
        "gt_name": Path(ground_truth.name).name,
    }
    return MeasureOutput("ate", summary, ate_arrays(result), context)


def me_output(
    result: MEResult,
    summary: Mapping[str, object],
    *,
    features: Landmarks,
    corners: Landmarks,
    associations: Associations,
    rt: RT | None,
) -> MeasureOutput:
    """ME's output; its map chart moves the features with `rt` (None: no map)."""
    context: dict[str, object] = {}
    if rt is not None:
        context = {"features": features, "corners": corners, "associations": associations}
        context["rt"] = rt
    return MeasureOutput("me", summary, me_arrays(result), context)
