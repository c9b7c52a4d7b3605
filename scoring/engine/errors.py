"""The engine's one exception hierarchy.

Every error names the file and line it comes from where there is one, so that the form, the
API and the command line can all show `file:line: reason` without knowing the engine's insides.
"""

from __future__ import annotations


class ScoringError(Exception):
    """Base of every error the engine raises on purpose."""

    def __init__(self, reason: str, *, file: str | None = None, line: int | None = None):
        self.reason = reason
        self.file = file
        self.line = line
        super().__init__(str(self))

    def __str__(self) -> str:
        if self.file is not None and self.line is not None:
            return f"{self.file}:{self.line}: {self.reason}"
        if self.file is not None:
            return f"{self.file}: {self.reason}"
        return self.reason

    def to_dict(self) -> dict[str, object]:
        return {"file": self.file, "line": self.line, "reason": self.reason}


class FormatError(ScoringError):
    """A file does not follow its format; `line` is 1-based, counting every line of the file."""


class MeasureError(ScoringError):
    """Valid files that cannot be scored together (no overlap in time, unknown ids, ...)."""
