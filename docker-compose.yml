# Production: PostgreSQL, Redis, gunicorn, N Celery workers and exactly one scheduler.
#
#   cp .env.example .env      # then set every value marked "required"
#   docker compose up -d --build
#   docker compose up -d --scale worker=4    # or WORKER_REPLICAS=4 in .env
#
# The web service listens on plain HTTP; put a TLS-terminating reverse proxy in front that
# passes the Host header and sets X-Forwarded-Proto (production redirects plain HTTP to https
# and marks cookies secure). `make run` is the embedded default for one machine; this is not.

x-portal: &portal
  build: .
  image: rawseeds-portal:latest
  # Everything .env.example lists, e.g. EMAIL_URL and ADMINS (the staff mailed when a BS
  # runs out of scoring attempts); the values below are not .env's to change.
  env_file: .env
  environment:
    DJANGO_SETTINGS_MODULE: portal.settings.production
    # Where the image and the media volume put things: not for .env to change.
    VAR_DIR: /var/lib/portal
    MEDIA_ROOT: /var/lib/portal/media
    STATIC_ROOT: /app/staticfiles
  volumes:
    - media:/var/lib/portal/media  # uploads and ground truth: every worker reads them
  restart: unless-stopped
  depends_on:
    db:
      condition: service_healthy
    redis:
      condition: service_healthy
    migrate:
      condition: service_completed_successfully

services:
  db:
    image: postgres:15
    environment:
      POSTGRES_DB: ${POSTGRES_DB:-rawseeds}
      POSTGRES_USER: ${POSTGRES_USER:-rawseeds}
      POSTGRES_PASSWORD: ${POSTGRES_PASSWORD:?set POSTGRES_PASSWORD in .env}
    volumes:
      - pgdata:/var/lib/postgresql/data
    healthcheck:
      test: ["CMD-SHELL", "pg_isready -U \"$${POSTGRES_USER}\" -d \"$${POSTGRES_DB}\""]
      interval: 5s
      timeout: 5s
      retries: 10
    restart: unless-stopped

  redis:
    image: redis:7
    # Append-only file: queued tasks survive a restart of Redis.
    command: ["redis-server", "--appendonly", "yes"]
    volumes:
      - redisdata:/data
    healthcheck:
      test: ["CMD", "redis-cli", "ping"]
      interval: 5s
      timeout: 5s
      retries: 10
    restart: unless-stopped

  # One-shot: the schema is up to date before anything that uses it starts.
  migrate:
    <<: *portal
    command: ["python", "manage.py", "migrate", "--noinput"]
    restart: "no"
    depends_on:
      db:
        condition: service_healthy

  web:
    <<: *portal
    # Threaded workers with a keep-alive longer than a user's pause between pages: what
    # benchmarks/load.py measured (0 errors, score-table p95 < 500 ms at 50 users on 2
    # cores); with sync workers and the 2 s default, requests on a closing idle connection
    # were reset. WEB_CONCURRENCY (processes) is read by gunicorn itself.
    command: ["gunicorn", "portal.wsgi:application", "--bind", "0.0.0.0:8000",
              "--worker-class", "gthread", "--threads", "${WEB_THREADS:-4}",
              "--keep-alive", "15", "--access-logfile", "-"]
    ports:
      - "${WEB_BIND:-127.0.0.1}:${WEB_PORT:-8000}:8000"
    healthcheck:
      # The login page, asked as the proxy asks: a host from ALLOWED_HOSTS and
      # X-Forwarded-Proto https (plain HTTP would get the redirect to https).
      test:
        - CMD
        - python
        - -c
        - >-
          import os, urllib.request as u;
          host = os.environ['ALLOWED_HOSTS'].split(',')[0].strip().lstrip('*.') or 'localhost';
          u.urlopen(u.Request('http://127.0.0.1:8000/accounts/login/',
          headers={'Host': host, 'X-Forwarded-Proto': 'https'}), timeout=5)
      interval: 30s
      timeout: 10s
      retries: 3
      start_period: 20s

  worker:
    <<: *portal
    command: ["celery", "-A", "portal", "worker", "--loglevel", "INFO",
              "--concurrency", "${WORKER_CONCURRENCY:-2}"]
    deploy:
      replicas: ${WORKER_REPLICAS:-2}
    # SIGTERM is a warm shutdown: the running scorings finish first. One still running when
    # the grace period ends is killed, and Redis hands it to another worker after
    # CELERY_VISIBILITY_TIMEOUT.
    stop_grace_period: 2m
    healthcheck:
      test: ["CMD-SHELL", "celery -A portal inspect ping --timeout 10 -d \"celery@$${HOSTNAME}\""]
      interval: 60s
      timeout: 30s
      retries: 3
      start_period: 30s

  # Celery beat: exactly one, or the periodic tasks run once per copy. Its schedule state is
  # disposable (a restart only re-runs what was due), so it stays in the container.
  scheduler:
    <<: *portal
    command: ["celery", "-A", "portal", "beat", "--loglevel", "INFO",
              "--schedule", "/tmp/celerybeat-schedule"]
    deploy:
      replicas: 1

  # Object storage for uploads and ground truth (docs/scaling.md): with it, workers can run
  # on other hosts, which need no media volume. Off unless asked for:
  #   docker compose --profile objectstore up -d minio minio-bucket
  # then in .env: STORAGE_BACKEND=s3, S3_ENDPOINT_URL=http://minio:9000, S3_BUCKET=rawseeds,
  # S3_ACCESS_KEY_ID / S3_SECRET_ACCESS_KEY = MINIO_ROOT_USER / MINIO_ROOT_PASSWORD.
  minio:
    image: minio/minio:RELEASE.2025-04-22T22-12-26Z
    profiles: ["objectstore"]
    command: ["server", "/data", "--console-address", ":9001"]
    environment:
      MINIO_ROOT_USER: ${MINIO_ROOT_USER:-rawseeds}
      MINIO_ROOT_PASSWORD: ${MINIO_ROOT_PASSWORD:?set MINIO_ROOT_PASSWORD in .env}
    volumes:
      - objectdata:/data
    healthcheck:
      test: ["CMD", "mc", "ready", "local"]
      interval: 5s
      timeout: 5s
      retries: 10
    restart: unless-stopped

  # One-shot: the bucket exists, private (the portal serves every download itself).
  minio-bucket:
    image: minio/mc:RELEASE.2025-04-16T18-13-26Z
    profiles: ["objectstore"]
    depends_on:
      minio:
        condition: service_healthy
    entrypoint: ["/bin/sh", "-c"]
    command:
      - >-
        mc alias set store http://minio:9000 "$${MINIO_ROOT_USER}" "$${MINIO_ROOT_PASSWORD}" &&
        mc mb --ignore-existing "store/$${S3_BUCKET:-rawseeds}" &&
        mc anonymous set none "store/$${S3_BUCKET:-rawseeds}"
    environment:
      MINIO_ROOT_USER: ${MINIO_ROOT_USER:-rawseeds}
      MINIO_ROOT_PASSWORD: ${MINIO_ROOT_PASSWORD:?set MINIO_ROOT_PASSWORD in .env}
      S3_BUCKET: ${S3_BUCKET:-rawseeds}
    restart: "no"

volumes:
  pgdata:
  redisdata:
  media:
  objectdata:
