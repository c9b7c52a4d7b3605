"""The Django project: settings, URLs, the Celery app, site pages and accounts."""

from portal.celery import app as celery_app

__all__ = ["celery_app"]
