"""A lost database is a 503 with Retry-After wherever it shows, in a view or outside any
(portal/unavailable.py): here the session's save in SessionMiddleware's response phase, the
edge between the session store and the database."""

from __future__ import annotations

from html import escape
from importlib import import_module

import pytest
from django.conf import settings as django_settings
from django.db import InterfaceError, OperationalError
from django.db.backends.utils import CursorWrapper
from django.test import Client

from portal.unavailable import MESSAGE, RETRY_AFTER_S
from tests.factories import UserFactory

pytestmark = pytest.mark.django_db

PAGE = "/"
API = "/api/v1/solutions/"


@pytest.fixture
def signed_in(settings) -> Client:
    """A signed-in browser whose every answer saves its session (SessionMiddleware's
    response phase, after the view returned)."""
    settings.SESSION_SAVE_EVERY_REQUEST = True
    browser = Client(raise_request_exception=False)
    browser.force_login(UserFactory())
    return browser


def _session_save_raises(monkeypatch, error: Exception) -> None:
    store = import_module(django_settings.SESSION_ENGINE).SessionStore

    def save(self, must_create: bool = False) -> None:
        raise error

    monkeypatch.setattr(store, "save", save)


def _assert_page_503(response) -> None:
    assert response.status_code == 503
    assert response["Retry-After"] == str(RETRY_AFTER_S)
    assert response["Content-Type"].startswith("text/html")
    page = response.content.decode()
    assert "<h1>Unavailable for a moment</h1>" in page and escape(MESSAGE) in page


def _assert_api_503(response) -> None:
    assert response.status_code == 503
    assert response["Retry-After"] == str(RETRY_AFTER_S)
    assert response.json() == {
        "error": {
            "code": "unavailable",
            "message": MESSAGE,
            "field": None,
            "file": None,
            "line": None,
            "reason": None,
        }
    }


@pytest.mark.parametrize(
    "error",
    [OperationalError("server closed the connection"), InterfaceError("connection already closed")],
    ids=["OperationalError", "InterfaceError"],
)
def test_a_session_save_without_database_is_a_503_page(signed_in, monkeypatch, error):
    _session_save_raises(monkeypatch, error)
    _assert_page_503(signed_in.get(PAGE))


def test_a_session_save_without_database_is_a_503_in_the_api_s_error_shape(signed_in, monkeypatch):
    _session_save_raises(monkeypatch, OperationalError("server closed the connection"))
    _assert_api_503(signed_in.get(API))


def test_the_session_s_sql_failing_at_the_cursor_is_a_503(signed_in, monkeypatch):
    """The database's own edge: the cursor fails on the session's table only, after the
    view answered from the others. The session store takes a failed update for a session
    deleted meanwhile, which SessionMiddleware answered 400 (SessionInterrupted)."""
    execute = CursorWrapper.execute

    def failing(self, sql, params=None):
        if "django_session" in sql and not sql.lstrip().upper().startswith("SELECT"):
            raise OperationalError("terminating connection due to administrator command")
        return execute(self, sql, params)

    monkeypatch.setattr(CursorWrapper, "execute", failing)
    _assert_page_503(signed_in.get(PAGE))
    _assert_api_503(signed_in.get(API))


def test_other_errors_outside_a_view_stay_500s(signed_in, monkeypatch):
    _session_save_raises(monkeypatch, RuntimeError("a bug"))
    response = signed_in.get(PAGE)
    assert response.status_code == 500
    assert "Retry-After" not in response


def test_a_normal_request_is_unaffected(signed_in):
    page = signed_in.get(PAGE)
    assert page.status_code == 200 and "Retry-After" not in page
    api = signed_in.get(API)
    assert api.status_code == 200 and "Retry-After" not in api
