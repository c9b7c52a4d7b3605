"""What the portal shows of an uploaded file's name (BS items, SLE runs, ground truth)."""

from __future__ import annotations

# Bidirectional embeddings, overrides, isolates and marks: they make `gpj.exe` look like
# `exe.jpg` in a page or an error message.
BIDI_CONTROLS = frozenset("\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069\u200e\u200f")
MAX_SHOWN = 120


def safe_display_name(name: str) -> str:
    """The submitter's file name, for display only: no path, no control or bidi characters."""
    base = name.replace("\\", "/").rsplit("/", 1)[-1]
    cleaned = "".join(ch for ch in base if ch.isprintable() and ch not in BIDI_CONTROLS)
    cleaned = cleaned.strip() or "upload"
    return cleaned[:MAX_SHOWN]
