"""`manage.py rescore --outdated`: re-score every BS whose current scores come from an older
scoring engine than this one (`scoring.engine.ENGINE_VERSION`), keeping its old scores as
history. The workers do the scoring; the command records the re-scoring and enqueues it, and
prints where to follow it. Running it again while nothing is outdated enqueues nothing.
"""

from __future__ import annotations

from django.core.management.base import BaseCommand, CommandError, CommandParser
from django.template.defaultfilters import pluralize
from django.urls import reverse

from scoring.engine import ENGINE_VERSION
from scoring.outdated import engine_rescoring_start, older_engine_versions, outdated_submissions


class Command(BaseCommand):
    help = "Re-score the BSs scored by an older engine (--outdated), with the current engine."

    def add_arguments(self, parser: CommandParser) -> None:
        parser.add_argument(
            "--outdated",
            action="store_true",
            help="Every BS whose current scores come from an older engine version.",
        )
        parser.add_argument(
            "--dry-run", action="store_true", help="List the outdated BSs; enqueue nothing."
        )
        parser.add_argument("--by", default="manage.py rescore", help="Name stored as starter.")

    def handle(self, *args: object, **options: object) -> None:
        if not options["outdated"]:
            raise CommandError("say which BSs to re-score: --outdated")
        if options["dry_run"]:
            self._list()
            return
        rescoring = engine_rescoring_start(started_by=options["by"])
        if rescoring is None:
            self.stdout.write(f"No BS is scored by an engine older than {ENGINE_VERSION}.")
            return
        url = reverse("groundtruth:rescoring-detail", args=[rescoring.pk])
        self.stdout.write(
            f"Re-scoring {rescoring.total} BS{pluralize(rescoring.total)} with engine "
            f"{ENGINE_VERSION} (re-scoring {rescoring.pk}; progress at {url})."
        )

    def _list(self) -> None:
        outdated = list(outdated_submissions().values_list("pk", "title"))
        older = ", ".join(older_engine_versions()) or "none"
        self.stdout.write(
            f"{len(outdated)} BS{pluralize(len(outdated))} to re-score with engine "
            f"{ENGINE_VERSION} (older engines among the scores: {older})."
        )
        for pk, title in outdated:
            self.stdout.write(f"  {pk}  {title}")
