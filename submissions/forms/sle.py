"""The SLE step's form: the localization algorithm, and one run per (localization dataset,
kidnap timestamp), as files or as one zip (sle_archive.py reads it)."""

from __future__ import annotations

from dataclasses import dataclass, field

from django import forms

from catalog.models import Dataset
from groundtruth.models import GroundTruthKind, GroundTruthVersion
from groundtruth.parsing import KidnapSet
from groundtruth.selectors import series_current_version, version_parse
from submissions.forms.steps import ItemFileField, StepForm
from submissions.models import Item, LocalizationRun, Submission
from submissions.services import KIDNAP_TOLERANCE_S

SLE_ARCHIVE_LAYOUT = "<dataset key>/<kidnap timestamp>.csv"


@dataclass
class RunSlot:
    """One expected SLE run: a kidnap timestamp of a localization dataset."""

    dataset: Dataset
    kidnap: float
    number: int
    stored: LocalizationRun | None = None

    @property
    def field_name(self) -> str:
        return f"run-{self.dataset.pk}-{self.number}"

    @property
    def kidnap_text(self) -> str:
        return f"{self.kidnap:.6f}"

    @property
    def member_name(self) -> str:
        return f"{self.dataset.key}/{self.kidnap_text}.csv"


@dataclass
class LocalizationDataset:
    dataset: Dataset
    slots: list[RunSlot] = field(default_factory=list)
    kidnaps_version: GroundTruthVersion | None = None


def _kidnaps(dataset: Dataset) -> tuple[GroundTruthVersion | None, list[float]]:
    series = dataset.gt_series.filter(kind=GroundTruthKind.KIDNAPS).first()
    version = series_current_version(series) if series is not None else None
    if version is None:
        return None, []
    parsed = version_parse(version)
    if not isinstance(parsed, KidnapSet):
        return version, []
    return version, [float(t) for t in parsed.t]


def localization_datasets(submission: Submission) -> list[LocalizationDataset]:
    """The other datasets of the BS's location, each with its current kidnap timestamps and
    the run stored for each (matched within KIDNAP_TOLERANCE_S)."""
    own = submission.bp_instance.dataset
    runs = list(submission.localization_runs.select_related("dataset"))
    result = []
    for dataset in Dataset.objects.filter(location=own.location_id).exclude(pk=own.pk):
        version, kidnaps = _kidnaps(dataset)
        entry = LocalizationDataset(dataset=dataset, kidnaps_version=version)
        for number, kidnap in enumerate(kidnaps, start=1):
            stored = next(
                (
                    run
                    for run in runs
                    if run.dataset_id == dataset.pk
                    and abs(run.kidnap - kidnap) <= KIDNAP_TOLERANCE_S
                ),
                None,
            )
            entry.slots.append(RunSlot(dataset, kidnap, number, stored))
        result.append(entry)
    return result


class RunFileField(forms.FileField):
    def __init__(self, slot: RunSlot) -> None:
        self.slot = slot
        super().__init__(
            label=f"{slot.dataset.key} · kidnap {slot.number} at {slot.kidnap_text}",
            required=False,
            allow_empty_file=True,
        )
        self.widget.attrs["aria-label"] = self.label


class SLEForm(StepForm):
    sle_algorithm = ItemFileField(
        Item.SLE_ALGORITHM,
        label="SLE · The localization algorithm",
        note="The algorithm that localized the robot in your map from each kidnap timestamp.",
    )
    sle_archive = forms.FileField(
        label="All runs in one zip archive",
        required=False,
        allow_empty_file=True,
        help_text=(
            f"A zip whose members are {SLE_ARCHIVE_LAYOUT}: a folder per localization dataset, "
            "a file per kidnap timestamp, named by the timestamp as listed below."
        ),
    )

    def __init__(
        self, *args: object, datasets: list[LocalizationDataset], **kwargs: object
    ) -> None:
        super().__init__(*args, **kwargs)
        self.slots = [slot for entry in datasets for slot in entry.slots]
        for slot in self.slots:
            self.fields[slot.field_name] = RunFileField(slot)
