"""What groundtruth does on its own signal: a component's amended poseGT checks again every
multi-robot dataset it is part of (connected by `GroundTruthConfig.ready`)."""

from __future__ import annotations

from django.dispatch import receiver

from groundtruth.models import GroundTruthKind, GroundTruthVersion
from groundtruth.multirobot import multirobot_datasets_of_component, multirobot_verdict_refresh
from groundtruth.signals import version_stored


@receiver(version_stored, dispatch_uid="groundtruth-multirobot-check")
def multirobot_check_on_version_stored(*, version: GroundTruthVersion, **kwargs: object) -> None:
    """Store the verdict of D4.1's check, with the new version, for each multi-robot dataset
    whose component's poseGT it amends; in the version's transaction, so the verdict commits
    with it. The check is bounded (groundtruth.multirobot) and deletes nothing: an
    inconsistent dataset keeps its instances and BSs, and its pages say the verdict."""
    series = version.series
    if series.kind != GroundTruthKind.POSE:
        return
    for dataset in multirobot_datasets_of_component(series.dataset):
        multirobot_verdict_refresh(dataset=dataset)
