"""Production settings: `check --deploy` is clean, and a value that must be set stops the start.

Subprocesses only (no pytest-django database): each test imports the production settings in a
fresh interpreter with exactly the environment it gives.
"""

import os
import secrets
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]


def production_env(var_dir: Path, **overrides: str | None) -> dict[str, str]:
    """What docker-compose gives the portal (see .env.example); None removes a variable."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("DJANGO_", "SECURE_"))}
    env.update(
        DJANGO_SETTINGS_MODULE="portal.settings.production",
        SECRET_KEY=secrets.token_urlsafe(64),  # 86 characters, no "django-insecure-" prefix
        ALLOWED_HOSTS="portal.example.org",
        DATABASE_URL="postgres://postgres@127.0.0.1:5432/rawseeds",
        CELERY_BROKER_URL="redis://127.0.0.1:6379/0",
        VAR_DIR=str(var_dir),
    )
    for key, value in overrides.items():
        if value is None:
            env.pop(key, None)
        else:
            env[key] = value
    return env


def manage(env: dict[str, str], *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "manage.py", *args],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_check_deploy_is_clean(tmp_path: Path) -> None:
    result = manage(production_env(tmp_path), "check", "--deploy", "--fail-level", "WARNING")
    assert result.returncode == 0, result.stdout + result.stderr
    assert "no issues" in result.stdout


def test_production_refuses_to_start_without_secret_key(tmp_path: Path) -> None:
    result = manage(production_env(tmp_path, SECRET_KEY=None), "check")
    assert result.returncode != 0, result.stdout
    assert "SECRET_KEY" in result.stderr
