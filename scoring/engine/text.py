"""Text one person types and others see: what is refused, and how the client shows the rest.

A title, an author or a contact name is shown on other people's pages and terminals. A
control character there (ESC, BEL, backspace, CR, ...) drives a terminal (clear the screen,
set the window title, plant a hidden hyperlink) or splits a CSV line; a bidi override
(U+202A–U+202E, U+2066–U+2069) reverses what follows it on a page. The portal, its API and
`rawseeds-portal validate` refuse them all with `text_problem`'s words; what comes from a
server anyway (a BS stored before this rule) is printed by the client with `visible`.

Standard library only: the portal and the command-line client share it.
"""

from __future__ import annotations

import re
import unicodedata

# The explicit bidi embeddings, overrides and isolates, and the invisible marks that steer
# them (LRM, RLM, ALM).
BIDI_CONTROLS = frozenset(
    "\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069\u200e\u200f\u061c"
)
# Unicode's line and paragraph separators end a line where no newline is seen.
_LINE_SEPARATORS = frozenset("\u2028\u2029")
_NAMES = {
    "\x00": "NUL",
    "\x07": "BEL",
    "\x08": "backspace",
    "\t": "tab",
    "\n": "line feed",
    "\r": "carriage return",
    "\x1b": "ESC",
    "\x7f": "DEL",
}


# Unicode's Cc category is exactly U+0000–U+001F and U+007F–U+009F.
_UNSAFE = re.compile(
    "[\x00-\x1f\x7f-\x9f" + "".join(sorted(BIDI_CONTROLS | _LINE_SEPARATORS)) + "]"
)


def character_name(ch: str) -> str:
    """`U+001B (ESC)`, `U+202E (RIGHT-TO-LEFT OVERRIDE)`: a character as a message names it."""
    name = _NAMES.get(ch) or unicodedata.name(ch, "control character")
    return f"U+{ord(ch):04X} ({name})"


def text_problem(text: str, *, what: str) -> str | None:
    """Why `text` (the value of `what`, e.g. "title") cannot be stored, or None.

    Refused: every C0 and C1 control character (tab and newlines too: these are one-line
    items), DEL, the bidi controls and the line and paragraph separators.
    """
    match = _UNSAFE.search(text)
    if match is None:
        return None
    return (
        f"{what}: holds the control character {character_name(match.group())} at character "
        f"{match.start() + 1}; control and bidirectional-override characters are not allowed"
    )


_SHORT_ESCAPES = {"\t": "\\t", "\n": "\\n", "\r": "\\r"}


def _escaped(ch: str) -> str:
    if ch in _SHORT_ESCAPES:
        return _SHORT_ESCAPES[ch]
    code = ord(ch)
    return f"\\x{code:02x}" if code < 0x100 else f"\\u{code:04x}"


def visible(text: str, *, keep_newlines: bool = True) -> str:
    """`text` safe to write to a terminal: each control or bidi character written as its
    Python escape (`\\x1b`, `\\u202e`), so that it is seen and never acts; with
    `keep_newlines` a line feed stays a line feed (the client's own line breaks)."""
    if keep_newlines:
        return _UNSAFE.sub(lambda m: "\n" if m.group() == "\n" else _escaped(m.group()), text)
    return _UNSAFE.sub(lambda m: _escaped(m.group()), text)
