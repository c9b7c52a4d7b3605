"""Where `rawseeds-portal login` keeps the portal's URL and the token.

`$RAWSEEDS_PORTAL_CONFIG` names the file if set; otherwise `~/.config/rawseeds-portal/
config.toml` (`$XDG_CONFIG_HOME` is honoured). The file holds a secret: it is written with
mode 0600 (its folder 0700 when made here), replaced atomically, and refused when others can
read it.
"""

from __future__ import annotations

import json
import os
import stat
import tempfile
import tomllib
from dataclasses import dataclass
from pathlib import Path

CONFIG_ENV = "RAWSEEDS_PORTAL_CONFIG"
FILE_MODE = 0o600


class ConfigError(Exception):
    """The configuration is missing or cannot be used (the message says what to do)."""


@dataclass(frozen=True)
class Config:
    url: str
    token: str


def config_path() -> Path:
    explicit = os.environ.get(CONFIG_ENV)
    if explicit:
        return Path(explicit).expanduser()
    base = os.environ.get("XDG_CONFIG_HOME") or Path.home() / ".config"
    return Path(base) / "rawseeds-portal" / "config.toml"


def load_config(path: Path | None = None) -> Config:
    path = path or config_path()
    try:
        mode = path.stat().st_mode
        data = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(
            f"{path}: not logged in: run `rawseeds-portal login --url URL --username NAME "
            "--password-stdin` first"
        ) from None
    except (OSError, UnicodeDecodeError, tomllib.TOMLDecodeError) as error:
        raise ConfigError(f"{path}: cannot read the configuration: {error}") from None
    if os.name == "posix" and mode & (stat.S_IRWXG | stat.S_IRWXO):
        raise ConfigError(
            f"{path}: holds a token but others may read it (mode {stat.S_IMODE(mode):o}): "
            f"run `chmod 600 {path}`"
        )
    url, token = data.get("url"), data.get("token")
    if not isinstance(url, str) or not url or not isinstance(token, str) or not token:
        raise ConfigError(f"{path}: needs `url` and `token`: run `rawseeds-portal login` again")
    return Config(url=url, token=token)


def load_config_if_any(path: Path | None = None) -> Config | None:
    """The configuration, or None when there is none (public reads need no login)."""
    path = path or config_path()
    if not path.exists():
        return None
    return load_config(path)


def save_config(config: Config, path: Path | None = None) -> Path:
    """Write the configuration (mode 0600) and return where."""
    path = path or config_path()
    if not path.parent.exists():
        path.parent.mkdir(parents=True, mode=0o700)
    # json.dumps writes a valid TOML basic string for any text (same escapes).
    text = (
        "# rawseeds-portal: the portal and the API token (keep this file private)\n"
        f"url = {json.dumps(config.url)}\n"
        f"token = {json.dumps(config.token)}\n"
    )
    descriptor, temporary = tempfile.mkstemp(dir=path.parent, prefix=".config-", suffix=".tmp")
    try:
        os.fchmod(descriptor, FILE_MODE)
        with os.fdopen(descriptor, "w", encoding="utf-8") as out:
            out.write(text)
        os.replace(temporary, path)
    except BaseException:
        Path(temporary).unlink(missing_ok=True)
        raise
    return path
