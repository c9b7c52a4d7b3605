"""The errors of the changes to a BS."""

from __future__ import annotations

from portal.errors import DomainError


class SubmissionError(DomainError):
    """A change of a BS that cannot be made; `field` names the form field or item concerned."""

    def __init__(self, message: str, *, field: str | None = None, code: str = "invalid"):
        super().__init__(message)
        self.message = message
        self.field = field
        self.code = code


class SubmissionPermissionError(SubmissionError):
    def __init__(self, message: str = "only the author of a BS may change it"):
        super().__init__(message, code="permission_denied")


class SubmissionInvalid(SubmissionError):
    """Every problem of a BS's details at once (each a SubmissionError with its field), so
    that the form and the API list them all instead of one per save."""

    def __init__(self, problems: list[SubmissionError]):
        super().__init__(
            "; ".join(problem.message for problem in problems),
            field=problems[0].field,
            code=problems[0].code,
        )
        self.problems = problems
