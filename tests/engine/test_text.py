"""scoring.engine.text: which characters a text item may not hold, and how the client shows
what a server sends anyway."""

from __future__ import annotations

import unicodedata

import pytest

from scoring.engine.text import BIDI_CONTROLS, text_problem, visible

REFUSED = {
    *map(chr, range(0x20)),
    "\x7f",
    *map(chr, range(0x80, 0xA0)),
    *"\u202a\u202b\u202c\u202d\u202e\u2066\u2067\u2068\u2069",
    "\u2028",
    "\u2029",
}


def test_exactly_controls_bidi_and_line_separators_are_refused():
    refused = {
        ch for ch in map(chr, range(0x3000)) if text_problem(f"a{ch}b", what="title") is not None
    }
    assert refused == REFUSED | (BIDI_CONTROLS & set(map(chr, range(0x3000))))
    assert all(unicodedata.category(ch) == "Cc" for ch in refused if ord(ch) < 0xA0)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("Ben\x1b[2J", "title: holds the control character U+001B (ESC) at character 4"),
        ("ok\r=cmd", "title: holds the control character U+000D (carriage return) at character 3"),
        (
            "\u202etxet",
            "title: holds the control character U+202E (RIGHT-TO-LEFT OVERRIDE) at character 1",
        ),
    ],
)
def test_the_refusal_names_the_item_the_character_and_where(text, expected):
    assert text_problem(text, what="title").startswith(expected)


@pytest.mark.parametrize("text", ["Łódź SLAM — σ = 0.1 m", "漢字 ＝ 😀", "a b\u00a0c", "阿\u200dب"])
def test_ordinary_text_of_every_script_is_accepted(text):
    assert text_problem(text, what="title") is None


def test_visible_shows_every_control_as_an_escape_and_keeps_newlines():
    shown = visible("a\x1b]0;title\x07\rb\u202ec\x9bd\ne\tf")
    assert shown == "a\\x1b]0;title\\x07\\rb\\u202ec\\x9bd\ne\\tf"
    assert visible("x\ny", keep_newlines=False) == "x\\ny"
    assert all(text_problem(visible(ch), what="t") is None for ch in REFUSED - {"\n"})
