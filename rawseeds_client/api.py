"""A small client of the portal's REST API (/api/v1/), on `requests` alone.

Every error the API returns, `{"error": {"code", "message", "field", "file", "line",
"reason"}}`, becomes a `ClientError` with the same fields; so do network failures and
answers that are not the API's (an HTML error page of a proxy). A 429 is retried once, after
the `Retry-After` the server asked for, unless that is 5 minutes or more away (the daily
submission quota resets at midnight UTC): then its message is said at once.

A submission carries an `Idempotency-Key` (a uuid4 of its own) and is retried with it after a
503 (its `Retry-After`) or a lost connection, up to UNAVAILABLE_RETRIES times: the portal
answers a key it has seen with the BS it made then, so a retry never stores a BS twice.

Uploads stream from disk: `MultipartBody` writes the multipart/form-data body piece by piece
(its length known in advance, so no chunked encoding, which WSGI servers do not read) and
reports every piece it sent, for a progress bar.
"""

from __future__ import annotations

import email.utils
import json
import secrets
import time
import urllib.parse
import uuid
from collections.abc import Callable, Iterator, Mapping, Sequence
from datetime import UTC, datetime
from pathlib import Path

import requests

API = "/api/v1"
TIMEOUT_S = 60.0
UPLOAD_TIMEOUT_S = 600.0  # a slow line sending a few hundred MB of full output
MAX_RETRY_AFTER_S = 300.0
UNAVAILABLE_RETRIES = 3  # of a request with an Idempotency-Key, after a 503 or a lost link
IDEMPOTENCY_HEADER = "Idempotency-Key"
CHUNK_BYTES = 64 * 1024
# Refused input, the user's to fix: exit 2 (everything else from the server is exit 1).
BAD_INPUT_STATUSES = frozenset({400, 409, 413, 415, 422})
TABLE_PAGE_SIZE = 500  # the API's largest page of the score table
TABLE_MAX_PAGES = 20  # 10,000 rows, as the page's exports

Progress = Callable[[int, int], None]  # (bytes sent, bytes in all)


class ClientError(Exception):
    """An error of the API (its `error` object) or of reaching it."""

    def __init__(
        self,
        message: str,
        *,
        status: int | None = None,
        code: str | None = None,
        field: str | None = None,
        file: str | None = None,
        line: int | None = None,
        reason: str | None = None,
    ):
        super().__init__(message)
        self.message = message
        self.status = status
        self.code = code
        self.field = field
        self.file = file
        self.line = line
        self.reason = reason

    @property
    def bad_input(self) -> bool:
        return self.status in BAD_INPUT_STATUSES

    def __str__(self) -> str:
        if self.file:
            where = f"{self.file}:{self.line}" if self.line is not None else self.file
            return f"{where}: {self.reason or self.message}"
        if self.field and not self.message.startswith(self.field):
            return f"{self.field}: {self.message}"
        return self.message

    @classmethod
    def from_response(cls, response: requests.Response) -> ClientError:
        try:
            error = response.json()["error"]
            if not isinstance(error, dict):
                raise TypeError
        except (ValueError, KeyError, TypeError):
            text = " ".join(response.text.split())[:200]
            return cls(
                f"HTTP {response.status_code} {response.reason} from {response.url}"
                + (f": {text}" if text and not text.startswith("<") else ""),
                status=response.status_code,
            )
        line = error.get("line")
        return cls(
            str(error.get("message") or error.get("reason") or f"HTTP {response.status_code}"),
            status=response.status_code,
            code=error.get("code"),
            field=error.get("field"),
            file=error.get("file"),
            line=line if isinstance(line, int) else None,
            reason=error.get("reason"),
        )


def retry_after_seconds(value: str | None) -> float:
    """Seconds to wait from a Retry-After header: delta-seconds or an HTTP date."""
    if not value:
        return 1.0
    try:
        seconds = float(value)
    except ValueError:
        try:
            when = email.utils.parsedate_to_datetime(value)
        except (TypeError, ValueError):
            return 1.0
        if when.tzinfo is None:
            when = when.replace(tzinfo=UTC)
        seconds = (when - datetime.now(UTC)).total_seconds()
    return min(max(seconds, 0.0), MAX_RETRY_AFTER_S)


class MultipartBody:
    """A multipart/form-data body streamed from files, with a known length.

    fields: (name, text) form fields; files: (name, path) file fields, sent under the file's
    own name. Iterating it yields the body (again from the start on every iteration, so that
    a retried request sends it whole); `progress(sent, total)` hears of every piece.
    """

    def __init__(
        self,
        fields: Sequence[tuple[str, str]],
        files: Sequence[tuple[str, Path]],
        progress: Progress | None = None,
    ):
        self.boundary = "rawseeds-" + secrets.token_hex(16)
        self.progress = progress
        self._parts: list[tuple[bytes, bytes | Path, int]] = []
        for name, text in fields:
            head = self._head(name, None, "text/plain; charset=utf-8")
            content = text.encode()
            self._parts.append((head, content, len(content)))
        for name, path in files:
            head = self._head(name, path.name, "application/octet-stream")
            self._parts.append((head, path, path.stat().st_size))
        self._end = f"--{self.boundary}--\r\n".encode()
        self.length = sum(len(head) + size + 2 for head, _, size in self._parts) + len(self._end)

    @property
    def content_type(self) -> str:
        return f"multipart/form-data; boundary={self.boundary}"

    def _head(self, name: str, filename: str | None, content_type: str) -> bytes:
        disposition = f'form-data; name="{_quote(name)}"'
        if filename is not None:
            disposition += f'; filename="{_quote(filename)}"'
        return (
            f"--{self.boundary}\r\nContent-Disposition: {disposition}\r\n"
            f"Content-Type: {content_type}\r\n\r\n"
        ).encode()

    def __len__(self) -> int:  # requests sends Content-Length, not chunks
        return self.length

    def __iter__(self) -> Iterator[bytes]:
        sent = 0

        def piece(data: bytes) -> bytes:
            nonlocal sent
            sent += len(data)
            if self.progress is not None:
                self.progress(sent, self.length)
            return data

        for head, content, size in self._parts:
            yield piece(head)
            if isinstance(content, bytes):
                yield piece(content)
            else:
                yield from self._file(content, size, piece)
            yield piece(b"\r\n")
        yield piece(self._end)

    @staticmethod
    def _file(path: Path, size: int, piece: Callable[[bytes], bytes]) -> Iterator[bytes]:
        read = 0
        with path.open("rb") as source:
            while chunk := source.read(CHUNK_BYTES):
                read += len(chunk)
                if read > size:
                    break
                yield piece(chunk)
        if read != size:
            raise ClientError(f"{path}: changed while it was being uploaded: submit again")


def _quote(text: str) -> str:
    # Quoted-string of a header parameter: no line breaks, quotes and backslashes escaped.
    return text.replace("\\", "\\\\").replace('"', "%22").replace("\r", " ").replace("\n", " ")


class Portal:
    """The portal at `url`, as the user whose token this is (no token: anonymous).

    `public`: every request of this portal is a public read (the score table, the catalog).
    A token the server refuses (401) then costs nothing: `warn` hears why, and the request
    is sent again anonymously, as are the ones after it.
    """

    def __init__(
        self,
        url: str,
        token: str | None = None,
        *,
        session: requests.Session | None = None,
        public: bool = False,
        warn: Callable[[str], None] | None = None,
    ):
        self.url = url.rstrip("/")
        self.token = token
        self.public = public
        self.warn = warn
        self.session = session or requests.Session()
        self.session.headers["User-Agent"] = "rawseeds-portal (rawseeds_client)"
        self.session.headers["Accept"] = "application/json"

    # -- plumbing -------------------------------------------------------------------------

    def request(
        self,
        method: str,
        path: str,
        *,
        expect: Sequence[int] = (200,),
        timeout: float = TIMEOUT_S,
        **kwargs: object,
    ) -> requests.Response:
        """One request, retried once after a 429's Retry-After (unless that is
        MAX_RETRY_AFTER_S or more away) and, when it carries an Idempotency-Key (so that the
        portal answers a repeat with the first answer), after a 503 or a lost connection;
        anything unexpected raises."""
        headers = dict(kwargs.pop("headers", None) or {})
        url = path if path.startswith(("http://", "https://")) else self.url + path
        throttled = False
        retries = UNAVAILABLE_RETRIES if IDEMPOTENCY_HEADER in headers else 0
        while True:
            response = self._attempt(
                method, url, headers, retry_connection=retries > 0, timeout=timeout, **kwargs
            )
            if response is None:  # the connection was lost, and the request may go again
                retries -= 1
                time.sleep(1.0)
                continue
            if response.status_code == 503 and retries > 0:
                retries -= 1
                time.sleep(retry_after_seconds(response.headers.get("Retry-After")))
                continue
            if response.status_code == 429 and not throttled:
                throttled = True
                wait = retry_after_seconds(response.headers.get("Retry-After"))
                if wait >= MAX_RETRY_AFTER_S:  # the daily quota: hours, say so at once
                    break
                time.sleep(wait)
                continue
            if response.status_code == 401 and self.token and self.public:
                self._drop_refused_token(response)
                continue
            break
        if response.status_code not in expect and response.is_redirect:
            raise ClientError(
                f"{url} redirects to {response.headers.get('Location')}: give the portal's own "
                "address to `rawseeds-portal login --url`",
                status=response.status_code,
            )
        if response.status_code not in expect:
            raise ClientError.from_response(response)
        return response

    def _attempt(
        self,
        method: str,
        url: str,
        headers: dict,
        *,
        retry_connection: bool,
        timeout: float,
        **kwargs: object,
    ) -> requests.Response | None:
        """One try, with the token as it is now; None for a lost connection that may be
        retried (else it raises, as any other failure to reach the portal does)."""
        if self.token:
            headers["Authorization"] = f"Token {self.token}"
        else:
            headers.pop("Authorization", None)
        try:
            # Never followed: a redirected POST would turn into a GET, and the token
            # would go wherever the redirect points.
            return self.session.request(
                method, url, headers=headers, timeout=timeout, allow_redirects=False, **kwargs
            )
        except requests.ConnectionError as error:
            if not retry_connection:
                raise ClientError(f"cannot reach {self.url}: {_reason(error)}") from None
            return None
        except requests.RequestException as error:
            raise ClientError(f"cannot reach {self.url}: {_reason(error)}") from None

    def _drop_refused_token(self, response: requests.Response) -> None:
        """A public read whose token the portal refused goes on anonymously; `warn` hears why."""
        if self.warn is not None:
            reason = ClientError.from_response(response)
            self.warn(
                f"the stored token was refused ({reason}); reading anonymously: run "
                "`rawseeds-portal login` again to act as yourself"
            )
        self.token = None

    def json(self, method: str, path: str, **kwargs: object) -> object:
        response = self.request(method, path, **kwargs)
        try:
            return response.json()
        except ValueError:
            raise ClientError(
                f"{response.url} did not answer JSON: is {self.url} the portal?",
                status=response.status_code,
            ) from None

    # -- the API --------------------------------------------------------------------------

    def token_create(self, *, username: str, password: str, name: str) -> dict:
        return self.json(
            "POST",
            f"{API}/auth/token/",
            json={"username": username, "password": password, "name": name},
            expect=(200, 201),
        )

    def solution_create(
        self,
        *,
        details: Mapping[str, object],
        files: Sequence[tuple[str, Path]],
        sle_runs: Sequence[Mapping[str, object]] = (),
        robots: Sequence[Mapping[str, object]] = (),
        progress: Progress | None = None,
    ) -> dict:
        fields = [("details", json.dumps(details))]
        if sle_runs:
            fields.append(("sle_runs", json.dumps(list(sle_runs))))
        if robots:
            fields.append(("robots", json.dumps(list(robots))))
        body = MultipartBody(fields, files, progress)
        # One key per submission, the same on each retry of it (see `request`).
        key = str(uuid.uuid4())
        return self.json(
            "POST",
            f"{API}/solutions/",
            data=body,
            headers={"Content-Type": body.content_type, IDEMPOTENCY_HEADER: key},
            expect=(201,),
            timeout=UPLOAD_TIMEOUT_S,
        )

    def solution_status(self, solution_id: int) -> dict:
        return self.json("GET", f"{API}/solutions/{solution_id}/status/")

    def solution(self, solution_id: int) -> dict:
        return self.json("GET", f"{API}/solutions/{solution_id}/")

    def solutions_mine(self) -> list[dict]:
        """Every BS of the user, following the pages if the API pages them."""
        return self.solutions(mine=True)

    def solutions(self, *, mine: bool = False, **filters: str) -> list[dict]:
        """The BSs the user may see (a reviewer: every submitted BS), following the pages;
        `filters` are the API's (status, bp, dataset, submitter, q, order), empty ones left out."""
        params: dict[str, object] = {key: value for key, value in filters.items() if value}
        if mine:
            params["mine"] = 1
        found: list[dict] = []
        page: object = self.json("GET", f"{API}/solutions/", params=params)
        while True:
            if isinstance(page, list):
                return found + page
            if not isinstance(page, dict) or not isinstance(page.get("results"), list):
                raise ClientError("the API's list of BSs has an unexpected shape")
            found += page["results"]
            if not page.get("next"):
                return found
            page = self.json("GET", str(page["next"]))

    def solution_copy(self, solution_id: int) -> dict:
        """A new draft with everything of the BS (the API's 201 with the draft)."""
        return self.json("POST", f"{API}/solutions/{solution_id}/copy/", expect=(201,))

    def dataset(self, key: str) -> dict:
        """A dataset of the catalog, with its time span (public: no token needed)."""
        return self.json("GET", f"{API}/datasets/{urllib.parse.quote(key, safe='')}/")

    def bps(self) -> list[dict]:
        """The BPs of the catalog (public)."""
        return self._list(f"{API}/bps/", "BPs")

    def datasets(self) -> list[dict]:
        """The datasets of the catalog (public)."""
        return self._list(f"{API}/datasets/", "datasets")

    def _list(self, path: str, what: str) -> list[dict]:
        found = self.json("GET", path)
        if not isinstance(found, list) or not all(isinstance(row, dict) for row in found):
            raise ClientError(f"the API's list of {what} has an unexpected shape")
        return found

    def solution_publish(self, solution_id: int) -> dict:
        return self.json("POST", f"{API}/solutions/{solution_id}/publish/", expect=(200, 201))

    def table(self, *, group_by: Sequence[str] = (), source: str = "") -> dict:
        """The whole score table as the API shows it to this user: every page's rows in one
        document, shaped as the page's JSON export (no page, size, num_pages)."""
        params = [*_table_params(group_by, source), ("size", str(TABLE_PAGE_SIZE))]
        table = self.json("GET", f"{API}/table/", params=params)
        if not isinstance(table, dict) or not isinstance(table.get("rows"), list):
            raise ClientError("the API's score table has an unexpected shape")
        pages = min(int(table.get("num_pages") or 1), TABLE_MAX_PAGES)
        for number in range(2, pages + 1):
            page = self.json("GET", f"{API}/table/", params=[*params, ("page", str(number))])
            table["rows"] += page.get("rows", [])
        for key in ("page", "size", "num_pages"):
            table.pop(key, None)
        table["exported"] = len(table["rows"])
        table["truncated"] = len(table["rows"]) < int(table.get("total") or 0)
        return table

    def table_csv(self, *, group_by: Sequence[str] = (), source: str = "") -> str:
        """The score table page's own CSV export (the same file as the page's CSV link)."""
        params = [*_table_params(group_by, source), ("format", "csv")]
        response = self.request("GET", "/table/", params=params, headers={"Accept": "text/csv"})
        response.encoding = response.encoding or "utf-8"
        return response.text


def _table_params(group_by: Sequence[str], source: str) -> list[tuple[str, str]]:
    return [("group", field) for field in group_by] + ([("source", source)] if source else [])


def _reason(error: requests.RequestException) -> str:
    if isinstance(error, requests.Timeout):
        return "no answer in time"
    if isinstance(error, requests.ConnectionError):
        if "aborted" in str(error).lower():
            return "the portal closed the connection while the request was being sent"
        return "connection failed (is the URL right, is the portal up?)"
    return type(error).__name__
