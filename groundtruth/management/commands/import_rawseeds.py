"""`manage.py import_rawseeds DIR`: import a RAWSEEDS session folder as the datasets publish it.

The folder is named after the session (e.g. `Bicocca_2009-02-25b`) and holds some of
`SESSION-GROUNDTRUTH.csv`, `SESSION-GT-extended.csv`, `SESSION-GPS.csv`, `SESSION.relations`
and `SESSION.kidnaps` (one timestamp per line; RAWSEEDS did not publish these, curators do).
Every file is read with the engine first: one bad file stops the import with its file and line
and nothing is stored. A file identical to the current version is skipped, so the import can
be run again safely.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from django.core.management.base import BaseCommand, CommandError, CommandParser
from django.template.defaultfilters import pluralize

from catalog.models import Dataset, PoseSource
from groundtruth.models import GroundTruthKind
from groundtruth.parsing import parse
from groundtruth.selectors import series_current_version
from groundtruth.services import (
    GroundTruthError,
    ground_truth_amend,
    ground_truth_series_get_or_create,
)
from scoring.engine.errors import FormatError
from scoring.selectors import version_rescoring


def rawseeds_files(session: str) -> dict[str, tuple[str, str]]:
    """File name → (kind, poseGT source) for the files a RAWSEEDS session publishes."""
    return {
        f"{session}-GROUNDTRUTH.csv": (GroundTruthKind.POSE, PoseSource.GROUNDTRUTH),
        f"{session}-GT-extended.csv": (GroundTruthKind.POSE, PoseSource.EXTENDED),
        f"{session}-GPS.csv": (GroundTruthKind.POSE, PoseSource.GPS),
        f"{session}.relations": (GroundTruthKind.RELATIONS, ""),
        f"{session}.kidnaps": (GroundTruthKind.KIDNAPS, ""),
    }


class Command(BaseCommand):
    help = "Import the ground truth of a RAWSEEDS session folder (named after the session)."

    def add_arguments(self, parser: CommandParser) -> None:
        parser.add_argument("folder", type=Path)
        parser.add_argument(
            "--justification",
            default="",
            help="Required when a file amends an already imported version.",
        )
        parser.add_argument("--author", default="RAWSEEDS import", help="Name stored as author.")

    def handle(self, *args: object, **options: object) -> None:
        folder: Path = options["folder"]
        if not folder.is_dir():
            raise CommandError(f"{folder}: not a folder")
        session = folder.resolve().name
        dataset = Dataset.objects.filter(key=session).first()
        if dataset is None:
            known = ", ".join(Dataset.objects.values_list("key", flat=True))
            raise CommandError(f"{folder}: {session} is not a dataset of the catalog ({known})")
        known_files = rawseeds_files(session)
        taken: list[tuple[Path, str, str, bytes]] = []
        for path in sorted(folder.iterdir()):
            if path.name not in known_files:
                self.stdout.write(f"ignored {path.name}: not a RAWSEEDS ground-truth file")
                continue
            kind, source = known_files[path.name]
            content = path.read_bytes()
            try:
                parse(kind, content, name=path.name)
            except FormatError as error:
                raise CommandError(f"{error} (nothing imported)") from None
            taken.append((path, kind, source, content))
        if not taken:
            raise CommandError(f"{folder}: no RAWSEEDS ground-truth file of {session}")
        for path, kind, source, content in taken:
            self._store(dataset, path, kind, source, content, options)

    def _store(
        self,
        dataset: Dataset,
        path: Path,
        kind: str,
        source: str,
        content: bytes,
        options: dict[str, object],
    ) -> None:
        series = ground_truth_series_get_or_create(kind=kind, dataset=dataset, source=source)
        current = series_current_version(series)
        if current is not None and current.sha256 == hashlib.sha256(content).hexdigest():
            self.stdout.write(f"skipped {path.name}: already {series} v{current.number}")
            return
        try:
            amendment = ground_truth_amend(
                series=series,
                content=content,
                file_name=path.name,
                author=None,
                author_name=str(options["author"]),
                justification=str(options["justification"]),
            )
        except GroundTruthError as error:
            raise CommandError(f"{path.name}: {error}") from None
        if source and source not in dataset.pose_sources:
            dataset.pose_sources = [*dataset.pose_sources, source]
            dataset.save(update_fields=["pose_sources"])
        version = amendment.version
        rescoring = version_rescoring(version=version)
        rescored = (
            f"; re-scoring {rescoring.total} BS{pluralize(rescoring.total)}" if rescoring else ""
        )
        self.stdout.write(
            f"took {path.name} as {series} v{version.number}: {version.rows} records{rescored}"
        )
