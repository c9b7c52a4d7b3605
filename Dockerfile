# The portal's one image: web (gunicorn), worker and scheduler (celery) all run it, with the
# command docker-compose.yml gives each. Production settings; nothing secret is baked in.

# The engine's C table parser (scoring/engine/readers/_plain.c), compiled in a stage of its
# own so that the image itself carries no compiler: the workers parse uploads with it (about
# four times faster than the pure numpy path it falls back to). Built in place, since the
# code runs from /app (PYTHONPATH), not from the copy `pip install` puts in site-packages.
FROM python:3.11-slim AS parser
RUN apt-get update \
    && apt-get install -y --no-install-recommends gcc libc6-dev \
    && rm -rf /var/lib/apt/lists/*
WORKDIR /src
COPY pyproject.toml README.md ./
COPY scoring/engine/readers/_plain.c scoring/engine/readers/
RUN pip install --no-cache-dir "setuptools>=77" \
    && python -c "from setuptools import setup; setup()" build_ext --inplace

FROM python:3.11-slim

# PYTHONPATH=/app: the code runs from /app, where templates/ and static/ are (settings find
# them beside the portal package), not from the copy `pip install` puts in site-packages.
ENV PYTHONDONTWRITEBYTECODE=1 \
    PYTHONUNBUFFERED=1 \
    PIP_NO_CACHE_DIR=1 \
    PIP_DISABLE_PIP_VERSION_CHECK=1 \
    PYTHONPATH=/app \
    DJANGO_SETTINGS_MODULE=portal.settings.production \
    VAR_DIR=/var/lib/portal \
    MEDIA_ROOT=/var/lib/portal/media \
    STATIC_ROOT=/app/staticfiles

# A fixed uid, so the files the shared media volume holds keep one owner across rebuilds.
RUN groupadd --system --gid 10001 portal \
    && useradd --system --uid 10001 --gid portal --home-dir /app --no-create-home portal \
    && mkdir -p /var/lib/portal/media \
    && chown -R portal:portal /var/lib/portal

WORKDIR /app
COPY . /app
COPY --from=parser /src/scoring/engine/readers/_plain.*.so /app/scoring/engine/readers/
# Without a compiler here the extension's build in this install is skipped (it is optional):
# /app's copy from the stage above is the one imported.
RUN pip install /app

# The manifest storage of production needs the collected files and their manifest in the
# image. The settings refuse to load without these variables, so collectstatic gets
# throw-away values for this one command: nothing here reaches the running containers.
RUN SECRET_KEY=collectstatic-only-not-a-real-key-000000000000000000000 \
    ALLOWED_HOSTS=localhost \
    DATABASE_URL=sqlite:////tmp/collectstatic.sqlite3 \
    CELERY_BROKER_URL=redis://localhost:6379/0 \
    python manage.py collectstatic --noinput

USER portal
EXPOSE 8000
# docker-compose.yml gives every service its own command; this one is the web server.
# gunicorn reads WEB_CONCURRENCY (number of workers) from the environment.
CMD ["gunicorn", "portal.wsgi:application", "--bind", "0.0.0.0:8000", "--access-logfile", "-"]
