"""The load scenario of benchmarks/load.py (locust): people browsing, a few submitting.

Run by load.py, which gives it the portal's URL and, in the file named by LOAD_PLAN, the
BSs to open, the submitters' accounts, the think time and the poll interval. Every request's
name, time, error (or none) and server CPU ms is written at the end to the file named by
LOAD_RECORDS, so that load.py computes exact percentiles per request type and per group of types.

- `Browser` (most users, anonymous): the score table as people use it (plain, grouped by
  dataset or by dataset and BP, sorted by a measure, filtered, page 2) and BS pages.
- `Submitter` (`submitters_count` of the users, each its own account): logs in on the
  log-in page, at a random moment of the ramp-up (`ramp` seconds) submits
  examples/demo-submission through the API with its token, then, as
  the BS page and `rawseeds-portal submit --wait` do, polls the page's status block and the
  API's state of the BS until it is scored; then fetches the BS from the API (as the client
  does once) and opens its scored BS's page; now and then looks at
  the table (signed in: the view with its own hidden BSs); submits the next one after
  `resubmit` seconds (preparing a BS takes a while).

An answer counts as an error when its status is not the expected one (200; 201 for a
submission; 302 for the log-in) or its body is not what the page should be; a submitted BS
that ends `failed` counts as an error of "submit → scored".
"""

from __future__ import annotations

import json
import os
import random
import time
from pathlib import Path

from demo_request import demo_submission  # beside this file: locust puts it on the path
from locust import FastHttpUser, HttpUser, between, constant, events, task

PLAN = json.loads(Path(os.environ["LOAD_PLAN"]).read_text())
RECORDS: list[tuple[str, float, str | None, float | None, float | None]] = []
RESULT: dict[str, object] = {"submitted": 0, "scored": [], "failed": []}
BS_IDS = [*PLAN["demo_bs"], *PLAN["generated_bs"]]
ACCOUNTS = list(PLAN["submitters"])  # each submitter takes one: its own quota and BSs
# Filters and sorts of the table a visitor picks (keys of the RAWSEEDS catalog and columns).
SORTS = ("-ate_mean", "rpe_translation", "-me_mean", "sle_mean", "-rec_realtime_factor")
FILTERS = (
    "bp=laser",
    "location=bicocca",
    "dataset=Bovisa_2008-10-04",
    "text=variant+01",
    "environment=outdoor",
    "bp=monocular&location=bovisa",
)
GROUPS = ("group=dataset", "group=dataset&group=bp", "group=bp", "group=sensors")


@events.request.add_listener
def _record(name, response_time, exception, response=None, **kwargs):
    # The server's CPU and wall time of the request (benchmarks/load_cpu.py), None if it gave
    # none.
    headers = response.headers if response is not None and response.headers else {}
    cpu = headers.get("X-Request-CPU-Ms")
    wall = headers.get("X-Request-Wall-Ms")
    error = None if exception is None else str(exception)[:300]
    RECORDS.append(
        (
            name,
            response_time,
            error,
            float(cpu) if cpu else None,
            float(wall) if wall else None,
            time.time(),  # when it ended: load.py sets the ramp-up's requests apart
        )
    )


@events.quitting.add_listener
def _write(**kwargs):
    Path(os.environ["LOAD_RECORDS"]).write_text(json.dumps({"requests": RECORDS, **RESULT}))


def _submission() -> tuple[dict, list[tuple[str, tuple[str, bytes, str]]], str]:
    """examples/demo-submission as the API takes it: details, files, SLE runs (read once)."""
    details, files, sle_runs = demo_submission(Path(PLAN["submission"]))
    octets = "application/octet-stream"
    return details, [(field, (name, data, octets)) for field, name, data in files], sle_runs


DETAILS, FILES, SLE_RUNS = _submission()


def _check(response, *, status: int = 200, contains: str | None = None) -> None:
    if response.status_code != status:
        said = repr(response.error) if response.error else response.text[:200]
        response.failure(
            f"HTTP {response.status_code} (expected {status}): " + said.replace("\n", " ")
        )
    elif contains is not None and contains not in response.text:
        response.failure(f"no {contains!r} in the answer")
    else:
        response.success()


class Browser(FastHttpUser):
    """Someone looking at the results: the score table, then BS pages. Through locust's
    geventhttpclient client, which takes a fraction of python-requests' CPU per request: the
    client runs on the server's cores, and what it spends there the server does not get."""

    weight = 1
    wait_time = between(*PLAN["think"])

    def _get(self, path: str, name: str, contains: str) -> None:
        with self.client.get(path, name=name, catch_response=True) as response:
            _check(response, contains=contains)

    @task(6)
    def table(self):
        self._get("/table/", "table page", "<table")

    @task(3)
    def table_grouped(self):
        self._get(f"/table/?{random.choice(GROUPS)}", "table grouped", "<table")

    @task(2)
    def table_sorted(self):
        self._get(f"/table/?sort={random.choice(SORTS)}", "table sorted", "<table")

    @task(2)
    def table_filtered(self):
        # A narrow filter may match no BS with a small seed: then there is no <table>.
        self._get(f"/table/?{random.choice(FILTERS)}", "table filtered", " in this view")

    @task(1)
    def table_page_2(self):
        self._get(f"/table/?page=2&sort={random.choice(SORTS)}", "table page 2", "<table")

    @task(5)
    def bs_page(self):
        # The demo BSs (every measure, plots) as often as the generated ones (figures only).
        pool = PLAN["demo_bs"] if random.random() < 0.5 else BS_IDS
        self._get(f"/solutions/{random.choice(pool)}/", "BS page", 'id="bs-status"')


class Submitter(HttpUser):
    """Someone submitting BSs one after the other, and watching each get scored. Through
    python-requests (few users): the API submission is a multipart upload, which locust's
    cheaper client does not build."""

    fixed_count = PLAN["submitters_count"]
    wait_time = constant(PLAN["poll"])

    def on_start(self):
        account = ACCOUNTS.pop(0)
        self.token = {"Authorization": f"Token {account['token']}"}
        self.current: int | None = None
        self.sent_at = 0.0
        # The first BS at a moment of the ramp-up, not every submitter's at the same instant
        # (which measured a burst no real portal sees: ten uploads in the same second).
        self.next_submit_at = time.monotonic() + random.uniform(0.0, PLAN["ramp"])
        self.client.get("/accounts/login/", name="log in")
        csrf = self.client.cookies.get("csrftoken", "")
        with self.client.post(
            "/accounts/login/",
            data={
                "username": account["username"],
                "password": account["password"],
                "csrfmiddlewaretoken": csrf,
            },
            headers={"Referer": self.host + "/accounts/login/"},
            name="log in",
            allow_redirects=False,
            catch_response=True,
        ) as response:
            _check(response, status=302)

    @task
    def step(self):
        if self.current is not None:
            self._poll()
        elif time.monotonic() >= self.next_submit_at:
            self._submit()
        elif random.random() < 0.25:  # between two BSs: where does the last one rank?
            with self.client.get(
                "/table/?group=dataset&group=bp", name="table, signed in", catch_response=True
            ) as response:
                _check(response, contains="<table")

    def _submit(self):
        RESULT["submitted"] += 1
        details = {**DETAILS, "title": f"{DETAILS['title']} (load {RESULT['submitted']})"}
        self.sent_at = time.perf_counter()
        with self.client.post(
            "/api/v1/solutions/",
            data={"details": json.dumps(details), "sle_runs": SLE_RUNS},
            files=FILES,
            headers=self.token,
            name="API submit",
            catch_response=True,
        ) as response:
            _check(response, status=201, contains='"id"')
            if response.status_code == 201:
                self.current = response.json()["id"]

    def _poll(self):
        with self.client.get(
            f"/solutions/{self.current}/status/", name="status poll", catch_response=True
        ) as response:
            _check(response, contains='id="bs-status"')
        # As `rawseeds-portal submit --wait` does: the state until it is final, then the BS.
        with self.client.get(
            f"/api/v1/solutions/{self.current}/status/",
            headers=self.token,
            name="API solution poll",
            catch_response=True,
        ) as response:
            _check(response, contains='"status"')
            state = response.json().get("status") if response.status_code == 200 else None
        if state == "scored":
            RESULT["scored"].append((self.current, (time.perf_counter() - self.sent_at) * 1000))
            with self.client.get(
                f"/api/v1/solutions/{self.current}/",
                headers=self.token,
                name="API solution",
                catch_response=True,
            ) as response:
                _check(response, contains='"scores"')
            with self.client.get(
                f"/solutions/{self.current}/", name="own BS page", catch_response=True
            ) as response:
                _check(response, contains='id="bs-status"')
            self._next()
        elif state == "failed":
            RESULT["failed"].append(self.current)
            self._next()

    def _next(self):
        self.current = None
        self.next_submit_at = time.monotonic() + random.uniform(*PLAN["resubmit"])
