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
        CACHE_URL="redis://127.0.0.1:6379/1",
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


def python_in_production(tmp_path: Path, code: str) -> subprocess.CompletedProcess[str]:
    """`python -c code` in a fresh interpreter with the production settings."""
    return subprocess.run(
        [sys.executable, "-c", code],
        cwd=ROOT,
        env=production_env(tmp_path),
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


def test_production_refuses_the_embedded_default_s_public_secret_key(tmp_path: Path) -> None:
    from portal.settings.base import EMBEDDED_SECRET_KEY

    for key in (EMBEDDED_SECRET_KEY, EMBEDDED_SECRET_KEY + "-and-more"):
        result = manage(production_env(tmp_path, SECRET_KEY=key), "check", "--deploy")
        assert result.returncode != 0, (key, result.stdout)
        assert "SECRET_KEY is the embedded default's, which is public" in result.stderr


def test_production_refuses_a_weak_secret_key(tmp_path: Path) -> None:
    for key in ("short-but-random-9f2c", "a" * 80, "django-insecure-" + secrets.token_urlsafe(50)):
        result = manage(production_env(tmp_path, SECRET_KEY=key), "check", "--deploy")
        assert result.returncode != 0, (key, result.stdout)
        assert "SECRET_KEY is weak" in result.stderr


def test_production_refuses_any_host(tmp_path: Path) -> None:
    for hosts in ("*", "portal.example.org, *"):
        result = manage(production_env(tmp_path, ALLOWED_HOSTS=hosts), "check", "--deploy")
        assert result.returncode != 0, (hosts, result.stdout)
        assert "ALLOWED_HOSTS may not be '*'" in result.stderr
    # A leading dot is a domain and its subdomains, not any host: still accepted.
    result = manage(
        production_env(tmp_path, ALLOWED_HOSTS=".example.org"),
        "check",
        "--deploy",
        "--fail-level",
        "WARNING",
    )
    assert result.returncode == 0, result.stdout + result.stderr


def test_production_reads_the_proxies_in_front_from_the_environment(tmp_path: Path) -> None:
    """One value for the login throttle and the API's rates alike."""
    code = (
        "import django; django.setup(); from django.conf import settings;"
        "print(settings.NUM_PROXIES, settings.REST_FRAMEWORK['NUM_PROXIES'])"
    )
    for value, expected in ((None, "1 1"), ("0", "0 0"), ("2", "2 2")):
        env = production_env(tmp_path, NUM_PROXIES=value)
        result = subprocess.run(
            [sys.executable, "-c", code],
            cwd=ROOT,
            env=env,
            capture_output=True,
            text=True,
            timeout=120,
        )
        assert result.returncode == 0, result.stderr
        assert result.stdout.split()[-2:] == expected.split()


def test_production_refuses_a_per_process_cache(tmp_path: Path) -> None:
    """Login-failure counts and API rates must be shared by every gunicorn worker."""
    for value in ("locmemcache://", None):
        result = manage(production_env(tmp_path, CACHE_URL=value), "check")
        assert result.returncode != 0, (value, result.stdout)
        assert "CACHE_URL" in result.stderr or "shared cache" in result.stderr


def test_production_hashes_passwords_with_argon2(tmp_path: Path) -> None:
    code = (
        "import django; django.setup();"
        "from django.contrib.auth.hashers import make_password, check_password;"
        "h = make_password('a-long-passphrase-42');"
        "print(h.split('$')[0], h.split('$')[1], check_password('a-long-passphrase-42', h))"
    )
    result = python_in_production(tmp_path, code)
    assert result.returncode == 0, result.stderr
    assert result.stdout.split() == ["argon2", "argon2id", "True"]


def test_production_sends_the_security_headers(tmp_path: Path) -> None:
    """HSTS, secure cookies, the CSP and nosniff on an https answer of the production stack."""
    code = (
        "import django; django.setup();"
        "from django.conf import settings; from django.test import Client;"
        "r = Client().get('/api/v1/none/', secure=True, HTTP_HOST='portal.example.org');"
        "print(r.status_code);"
        "print(r['Strict-Transport-Security']);"
        "print(r['X-Content-Type-Options'], r['X-Frame-Options']);"
        "print(settings.SESSION_COOKIE_SECURE, settings.CSRF_COOKIE_SECURE);"
        "print(r['Content-Security-Policy'])"
    )
    result = python_in_production(tmp_path, code)
    assert result.returncode == 0, result.stderr
    status, hsts, sniff_frame, cookies, csp = result.stdout.splitlines()[-5:]
    assert status == "404"  # a page that needs neither the database nor collected files
    assert hsts == "max-age=31536000; includeSubDomains; preload"
    assert sniff_frame == "nosniff DENY" and cookies == "True True"
    assert "script-src 'self' 'nonce-" in csp and "frame-ancestors 'none'" in csp
