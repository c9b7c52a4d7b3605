"""Changes to Benchmark Solutions: the only code that writes a Submission or its files.

Every function takes keyword arguments, checks who may do it and in which state, and raises
`SubmissionError` (or the engine's `FormatError` for a bad file) with the field it concerns,
so that the form, the API and the command line show the same texts.

One module per use case: details.py (the rules of the details), files.py (uploads, attach all
or nothing), drafts.py (create, update, delete, copy), submit.py (the quota, the required
items, submit), publish.py (publish, hide), request_keys.py (Idempotency-Keys); errors.py and
ownership.py serve them all. This package's names are the public API.
"""

from submissions.services.details import CORRESPONDING, Details, details_problems
from submissions.services.drafts import (
    COPYABLE,
    submission_copy,
    submission_create,
    submission_create_complete,
    submission_create_draft,
    submission_delete_draft,
    submission_update,
)
from submissions.services.errors import (
    SubmissionError,
    SubmissionInvalid,
    SubmissionPermissionError,
)
from submissions.services.files import (
    KIDNAP_TOLERANCE_S,
    NO_FILES,
    Attached,
    RunUpload,
    Upload,
    submission_file_attach,
    submission_run_attach,
    submission_uploads_attach,
)
from submissions.services.publish import submission_hide, submission_publish
from submissions.services.request_keys import (
    IdempotencyKey,
    RequestAnswered,
    RequestKeyReused,
    request_key_answer,
    request_key_claim,
    request_keys_prune,
)
from submissions.services.robots import (
    ROBOTS_FIELD,
    RobotUpload,
    submission_robot_attach,
    submission_robot_rt_update,
)
from submissions.services.submit import (
    SubmissionQuotaExceeded,
    missing_items,
    submission_quota_check,
    submission_submit,
)

__all__ = [
    "COPYABLE",
    "CORRESPONDING",
    "KIDNAP_TOLERANCE_S",
    "NO_FILES",
    "ROBOTS_FIELD",
    "Attached",
    "Details",
    "IdempotencyKey",
    "RequestAnswered",
    "RequestKeyReused",
    "RobotUpload",
    "RunUpload",
    "SubmissionError",
    "SubmissionInvalid",
    "SubmissionPermissionError",
    "SubmissionQuotaExceeded",
    "Upload",
    "details_problems",
    "missing_items",
    "request_key_answer",
    "request_key_claim",
    "request_keys_prune",
    "submission_copy",
    "submission_create",
    "submission_create_complete",
    "submission_create_draft",
    "submission_delete_draft",
    "submission_file_attach",
    "submission_hide",
    "submission_publish",
    "submission_quota_check",
    "submission_robot_attach",
    "submission_robot_rt_update",
    "submission_run_attach",
    "submission_submit",
    "submission_update",
    "submission_uploads_attach",
]
