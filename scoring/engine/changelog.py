"""The engine's changelog (`CHANGELOG.md` beside this module): one `## VERSION` section per
engine version, saying what changed in the numbers. Read by the re-scoring pages and checked
by the tests (every `ENGINE_VERSION` has an entry)."""

from __future__ import annotations

import re
from pathlib import Path

CHANGELOG = Path(__file__).with_name("CHANGELOG.md")
_HEADING = re.compile(r"^## +(\S+)\s*$", re.MULTILINE)


def changelog_entries(text: str | None = None) -> dict[str, str]:
    """Version → the text of its section (stripped), in the file's order; `text` defaults to
    the file (empty when it is not installed, e.g. a wheel built without it)."""
    if text is None:
        text = CHANGELOG.read_text(encoding="utf-8") if CHANGELOG.is_file() else ""
    headings = list(_HEADING.finditer(text))
    ends = [h.start() for h in headings[1:]] + [len(text)] * bool(headings)
    return {h.group(1): text[h.end() : end].strip() for h, end in zip(headings, ends, strict=True)}


def changelog_entry(version: str) -> str | None:
    """The section of `version`, None when it has none."""
    return changelog_entries().get(version)
