"""Public reads need no login: `rawseeds-portal table`, `bps` and `datasets` against a live
server with no configuration at all, and with a stored token the server has revoked (a warning,
then the same answer as anonymous). Writes still need a good token."""

from __future__ import annotations

import json

import pytest

from catalog.models import BenchmarkProblem, Dataset
from portal.demo import demo_benchmark_seed
from portal.tokens import token_create, token_revoke
from rawseeds_client import cli
from rawseeds_client.config import CONFIG_ENV, Config, save_config
from tests.factories import UserFactory

pytestmark = [pytest.mark.django_db(transaction=True, serialized_rollback=True)]


@pytest.fixture
def no_config(tmp_path, monkeypatch):
    monkeypatch.setenv(CONFIG_ENV, str(tmp_path / "nowhere" / "config.toml"))
    monkeypatch.delenv(cli.URL_ENV, raising=False)


def _run(capsys, *args: str) -> tuple[int, str, str]:
    code = cli.main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def test_bps_datasets_and_the_table_without_a_login(live_server, no_config, capsys):
    demo_benchmark_seed()
    code, out, err = _run(capsys, "bps", "--url", live_server.url)
    assert (code, err) == (0, "")
    assert out.splitlines()[0].split()[:3] == ["key", "name", "instances"]
    assert {line.split()[0] for line in out.splitlines()[1:]} == set(
        BenchmarkProblem.objects.values_list("key", flat=True)
    )

    code, out, err = _run(capsys, "datasets", "--url", live_server.url, "--json")
    assert (code, err) == (0, "")
    assert {d["key"] for d in json.loads(out)} == set(Dataset.objects.values_list("key", flat=True))

    code, out, err = _run(capsys, "table", "--url", live_server.url, "--format", "json")
    assert (code, err) == (0, "")
    assert isinstance(json.loads(out)["rows"], list)
    code, out, err = _run(capsys, "table", "--url", live_server.url)
    assert code == 0 and out.splitlines()[0]  # the page's CSV export, its header first


def test_the_portal_s_address_from_the_environment(live_server, no_config, capsys, monkeypatch):
    demo_benchmark_seed()
    code, out, err = _run(capsys, "bps")
    assert code == 2 and "--url URL" in err
    monkeypatch.setenv(cli.URL_ENV, live_server.url)
    code, out, err = _run(capsys, "bps", "--json")
    assert (code, err) == (0, "") and len(json.loads(out)) == BenchmarkProblem.objects.count()


def test_a_revoked_token_falls_back_to_anonymous_with_a_warning(
    live_server, tmp_path, monkeypatch, capsys
):
    demo_benchmark_seed()
    monkeypatch.setenv(CONFIG_ENV, str(tmp_path / "config" / "config.toml"))
    monkeypatch.delenv(cli.URL_ENV, raising=False)
    user = UserFactory()
    token, key = token_create(user=user, name="laptop")
    save_config(Config(url=live_server.url, token=key))
    code, good, err = _run(capsys, "datasets", "--json")
    assert (code, err) == (0, "")

    token_revoke(token=token, user=user)
    for command in (["datasets", "--json"], ["bps", "--json"], ["table", "--format", "json"]):
        code, out, err = _run(capsys, *command)
        assert code == 0, err
        assert err.startswith("warning: the stored token was refused")
        assert "rawseeds-portal login" in err
        json.loads(out)
    code, out, _ = _run(capsys, "datasets", "--json")
    assert json.loads(out) == json.loads(good)

    # A write (or a private read) does not fall back: the token is the user's to fix.
    code, out, err = _run(capsys, "list")
    assert code in (1, 2) and "warning" not in err
