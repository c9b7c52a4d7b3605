"""`rawseeds-portal submit` against a live portal whose first answer is lost on the way: a
proxy between them lets the first submission through (the BS is committed) and answers the
client 503 instead of its 201, as a connection lost during COMMIT does. The client retries
with the same Idempotency-Key and the portal answers with the BS it stored: one BS."""

from __future__ import annotations

import threading
import uuid
from collections.abc import Iterator
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer

import pytest
import requests

from portal.demo import demo_benchmark_seed
from portal.tokens import token_create
from rawseeds_client.cli import main
from rawseeds_client.config import CONFIG_ENV, Config, save_config
from submissions.models import Submission
from tests.client.conftest import ROOT
from tests.factories import UserFactory

pytestmark = [pytest.mark.django_db(transaction=True, serialized_rollback=True), pytest.mark.slow]

EXAMPLE = ROOT / "examples" / "demo-submission"
HOP_BY_HOP = {"connection", "keep-alive", "transfer-encoding", "content-length", "host"}


@dataclass
class LosingProxy:
    """Forwards to the portal; the portal's answer to the first `lose` submissions is
    replaced by a 503 (what a client sees when the link breaks during COMMIT)."""

    target: str
    lose: int = 1
    url: str = ""
    keys: list[str | None] = field(default_factory=list)
    lost: list[int] = field(default_factory=list)  # the status codes the client never saw


@pytest.fixture
def proxy(live_server) -> Iterator[LosingProxy]:
    state = LosingProxy(target=live_server.url)

    class Handler(BaseHTTPRequestHandler):
        protocol_version = "HTTP/1.1"

        def _forward(self) -> None:
            length = int(self.headers.get("Content-Length") or 0)
            body = self.rfile.read(length) if length else None
            headers = {k: v for k, v in self.headers.items() if k.lower() not in HOP_BY_HOP}
            answer = requests.request(
                self.command, state.target + self.path, headers=headers, data=body, timeout=120
            )
            submission = self.command == "POST" and self.path == "/api/v1/solutions/"
            if submission:
                state.keys.append(self.headers.get("Idempotency-Key"))
            if submission and len(state.lost) < state.lose:
                state.lost.append(answer.status_code)
                status, content, extra = (
                    503,
                    b'{"error": {"code": "unavailable"}}',
                    {"Retry-After": "0"},
                )
            else:
                status, content, extra = answer.status_code, answer.content, {}
            self.send_response(status)
            self.send_header("Content-Type", answer.headers.get("Content-Type", "text/plain"))
            for name, value in extra.items():
                self.send_header(name, value)
            self.send_header("Content-Length", str(len(content)))
            self.end_headers()
            self.wfile.write(content)

        do_GET = do_POST = _forward

        def log_message(self, *args: object) -> None:
            pass

    server = ThreadingHTTPServer(("127.0.0.1", 0), Handler)
    state.url = f"http://127.0.0.1:{server.server_port}"
    thread = threading.Thread(target=server.serve_forever, daemon=True)
    thread.start()
    yield state
    server.shutdown()
    server.server_close()


def test_submit_retries_a_lost_answer_with_the_same_key_and_one_bs_is_stored(
    proxy, settings, tmp_path, monkeypatch, capsys
):
    settings.MEDIA_ROOT = tmp_path / "media"
    demo_benchmark_seed()
    user = UserFactory(username="ada")
    _, token = token_create(user=user, name="laptop")
    monkeypatch.setenv(CONFIG_ENV, str(tmp_path / "config.toml"))
    save_config(Config(url=proxy.url, token=token))

    code = main(["submit", str(EXAMPLE), "--no-progress"])

    out, err = capsys.readouterr()
    assert code == 0, err
    assert proxy.lost == [201]  # the first attempt was stored; its answer never arrived
    first, retry = proxy.keys
    assert uuid.UUID(first).version == 4 and retry == first
    (stored,) = Submission.objects.filter(owner=user)
    assert f"submitted BS {stored.pk} (queued)" in out

    # The next submission is another one: a key of its own, another BS.
    proxy.lose = 0
    assert main(["submit", str(EXAMPLE), "--no-progress"]) == 0
    assert len(proxy.keys) == 3 and proxy.keys[2] != first
    assert Submission.objects.filter(owner=user).count() == 2
