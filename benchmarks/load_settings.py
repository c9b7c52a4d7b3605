"""Settings of the portal that benchmarks/load.py serves: production's, with four changes.

- Static files: Django's plain storage instead of whitenoise's compressed manifest, which
  needs a `collectstatic` of 30 s (compressing 39 MB) before every run; the scenario requests
  no static file (a browser has them cached), and a page names a file the same way with both.
- Cookies without the `Secure` flag: the benchmark speaks plain HTTP on loopback, where a
  client never sends a secure cookie back, so the log-in page could not log anyone in. In
  production the TLS-terminating proxy makes them secure as they should be.
- Each response says the CPU time its request took (`X-Request-CPU-Ms`, benchmarks/load_cpu.py,
  the first middleware): the figure load.py prints beside the latencies.
- The cache has its own key prefix: the benchmark has one Redis database (the broker's), and
  the prefix keeps the API's rate counts apart from Celery's keys.

Everything else (DEBUG off, CONN_MAX_AGE, the middleware, the throttles at the rates the
environment gives) is production's.
"""

from portal.settings.production import *  # noqa: F403
from portal.settings.production import CACHES, MIDDLEWARE, STORAGES

STORAGES["staticfiles"]["BACKEND"] = "django.contrib.staticfiles.storage.StaticFilesStorage"
SESSION_COOKIE_SECURE = False
CSRF_COOKIE_SECURE = False
CACHES["default"]["KEY_PREFIX"] = "load-benchmark"
MIDDLEWARE = ["load_cpu.RequestCpuMiddleware", *MIDDLEWARE]
