"""The suite runs against PostgreSQL and Redis (URLs from the environment, local by default)."""

from portal.settings.base import *  # noqa: F403
from portal.settings.base import env

DATABASES = {
    "default": env.db("TEST_DATABASE_URL", default="postgres://postgres@127.0.0.1:5432/rawseeds")
}
CELERY_BROKER_URL = env("TEST_CELERY_BROKER_URL", default="redis://127.0.0.1:6379/15")
CELERY_BROKER_TRANSPORT_OPTIONS = {
    "visibility_timeout": CELERY_VISIBILITY_TIMEOUT,  # noqa: F405
    "unacked_restore_interval": 2,
    "unacked_restore_throttle": 1,
}
PASSWORD_HASHERS = ["django.contrib.auth.hashers.MD5PasswordHasher"]  # speed: tests only
EMAIL_BACKEND = "django.core.mail.backends.locmem.EmailBackend"
# Worker processes started by the tests read the same files: they get the same folder.
MEDIA_ROOT = env.path("TEST_MEDIA_ROOT", default=str(VAR_DIR / "test-media"))  # noqa: F405
