"""What scoring does when the apps below it change: they send signals, scoring listens here
(connected by `ScoringConfig.ready`), so that they need not import scoring."""

from __future__ import annotations

from django.contrib.auth.models import AbstractBaseUser
from django.dispatch import receiver

from groundtruth.models import GroundTruthVersion
from groundtruth.signals import version_stored
from scoring import rescoring


@receiver(version_stored, dispatch_uid="scoring-rescore-new-version")
def rescore_on_version_stored(
    *,
    version: GroundTruthVersion,
    author: AbstractBaseUser | None,
    author_name: str,
    **kwargs: object,
) -> None:
    """Every new ground-truth version re-scores the BSs it affects, whichever path stored it
    (the pages, the API, import_rawseeds, the demo): recorded in the version's transaction,
    the workers' tasks sent on its commit."""
    started_by = author.get_username() if author is not None else author_name
    rescoring.rescoring_start(version=version, started_by=started_by)
