"""Settings read from environment variables; with none set, the embedded default.

The embedded default needs no other service: SQLite in WAL mode and Celery's filesystem broker,
both under `VAR_DIR` (./var). Production (`portal.settings.production`) refuses to start
without the values it needs.
"""

from pathlib import Path

import environ

from portal.settings.addresses import admins_parse
from portal.settings.storage import default_storage_of

BASE_DIR = Path(__file__).resolve().parents[2]
env = environ.Env()

VAR_DIR = Path(env("VAR_DIR", default=str(BASE_DIR / "var"))).resolve()
VAR_DIR.mkdir(parents=True, exist_ok=True)

DEBUG = env.bool("DEBUG", default=True)
# A development key, public in this repository: production.py requires SECRET_KEY from the
# environment instead, and refuses this one.
EMBEDDED_SECRET_KEY = "embedded-default-not-secret-" + "x" * 32
SECRET_KEY = env("SECRET_KEY", default=EMBEDDED_SECRET_KEY)
ALLOWED_HOSTS = env.list("ALLOWED_HOSTS", default=["127.0.0.1", "localhost", "[::1]"])
CSRF_TRUSTED_ORIGINS = env.list("CSRF_TRUSTED_ORIGINS", default=[])

INSTALLED_APPS = [
    "django.contrib.admin",
    "django.contrib.auth",
    "django.contrib.contenttypes",
    "django.contrib.sessions",
    "django.contrib.messages",
    "whitenoise.runserver_nostatic",
    "django.contrib.staticfiles",
    "rest_framework",
    "drf_spectacular",
    "drf_spectacular_sidecar",  # Swagger UI's files, served here: the docs work offline
    "portal",
    "catalog",
    "groundtruth",
    "submissions",
    "scoring",
]

MIDDLEWARE = [
    "django.middleware.security.SecurityMiddleware",
    "portal.security.ContentSecurityPolicyMiddleware",
    "portal.uploads.RequestTooLargeMiddleware",  # before anything reads the body
    "whitenoise.middleware.WhiteNoiseMiddleware",
    "django.contrib.sessions.middleware.SessionMiddleware",
    "django.middleware.common.CommonMiddleware",
    "django.middleware.csrf.CsrfViewMiddleware",
    "django.contrib.auth.middleware.AuthenticationMiddleware",
    "portal.paths.UnstorablePathMiddleware",  # a NUL in a path: 404, not a database error
    "django.contrib.messages.middleware.MessageMiddleware",
    "django.middleware.clickjacking.XFrameOptionsMiddleware",
    "portal.unavailable.DatabaseUnavailableMiddleware",  # a lost database: 503, retry
]

ROOT_URLCONF = "portal.urls"
WSGI_APPLICATION = "portal.wsgi.application"

TEMPLATES = [
    {
        "BACKEND": "django.template.backends.django.DjangoTemplates",
        "DIRS": [BASE_DIR / "templates"],
        "APP_DIRS": True,
        "OPTIONS": {
            "context_processors": [
                "django.template.context_processors.request",
                "django.contrib.auth.context_processors.auth",
                "django.contrib.messages.context_processors.messages",
                "portal.context_processors.roles",
                "portal.security.csp_nonce",
            ],
        },
    },
]

DATABASES = {"default": env.db("DATABASE_URL", default=f"sqlite:///{VAR_DIR / 'portal.sqlite3'}")}
if DATABASES["default"]["ENGINE"] == "django.db.backends.sqlite3":
    # WAL lets the web server read while the worker writes; IMMEDIATE takes the write lock at
    # BEGIN, so two writers queue on `timeout` instead of failing with "database is locked".
    DATABASES["default"]["OPTIONS"] = {
        "init_command": "PRAGMA journal_mode=WAL;",
        "transaction_mode": "IMMEDIATE",
        "timeout": 5,
    }
    DATABASES["default"]["TEST"] = {"NAME": str(VAR_DIR / "test-portal.sqlite3")}
DATABASES["default"]["ATOMIC_REQUESTS"] = False
# The API's and the pages' rate limits count in the cache, and it keeps the anonymous score
# table and exports: per process in memory by default; production sets CACHE_URL
# (redis://...) so that every gunicorn worker counts in one place.
CACHES = {"default": env.cache("CACHE_URL", default="locmemcache://")}
DEFAULT_AUTO_FIELD = "django.db.models.BigAutoField"

PASSWORD_HASHERS = [
    "django.contrib.auth.hashers.Argon2PasswordHasher",
    "django.contrib.auth.hashers.PBKDF2PasswordHasher",
]
AUTH_PASSWORD_VALIDATORS = [
    {"NAME": "django.contrib.auth.password_validation.UserAttributeSimilarityValidator"},
    {"NAME": "django.contrib.auth.password_validation.MinimumLengthValidator"},
    {"NAME": "django.contrib.auth.password_validation.CommonPasswordValidator"},
    {"NAME": "django.contrib.auth.password_validation.NumericPasswordValidator"},
]
# Failed log-ins are counted per username and per client address (portal/security.py); at
# the limit, attempts wait for the window begun by the first failure to end. The address limit
# is higher: a lab behind one NAT address shares it.
AUTHENTICATION_BACKENDS = [
    "portal.security.LoginThrottleBackend",
    "django.contrib.auth.backends.ModelBackend",
]
LOGIN_FAILURE_LIMIT = env.int("LOGIN_FAILURE_LIMIT", default=5)
LOGIN_FAILURE_LIMIT_PER_IP = env.int("LOGIN_FAILURE_LIMIT_PER_IP", default=20)
LOGIN_FAILURE_WINDOW_S = env.int("LOGIN_FAILURE_WINDOW_S", default=15 * 60)
# Reverse proxies in front of the portal: the client's address is then read from
# X-Forwarded-For, one entry per proxy from the right (production: 1, the TLS-terminating
# proxy docker-compose.yml asks for). 0: the header is ignored, as a client can send any. The
# login throttle and the API's rates (REST_FRAMEWORK below) read this one value.
NUM_PROXIES = env.int("NUM_PROXIES", default=0)
LOGIN_URL = "login"
LOGIN_REDIRECT_URL = "home"
LOGOUT_REDIRECT_URL = "home"

# Content-Security-Policy of every answer (portal.security; "'nonce'" is the request's nonce).
# Every setting sends it, so that the browser tests run the pages under it.
CSP_DIRECTIVES = {
    "default-src": ["'self'"],
    "script-src": ["'self'", "'nonce'"],
    # plotly.js inserts <style> elements as it draws (its modebar's rules): inline styles
    # must pass. A nonce here would switch 'unsafe-inline' off, so <style> blocks carry none.
    "style-src": ["'self'", "'unsafe-inline'"],
    "img-src": ["'self'", "data:"],
    "object-src": ["'none'"],
    "base-uri": ["'self'"],
    "frame-ancestors": ["'none'"],
    "form-action": ["'self'"],
}

LANGUAGE_CODE = "en"
TIME_ZONE = "UTC"
USE_I18N = False
USE_TZ = True

STATIC_URL = "static/"
STATICFILES_DIRS = [BASE_DIR / "static"]
STATIC_ROOT = Path(env("STATIC_ROOT", default=str(VAR_DIR / "static")))
STATIC_ROOT.mkdir(parents=True, exist_ok=True)  # whitenoise warns about a missing one
MEDIA_ROOT = Path(env("MEDIA_ROOT", default=str(VAR_DIR / "media")))
MEDIA_URL = "media/"  # never routed: files are downloaded through views, as attachments

# Django spills an upload to disk above this size (and a file read from object storage).
FILE_UPLOAD_MAX_MEMORY_SIZE = 2 * 1024 * 1024

# Files go through Django's storage API only, so that workers on other machines can read
# them; STORAGE_BACKEND names an object-storage backend (django-storages) in production.
STORAGES = {
    "default": default_storage_of(env, spool_bytes=FILE_UPLOAD_MAX_MEMORY_SIZE),
    "staticfiles": {
        "BACKEND": env(
            "STATICFILES_BACKEND",
            default="django.contrib.staticfiles.storage.StaticFilesStorage",
        )
    },
}

# Upload bounds: Django spills to disk above the memory limit; views refuse above the caps.
DATA_UPLOAD_MAX_MEMORY_SIZE = 5 * 1024 * 1024
# A JSON body of the API, or a JSON field of a multipart one (details, sle_runs): a BS's
# details are a few kilobytes (portal/api/parsers.py also bounds the nesting).
API_JSON_MAX_BYTES = env.int("API_JSON_MAX_BYTES", default=1024 * 1024)
# A whole request (an API submission carries every file at once): refused with 413 before
# its body is read, so that no upload fills the disk before the per-item caps below apply.
REQUEST_MAX_BYTES = env.int("REQUEST_MAX_BYTES", default=2 * 1024 * 1024 * 1024)
GROUND_TRUTH_MAX_BYTES = env.int("GROUND_TRUTH_MAX_BYTES", default=200 * 1024 * 1024)
# A trajectory (item 13) or an SLE run: checked a block at a time, so its size costs time
# (about 11 s for 225 MB), never memory.
SUBMISSION_DATA_MAX_BYTES = env.int("SUBMISSION_DATA_MAX_BYTES", default=256 * 1024 * 1024)
# The small tables, read whole: map features (item 10), associations (item 11), REC, and the
# helpers' segments, features and associations. A map holds thousands of features and REC a
# line a second (8 MiB is 300,000 lines); reading 8 MiB costs about 50 MB at its peak.
SUBMISSION_TABLE_MAX_BYTES = env.int("SUBMISSION_TABLE_MAX_BYTES", default=8 * 1024 * 1024)
SUBMISSION_DOCUMENT_MAX_BYTES = env.int("SUBMISSION_DOCUMENT_MAX_BYTES", default=20 * 1024 * 1024)
SUBMISSION_ARCHIVE_MAX_BYTES = env.int("SUBMISSION_ARCHIVE_MAX_BYTES", default=512 * 1024 * 1024)
SUBMISSION_ARCHIVE_MAX_UNPACKED_BYTES = env.int(
    "SUBMISSION_ARCHIVE_MAX_UNPACKED_BYTES", default=4 * 1024 * 1024 * 1024
)
# Scoring reliability (see scoring/services.py): a worker holds a lease on the BS it scores;
# past it the sweep re-enqueues the BS, and a BS that used up its attempts ends as failed.
SCORING_MAX_ATTEMPTS = env.int("SCORING_MAX_ATTEMPTS", default=3)
SCORING_LEASE_S = env.int("SCORING_LEASE_S", default=660)  # above the hard time limit
SCORING_QUEUE_LEASE_S = env.int("SCORING_QUEUE_LEASE_S", default=900)
SCORING_SWEEP_INTERVAL_S = env.int("SCORING_SWEEP_INTERVAL_S", default=60)
# A failed scoring task is retried after this many seconds times its retry number (at most 60).
SCORING_RETRY_DELAY_S = env.int("SCORING_RETRY_DELAY_S", default=5)
# An Idempotency-Key of POST /api/v1/solutions/ answers its retries with the same BS for this
# long (a client retries within minutes; a day covers one left running overnight).
SUBMISSION_REQUEST_KEY_RETENTION_S = env.int("SUBMISSION_REQUEST_KEY_RETENTION_S", default=86400)

# A revoked API token is kept this long (its owner sees when it was revoked), then deleted:
# by a daily task (CELERY_BEAT_SCHEDULE) and whenever its owner makes a new token
# (portal/tokens.py).
API_TOKEN_REVOKED_RETENTION_DAYS = env.int("API_TOKEN_REVOKED_RETENTION_DAYS", default=30)

EMAIL_BACKEND = env("EMAIL_BACKEND", default="django.core.mail.backends.console.EmailBackend")
# The portal's public address (`https://rawseeds.example.org`): a BS's citation and the LaTeX
# export name their URLs on it. Empty: the address the request came to (its host checked
# against ALLOWED_HOSTS).
PORTAL_URL = env("PORTAL_URL", default="")
DEFAULT_FROM_EMAIL = env("DEFAULT_FROM_EMAIL", default="portal@rawseeds.invalid")
SERVER_EMAIL = env("SERVER_EMAIL", default=DEFAULT_FROM_EMAIL)
EMAIL_SUBJECT_PREFIX = "[RAWSEEDS] "
# The portal's staff, told by mail when a BS runs out of scoring attempts (and, as Django
# does, of every server error when DEBUG is off): `Name <a@b>, Other <c@d>`. None by default,
# and then the submitter is not told that anybody was.
ADMINS = admins_parse(env("ADMINS", default=""))

# --- Celery ---------------------------------------------------------------------------------
BROKER_DIR = VAR_DIR / "broker"
CELERY_BROKER_URL = env("CELERY_BROKER_URL", default="filesystem://")
CELERY_TASK_ACKS_LATE = True
CELERY_TASK_REJECT_ON_WORKER_LOST = True
CELERY_WORKER_PREFETCH_MULTIPLIER = 1
CELERY_TASK_SOFT_TIME_LIMIT = env.int("CELERY_TASK_SOFT_TIME_LIMIT", default=540)
CELERY_TASK_TIME_LIMIT = env.int("CELERY_TASK_TIME_LIMIT", default=600)
# Redis re-delivers an unacknowledged task after the visibility timeout: it must exceed the
# hard time limit, or a long scoring would run twice at once.
CELERY_VISIBILITY_TIMEOUT = env.int("CELERY_VISIBILITY_TIMEOUT", default=900)
CELERY_TASK_SERIALIZER = "json"
CELERY_ACCEPT_CONTENT = ["json"]
CELERY_RESULT_BACKEND = None
CELERY_TASK_IGNORE_RESULT = True
CELERY_BROKER_CONNECTION_RETRY_ON_STARTUP = True
if CELERY_BROKER_URL.startswith("filesystem://"):
    # The transport does not create its folders; control_folder defaults to ./control.
    for folder in ("queue", "control", "processed"):
        (BROKER_DIR / folder).mkdir(parents=True, exist_ok=True)
    CELERY_BROKER_TRANSPORT_OPTIONS = {
        "data_folder_in": str(BROKER_DIR / "queue"),
        "data_folder_out": str(BROKER_DIR / "queue"),
        "control_folder": str(BROKER_DIR / "control"),
        "processed_folder": str(BROKER_DIR / "processed"),
        "store_processed": False,
    }
else:
    CELERY_BROKER_TRANSPORT_OPTIONS = {
        "visibility_timeout": CELERY_VISIBILITY_TIMEOUT,
        "unacked_restore_interval": 2,
        "unacked_restore_throttle": 1,
    }
CELERY_BEAT_SCHEDULE: dict[str, dict[str, object]] = {
    "sweep-stuck-submissions": {
        "task": "scoring.tasks.sweep_stuck_submissions",
        "schedule": SCORING_SWEEP_INTERVAL_S,
    },
    "prune-revoked-tokens": {
        "task": "portal.tasks.prune_revoked_tokens",
        "schedule": 24 * 3600,
    },
    "prune-request-keys": {
        "task": "submissions.tasks.prune_request_keys",
        "schedule": 3600,
    },
}

# --- API (/api/v1/, portal/api/) -------------------------------------------------------------
# Writes need an account; reads are public, and every view checks who may see what (the
# selectors' object permissions). Rates are per user (per address when anonymous), and
# SUBMISSION_QUOTA_PER_DAY caps the BSs a user submits per UTC day (failed ones do not count).
SUBMISSION_QUOTA_PER_DAY = env.int("SUBMISSION_QUOTA_PER_DAY", default=20)
REST_FRAMEWORK = {
    "DEFAULT_AUTHENTICATION_CLASSES": [
        "portal.api.auth.TokenAuthentication",
        "rest_framework.authentication.SessionAuthentication",
    ],
    "DEFAULT_PERMISSION_CLASSES": ["rest_framework.permissions.IsAuthenticatedOrReadOnly"],
    "DEFAULT_THROTTLE_CLASSES": [
        "portal.api.throttles.UserRateThrottle",
        "portal.api.throttles.AnonRateThrottle",
    ],
    "DEFAULT_THROTTLE_RATES": {
        "user": env("API_THROTTLE_USER", default="120/min"),
        "anon": env("API_THROTTLE_ANON", default="30/min"),
        "token_create": env("API_THROTTLE_TOKEN_CREATE", default="10/min"),
    },
    "DEFAULT_RENDERER_CLASSES": ["rest_framework.renderers.JSONRenderer"],
    "DEFAULT_PARSER_CLASSES": [
        "portal.api.parsers.JSONParser",  # bounded depth; the body an object
        "rest_framework.parsers.MultiPartParser",
        "rest_framework.parsers.FormParser",
    ],
    "EXCEPTION_HANDLER": "portal.api.errors.exception_handler",
    "NUM_PROXIES": NUM_PROXIES,  # DRF's default (None) trusts any X-Forwarded-For
    # `format` is a parameter of the score table, not a renderer switch (JSON only here).
    "URL_FORMAT_OVERRIDE": None,
    "DEFAULT_SCHEMA_CLASS": "portal.api.errors.AutoSchema",
}
# Pages that cost the most, rated as the API is (portal/ratelimits.py): per user when signed
# in, per address when anonymous, past the rate 429 with Retry-After. A person never reaches
# these; a script looping over them does within a minute. The helpers page and making a
# token on the profile page are sign-in only: they have no anonymous rate.
PAGE_THROTTLE_RATES = {
    # ?format=csv|json|latex of the score table: up to EXPORT_MAX_ROWS rows, streamed (about
    # 8 MiB at the peak whatever the rows), seconds of CPU each when not cached
    # (docs/reliability.md).
    "export": {
        "user": env("PAGE_THROTTLE_EXPORT_USER", default="10/min"),
        "anon": env("PAGE_THROTTLE_EXPORT_ANON", default="5/min"),
    },
    # A BS page, with its plots (its polled status block is not counted).
    "solution_page": {
        "user": env("PAGE_THROTTLE_SOLUTION_USER", default="60/min"),
        "anon": env("PAGE_THROTTLE_SOLUTION_ANON", default="30/min"),
    },
    # The helpers page, GET and POST (corners from segments, RT from associations).
    "helpers": {"user": env("PAGE_THROTTLE_HELPERS_USER", default="20/min")},
    # Making a token on the profile page: the API's token rate unless set apart.
    "token_create": {
        "user": env(
            "PAGE_THROTTLE_TOKEN_CREATE",
            default=REST_FRAMEWORK["DEFAULT_THROTTLE_RATES"]["token_create"],
        )
    },
}
SPECTACULAR_SETTINGS = {
    "TITLE": "RAWSEEDS Benchmark Portal API",
    "DESCRIPTION": (
        "Everything the portal's pages do for a submitter: the catalog, the ground truth, the "
        "score table, Benchmark Solutions (create, upload, submit, publish, hide) and their "
        "scores. Authenticate with `Authorization: Token <key>` (make a token on your "
        "profile page, /accounts/profile/) or with the browser's session. Every error is one "
        "JSON object under the key `error`, with the keys `code`, `message`, `field`, `file`, "
        "`line` and `reason`."
    ),
    "VERSION": "1.0.0",
    "SERVE_INCLUDE_SCHEMA": False,
    "SCHEMA_PATH_PREFIX": "/api/v1",
    "COMPONENT_SPLIT_REQUEST": True,
    "ENUM_NAME_OVERRIDES": {
        "RTSourceEnum": "submissions.models.RTSource",
        "PoseSourceEnum": "catalog.models.PoseSource",
        "StatusEnum": "submissions.models.Status",
    },
    "SWAGGER_UI_DIST": "SIDECAR",
    "SWAGGER_UI_FAVICON_HREF": "SIDECAR",
    "REDOC_DIST": "SIDECAR",
}

LOGGING = {
    "version": 1,
    "disable_existing_loggers": False,
    "handlers": {"console": {"class": "logging.StreamHandler"}},
    "root": {"handlers": ["console"], "level": env("LOG_LEVEL", default="INFO")},
    "loggers": {"django.db.backends": {"level": "WARNING"}},
}
