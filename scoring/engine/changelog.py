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


def changelog_blocks(entry: str) -> list[tuple[str, list[str]]]:
    """An entry's paragraphs (`("p", [text])`) and bullet lists (`("ul", [item, ...])`), hard
    line wraps joined, for a page to show without a Markdown library."""
    blocks = []
    for chunk in re.split(r"\n\s*\n", entry.strip()):
        items = re.split(r"(?m)^- +", chunk)
        if chunk.startswith("- "):
            blocks.append(("ul", [" ".join(item.split()) for item in items if item.strip()]))
        elif chunk.strip():
            blocks.append(("p", [" ".join(chunk.split())]))
    return blocks
