"""Text as plain `pdflatex` sets it, whatever a title holds.

The score table's LaTeX export goes into papers, so it must compile with the default fonts
(OT1 Computer Modern, no package beyond booktabs) and never let a title act as LaTeX: a
special character is escaped, a control character or a line break becomes a space (a CR
would end a `%` comment line), a character the default fonts cannot set is transliterated
after NFKC (`＝` → `=`, `é` → `\\'{e}`, `ß` → `\\ss{}`, `σ` → `$\\sigma$`) and anything left
is a `?`: LaTeX stops with "Unicode character not set up" on every other non-ASCII letter.
"""

from __future__ import annotations

import re
import unicodedata
from functools import lru_cache

SPECIALS = {
    "\\": r"\textbackslash{}",
    "&": r"\&",
    "%": r"\%",
    "$": r"\$",
    "#": r"\#",
    "_": r"\_",
    "{": r"\{",
    "}": r"\}",
    "~": r"\textasciitilde{}",
    "^": r"\textasciicircum{}",
    # `[` first in a cell would be read as the optional argument of the `\\` before it.
    "[": "{[}",
    "]": "{]}",
    # OT1 has other glyphs at these places (¡, ¿, —).
    "<": r"\textless{}",
    ">": r"\textgreater{}",
    "|": r"\textbar{}",
}
# Combining marks that OT1 sets as accents over or under an ASCII letter.
_ACCENTS = {
    "\u0300": "`",
    "\u0301": "'",
    "\u0302": "^",
    "\u0303": "~",
    "\u0304": "=",
    "\u0306": "u",
    "\u0307": ".",
    "\u0308": '"',
    "\u030a": "r",
    "\u030b": "H",
    "\u030c": "v",
    "\u0323": "d",
    "\u0327": "c",
    "\u0331": "b",
}
_LETTERS = {
    "ß": r"\ss{}",
    "æ": r"\ae{}",
    "Æ": r"\AE{}",
    "œ": r"\oe{}",
    "Œ": r"\OE{}",
    "ø": r"\o{}",
    "Ø": r"\O{}",
    "ł": r"\l{}",
    "Ł": r"\L{}",
    "ı": r"\i{}",
    "ȷ": r"\j{}",
    "đ": "d",
    "Đ": "D",
    "ð": "d",
    "Ð": "D",
    "þ": "th",
    "Þ": "Th",
    "ħ": "h",
    "Ħ": "H",
    "‘": "`",
    "’": "'",
    "‚": ",",
    "“": "``",
    "”": "''",
    "„": ",,",
    "‐": "-",
    "‑": "-",
    "‒": "-",
    "–": "--",
    "—": "---",
    "―": "---",
    "−": "$-$",
    "⁄": "/",
    "•": r"$\bullet$",
    "·": r"$\cdot$",
    "«": r"$\ll$",
    "»": r"$\gg$",
    "¡": "!`",
    "¿": "?`",
    "§": r"\S{}",
    "¶": r"\P{}",
    "©": r"\copyright{}",
    "®": "(R)",
    "£": r"\pounds{}",
    "€": "EUR",
    "°": r"$^\circ$",
    "±": r"$\pm$",
    "×": r"$\times$",
    "÷": r"$\div$",
}
_GREEK = (
    "alpha beta gamma delta epsilon zeta eta theta iota kappa lambda mu nu xi o pi rho "
    "varsigma sigma tau upsilon phi chi psi omega"
).split()
_GREEK_CAPITALS = (
    "A B Gamma Delta E Z H Theta I K Lambda M N Xi O Pi P - Sigma T Upsilon Phi X Psi Omega"
)
for _offset, _name in enumerate(_GREEK):
    _LETTERS[chr(0x3B1 + _offset)] = "o" if _name == "o" else rf"$\{_name}$"
for _offset, _name in enumerate(_GREEK_CAPITALS.split()):
    if _name != "-":  # U+03A2 is unassigned
        _LETTERS[chr(0x391 + _offset)] = rf"$\{_name}$" if len(_name) > 1 else _name

_ASCII_UNSAFE = re.compile(r"[\\&%$#_{}~^\[\]<>|\x00-\x1f\x7f]")
_NON_ASCII = re.compile(r"[^\x00-\x7f]")
_REPLACEMENT = "?"


def _ascii(match: re.Match[str]) -> str:
    char = match.group()
    return SPECIALS.get(char, " ")  # a control character: a space


@lru_cache(maxsize=4096)
def _other(char: str) -> str:
    """A non-ASCII character (after NFKC) as OT1 sets it."""
    if char in _LETTERS:
        return _LETTERS[char]
    category = unicodedata.category(char)
    if category in ("Zs", "Zl", "Zp", "Cc"):
        return " "
    if category == "Cf" or category == "Mn":  # invisible: bidi marks, joiners; a lone mark
        return ""
    base, *marks = unicodedata.normalize("NFD", char)
    if base.isascii() and base.isalpha() and marks:
        text = base
        for mark in marks:
            if mark in _ACCENTS:
                text = f"\\{_ACCENTS[mark]}{{{text}}}"
        return text
    return _REPLACEMENT


def latex_text(text: str) -> str:
    """`text` as LaTeX sets it literally with plain pdflatex: one line, ASCII only."""
    text = _ASCII_UNSAFE.sub(_ascii, unicodedata.normalize("NFKC", text))
    if text.isascii():
        return text
    # After the ASCII pass: what `_other` writes (`\'{e}`, `$\sigma$`) is not escaped again.
    return _NON_ASCII.sub(lambda match: _other(match.group()), text)
