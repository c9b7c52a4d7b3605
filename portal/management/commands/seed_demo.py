"""`manage.py seed_demo`: the synthetic demo benchmark (portal.demo), idempotent.

Prints a line per location, dataset, set of BP instances and ground-truth version it created
or found already present; a second run finds everything and changes nothing.
"""

from __future__ import annotations

import time

from django.core.management.base import BaseCommand, CommandError

from portal.demo import DemoError, demo_benchmark_seed, demo_solutions_seed


class Command(BaseCommand):
    help = (
        "Create the demo benchmark: synthetic locations, datasets and ground truth made by the "
        "scoring engine's generator (not RAWSEEDS data). Safe to run again."
    )

    def handle(self, *args: object, **options: object) -> None:
        started = time.perf_counter()
        try:
            result = demo_benchmark_seed(stdout=self.stdout)
            solutions = demo_solutions_seed(stdout=self.stdout)
        except DemoError as error:
            raise CommandError(str(error)) from None
        self.stdout.write(
            f"demo benchmark (synthetic): {len(result.created)} created, "
            f"{len(result.present)} already present, {len(solutions)} demo BSs, "
            f"in {time.perf_counter() - started:.1f} s"
        )
