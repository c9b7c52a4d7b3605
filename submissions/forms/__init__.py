"""The forms of the multi-step BS form (submissions/views/form*.py), one per step.

The forms only collect and shape what the submitter typed and uploaded: every check of a file
and every rule of a BS is made by `submissions.services` (and `submissions.validation`, which
uses the scoring engine's readers), so that the form, the API and the command line refuse the
same things with the same `file:line: reason` texts.

File fields are never required here: a draft is saved piece by piece, and what a BS still lacks
is said by `services.missing_items` (and enforced by `services.submission_submit`). Empty files
are let through to the services, which refuse them with their name and line.

The SLE archive (`read_sle_archive`) has a documented layout::

    <dataset key>/<kidnap timestamp>.csv

one member per localization run: the folder is the localization dataset's key (another dataset
of the BS's location, e.g. `Bicocca_2009-02-26a`), the file name is the kidnap timestamp the
run starts at, in Unix seconds as the dataset's kidnap list gives it (e.g.
`1235676452.208540.csv`; matched within a microsecond), and the content is a trajectory
`timestamp x y theta` in the map's frame. Folder entries are allowed; nothing else is.

steps.py holds the forms of the first steps and the item file field, sle.py the SLE step's,
sle_archive.py the reading of its zip; this package's names are the forms' public API.
"""

from submissions.forms.sle import (
    SLE_ARCHIVE_LAYOUT,
    LocalizationDataset,
    RunFileField,
    RunSlot,
    SLEForm,
    localization_datasets,
)
from submissions.forms.sle_archive import SPOOL_IN_MEMORY_BYTES, read_sle_archive
from submissions.forms.steps import (
    DetailsForm,
    ItemFileField,
    MapForm,
    MethodForm,
    StepForm,
    TrajectoryForm,
    dataset_streams,
    mapping_versions,
)

__all__ = [
    "SLE_ARCHIVE_LAYOUT",
    "SPOOL_IN_MEMORY_BYTES",
    "DetailsForm",
    "ItemFileField",
    "LocalizationDataset",
    "MapForm",
    "MethodForm",
    "RunFileField",
    "RunSlot",
    "SLEForm",
    "StepForm",
    "TrajectoryForm",
    "dataset_streams",
    "localization_datasets",
    "mapping_versions",
    "read_sle_archive",
]
