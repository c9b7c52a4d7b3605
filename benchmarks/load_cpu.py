"""The CPU and wall time of each request, for benchmarks/load.py only (benchmarks/load_settings.py
puts the middleware first): `X-Request-CPU-Ms`, the serving thread's CPU time (time.thread_time:
gunicorn's gthread workers serve several requests at once in one process, so the process's
CPU time would mix them), and `X-Request-Wall-Ms`, the wall time, both from entering the stack
to the response, in milliseconds. The client's latency minus the wall time is the time the
request waited before Django saw it (in the socket's backlog or gunicorn's queue); the wall
time minus the CPU time is what it waited inside (for the GIL, the database, Redis). Never in
production's settings: a header of timings tells a client how busy the server is."""

from __future__ import annotations

import time
from collections.abc import Callable

from django.http import HttpRequest, HttpResponse

HEADER = "X-Request-CPU-Ms"
WALL_HEADER = "X-Request-Wall-Ms"


class RequestCpuMiddleware:
    def __init__(self, get_response: Callable[[HttpRequest], HttpResponse]) -> None:
        self.get_response = get_response

    def __call__(self, request: HttpRequest) -> HttpResponse:
        started = time.thread_time()
        wall = time.perf_counter()
        response = self.get_response(request)
        response[HEADER] = f"{(time.thread_time() - started) * 1000.0:.2f}"
        response[WALL_HEADER] = f"{(time.perf_counter() - wall) * 1000.0:.2f}"
        return response
