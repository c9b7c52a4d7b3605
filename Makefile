# The two commands of the README. Everything a fresh machine needs is installed from here.
PYTHON ?= python3.11
VENV   := .venv
PY     := $(VENV)/bin/python
STAMP  := $(VENV)/.installed-test
RUN_STAMP := $(VENV)/.installed-run
# Where `make run` serves the portal: `make run RUN_PORT=8001`.
RUN_HOST ?= 127.0.0.1
RUN_PORT ?= 8000

.PHONY: run test lint bench bench-load clean services browser latex dist

# The suite's services: PostgreSQL and Redis at their URLs (the local servers by default).
# On the project's machines they run before the session and for CI; elsewhere, on Debian with
# the packages installed, they are started here.
TEST_DATABASE_URL ?= postgres://postgres@127.0.0.1:5432/postgres
TEST_CELERY_BROKER_URL ?= redis://127.0.0.1:6379/12
export TEST_CELERY_BROKER_URL

$(PY):
	$(PYTHON) -m venv $(VENV)
	$(PY) -m pip install --quiet --upgrade pip

# Reinstall only when the project's dependencies change, or the C parser's source (the
# editable install builds scoring/engine/readers/_plain*.so in place).
$(STAMP): pyproject.toml scoring/engine/readers/_plain.c | $(PY)
	$(PY) -m pip install --quiet -e '.[test]'
	touch $@

# `make run` needs only the project's own dependencies, not the test extras.
$(RUN_STAMP): pyproject.toml scoring/engine/readers/_plain.c | $(PY)
	$(PY) -m pip install --quiet -e .
	touch $@

# The embedded default (SQLite + Celery filesystem broker under ./var): migrate, load the demo
# benchmark and the demo curator (both idempotent), then the web server and one worker in the
# foreground until Ctrl-C. `exec` makes the launcher make's own child, so signals reach it.
run: $(RUN_STAMP)
	$(PY) manage.py migrate --noinput
	$(PY) manage.py seed_demo
	$(PY) manage.py demo_curator --url http://$(RUN_HOST):$(RUN_PORT)/
	exec $(PY) -m portal.run --host $(RUN_HOST) --port $(RUN_PORT)

services:
	@pg_isready -q -d "$(TEST_DATABASE_URL)" || pg_ctlcluster --skip-systemctl-redirect $$(ls /etc/postgresql) main start
	@redis-cli -u "$(TEST_CELERY_BROKER_URL)" ping >/dev/null 2>&1 || redis-server --daemonize yes --bind 127.0.0.1 -::1 --port 6379 --save "" --appendonly no
	@pg_isready -d "$(TEST_DATABASE_URL)" && redis-cli -u "$(TEST_CELERY_BROKER_URL)" ping

# Browser tests drive Debian's Chromium through Playwright (no browser download).
browser:
	@command -v chromium >/dev/null || (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium)

# The LaTeX export is compiled with plain pdflatex (texlive-latex-base: about 12 MB).
latex:
	@command -v pdflatex >/dev/null || (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq texlive-latex-base)

lint: $(STAMP)
	$(VENV)/bin/ruff check .
	$(VENV)/bin/ruff format --check .

# The suite on both cores (pytest-xdist): each worker process has its own test database,
# Redis db and media folder (portal/settings/test.py, docs/testing.md). `--dist loadfile` keeps
# a file's tests on one worker, so a module's fixtures (the seed once per module) are made once.
TEST_WORKERS ?= 2
test: $(STAMP) lint services browser latex
	$(PY) -m pytest -n $(TEST_WORKERS) --dist loadfile

# The three wheels (rawseeds-scoring, rawseeds-client, rawseeds-portal) into dist/, each built
# from the repository's own files by packages/build.py (which says what goes where).
dist: $(STAMP)
	rm -rf dist
	$(PY) packages/build.py --out dist

# Issue 15's goals 1-4, each figure beside its goal: the engine against evo, the BS page in
# Chromium, every score-table view at 10,000 and 100,000 BSs (then re-scoring 1,000 BSs with
# 1 and 2 workers, benchmarks/rescore.py). About 25 minutes, most of it seeding 100,000 BSs.
bench: $(STAMP) services browser
	$(PY) benchmarks/scoring.py
	$(PY) benchmarks/bs_page.py
	$(PY) benchmarks/portal.py

# The load scenario (benchmarks/load.py): gunicorn + PostgreSQL + Redis + 2 workers, on loopback,
# stepping through 50, 100, 150... users (30 s each) until a request type's p95 passes 500 ms. The test extras include locust.
bench-load: $(STAMP) services
	$(PY) benchmarks/load.py

clean:
	rm -rf $(VENV) .pytest_cache .ruff_cache .hypothesis dist build scoring/engine/readers/_plain.*.so
