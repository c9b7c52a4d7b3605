"""Computing and storing the measures of one BS from its material and the ground truth: what
scoring (`scoring.services`) and re-scoring (`scoring.rescoring`) both run, each under its own
lease (`scoring.lease`). Each measure is one module of the registry (`scoring.measures`); a
score is stored once per GT versions and engine (`scoring.measures.run`)."""

from __future__ import annotations

from collections.abc import Callable

from scoring import measures
from scoring.material import GroundTruth, Material
from scoring.measures.run import MeasureRun, Outcome
from scoring.models import Score
from submissions.models import Submission

__all__ = ["Outcome", "score_measures"]


def score_measures(
    *,
    submission: Submission,
    material: Material,
    truth: GroundTruth,
    outcome: Outcome,
    step: Callable[[str], None],
    known: dict[tuple[str, str, str], Score] | None = None,
    defer: bool = False,
) -> None:
    """Compute and store every registered measure the BS has material for, against `truth`,
    in the registry's order (ATE first: RPE and SLE use its headline RT).

    `step(measure)` is called before each measure: it shows progress and renews the caller's
    lease, and raises TakenOver when another worker has taken the work over. Files are parsed
    only for the measures that are computed. `known`: the BS's scores with this engine by
    (measure, poseGT source, GT key), read beforehand (`MeasureRun.known`). `defer`: new
    scores are left in `outcome.unsaved` for the caller to save (`MeasureRun.defer`).
    """
    run = MeasureRun(
        submission=submission,
        material=material,
        truth=truth,
        outcome=outcome,
        known=known,
        defer=defer,
    )
    for spec in measures.registered():
        step(spec.key)
        spec.score(run)
