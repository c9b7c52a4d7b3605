"""The templates as Django reads them: nothing meant as a tag or a comment reaches the page as
text. Django's `{# #}` comment, `{{ }}` and `{% %}` must each close on the line they open on;
one that does not is left as text and shown to every visitor (a two-line `{# #}` comment is
the classic), so a multi-line comment is `{% comment %} … {% endcomment %}`."""

from __future__ import annotations

import re
from pathlib import Path

import pytest
from django.conf import settings
from django.template.base import Lexer, TokenType
from django.template.loader import render_to_string

TEMPLATES = sorted(
    path for folder in settings.TEMPLATES[0]["DIRS"] for path in Path(folder).rglob("*.html")
)
SYNTAX = re.compile(r"\{#|\{%|\{\{|#\}")


def test_the_templates_are_found():
    assert len(TEMPLATES) > 30


@pytest.mark.parametrize("path", TEMPLATES, ids=lambda p: p.name)
def test_no_tag_or_comment_is_left_as_text(path):
    text = path.read_text(encoding="utf-8")
    left = [
        f"line {token.lineno}: {SYNTAX.search(token.contents).group()} in "
        f"{token.contents.strip()[:60]!r}"
        for token in Lexer(text).tokenize()
        if token.token_type == TokenType.TEXT and SYNTAX.search(token.contents)
    ]
    assert left == [], f"{path.name}: template syntax Django will show as text: {left}"


def test_counts_of_one_are_singular():
    html = render_to_string(
        "home.html",
        {"bps": ["laser"], "dataset_count": 1, "instance_count": 1, "locations": []},
    )
    text = " ".join(html.split())
    assert "1 benchmark problem on 1 dataset: 1 BP instance." in text
    html = render_to_string(
        "home.html",
        {"bps": ["a", "b"], "dataset_count": 11, "instance_count": 77, "locations": []},
    )
    assert "2 benchmark problems on 11 datasets: 77 BP instances." in " ".join(html.split())
