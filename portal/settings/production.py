"""Production: PostgreSQL, Redis, N workers, gunicorn. Every value that must be set has no
default, so a missing one stops the process at start with the variable's name."""

import environ

from portal.settings.base import *  # noqa: F403
from portal.settings.base import EMBEDDED_SECRET_KEY, env

DEBUG = False
SECRET_KEY = env("SECRET_KEY")
# Refused at start, not warned about by `check --deploy` alone (which nothing runs before
# gunicorn): the embedded default's key is in this repository, so anyone could sign sessions
# and password-reset links with it; and Django's own rule for a weak key (check W009).
if SECRET_KEY.startswith(EMBEDDED_SECRET_KEY[:27]):
    raise environ.ImproperlyConfigured(
        "SECRET_KEY is the embedded default's, which is public: set a random one of 50+ "
        'characters (python3 -c "import secrets; print(secrets.token_urlsafe(64))")'
    )
if len(SECRET_KEY) < 50 or len(set(SECRET_KEY)) < 5 or SECRET_KEY.startswith("django-insecure-"):
    raise environ.ImproperlyConfigured(
        "SECRET_KEY is weak: give 50 or more random characters, not Django's django-insecure- "
        "development key"
    )
ALLOWED_HOSTS = env.list("ALLOWED_HOSTS")
# '*' would answer any Host header: password-reset links and absolute URLs could then name an
# attacker's host. A leading dot (.example.org) still matches subdomains.
if "*" in (host.strip() for host in ALLOWED_HOSTS):
    raise environ.ImproperlyConfigured(
        "ALLOWED_HOSTS may not be '*' in production: name the portal's host names "
        "(ALLOWED_HOSTS=portal.example.org; .example.org for its subdomains)"
    )
DATABASES = {"default": env.db("DATABASE_URL")}
DATABASES["default"]["CONN_MAX_AGE"] = env.int("CONN_MAX_AGE", default=60)
# A persistent connection that a database restart broke is replaced when a request or task
# starts, instead of failing its first query (tests/reliability).
DATABASES["default"]["CONN_HEALTH_CHECKS"] = True
CELERY_BROKER_URL = env("CELERY_BROKER_URL")
if CELERY_BROKER_URL.startswith("filesystem://"):
    raise environ.ImproperlyConfigured("production needs a real broker (redis://...)")
CELERY_BROKER_TRANSPORT_OPTIONS = {
    "visibility_timeout": CELERY_VISIBILITY_TIMEOUT,  # noqa: F405
    "unacked_restore_interval": 2,
    "unacked_restore_throttle": 1,
}

# Login throttling and the API's rates count in the cache: every gunicorn worker must see the
# same counts, so a per-process cache is refused (CACHE_URL=redis://redis:6379/1; not the
# broker's database, which a cache clear would empty).
CACHES = {"default": env.cache("CACHE_URL")}
if CACHES["default"]["BACKEND"].rsplit(".", 1)[-1] in ("LocMemCache", "DummyCache"):
    raise environ.ImproperlyConfigured("production needs a shared cache: CACHE_URL=redis://...")
# The TLS-terminating reverse proxy in front (docker-compose.yml): client addresses, for the
# login throttle and the API's rates, are what it puts in X-Forwarded-For.
NUM_PROXIES = env.int("NUM_PROXIES", default=1)
REST_FRAMEWORK["NUM_PROXIES"] = NUM_PROXIES  # noqa: F405

STORAGES["staticfiles"]["BACKEND"] = "whitenoise.storage.CompressedManifestStaticFilesStorage"  # noqa: F405

SECURE_PROXY_SSL_HEADER = ("HTTP_X_FORWARDED_PROTO", "https")
SECURE_SSL_REDIRECT = env.bool("SECURE_SSL_REDIRECT", default=True)
SECURE_HSTS_SECONDS = env.int("SECURE_HSTS_SECONDS", default=31536000)
SECURE_HSTS_INCLUDE_SUBDOMAINS = True
SECURE_HSTS_PRELOAD = True
SECURE_CONTENT_TYPE_NOSNIFF = True
SECURE_REFERRER_POLICY = "same-origin"
SESSION_COOKIE_SECURE = True
CSRF_COOKIE_SECURE = True
SESSION_COOKIE_HTTPONLY = True
X_FRAME_OPTIONS = "DENY"
# EMAIL_URL, e.g. smtp+tls://user:password@smtp.example.org:587; the console by default, so
# that a portal without a mail server still logs what it would have sent.
vars().update(env.email_url("EMAIL_URL", default="consolemail://"))
