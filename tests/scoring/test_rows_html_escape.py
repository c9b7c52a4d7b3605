"""The score table's rows escape every value as a template's `{{ }}` does
(`scoring.views.rows_html._e`, a faster `conditional_escape`)."""

from __future__ import annotations

import pytest
from django.urls import reverse, set_script_prefix
from django.utils.functional import lazy
from django.utils.html import conditional_escape
from django.utils.safestring import mark_safe
from hypothesis import given
from hypothesis import strategies as st

from scoring.views.cells import compare_url, submission_url
from scoring.views.rows_html import _e

SUBMITTED_TEXT = st.text(alphabet=st.sampled_from("<>&\"'`=/ aé\u202e\n\t;x0"), max_size=40)


@given(SUBMITTED_TEXT)
def test_any_text_is_escaped_as_a_template_escapes_it(text):
    assert _e(text) == conditional_escape(text)


@given(st.one_of(st.integers(), st.floats(allow_nan=True), st.none(), st.booleans()))
def test_any_other_value_is_escaped_as_its_text(value):
    assert _e(value) == conditional_escape(value)


@given(SUBMITTED_TEXT)
def test_safe_markup_and_lazy_text_pass_as_conditional_escape_passes_them(text):
    assert _e(mark_safe(text)) == text == conditional_escape(mark_safe(text))
    lazy_text = lazy(lambda: text, str)()
    assert _e(lazy_text) == conditional_escape(lazy_text)


class _Text(str):
    """A str subclass without `__html__` (as a form's or a library's text may be)."""


@given(SUBMITTED_TEXT)
def test_text_of_a_str_subclass_is_escaped_too(text):
    assert _e(_Text(text)) == conditional_escape(_Text(text))


@pytest.mark.parametrize("prefix", ["/", "/portal/"])
@given(submission_id=st.integers(min_value=1, max_value=2**63 - 1))
def test_row_links_are_what_reverse_gives_under_any_script_prefix(prefix, submission_id):
    set_script_prefix(prefix)
    try:
        assert submission_url(submission_id) == reverse("submissions:detail", args=[submission_id])
        assert compare_url("laser", "Bicocca_2009-02-25b") == reverse(
            "scoring:compare", args=["laser", "Bicocca_2009-02-25b"]
        )
        assert compare_url("laser", "Bicocca_2009-02-25b").startswith(prefix)
    finally:
        set_script_prefix("/")
