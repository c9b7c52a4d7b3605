"""Reading `manifest.toml`'s values: the line of every key (tomllib gives none), and typed
reads (a table, a string, a list of strings, a number, a person, a path inside the folder)
that record each problem at its line and go on."""

from __future__ import annotations

import difflib
import math
import re
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path, PurePosixPath

from scoring.engine.text import text_problem
from scoring.engine.uploads import MAX_SHOWN, safe_display_name

_PERSON_KEYS = ("name", "email")


_EMAIL = re.compile(r"[^@\s]+@[^@\s]+\.[^@\s]+\Z")


def shown_path(path: str | Path) -> str:
    """A local path for messages: every part as the portal shows a file name."""
    return "/".join(safe_display_name(part) if part else part for part in str(path).split("/"))


def quoted(value: str) -> str:
    """A string of the manifest in a message: repr (controls and bidi escaped), cut short."""
    return repr(value) if len(value) <= MAX_SHOWN else repr(value[:MAX_SHOWN]) + "…"


@dataclass(frozen=True)
class Problem:
    """One thing wrong with a submission folder, shown as `file:line: reason`."""

    file: str
    line: int | None
    reason: str

    def __str__(self) -> str:
        if self.line is not None:
            return f"{self.file}:{self.line}: {self.reason}"
        return f"{self.file}: {self.reason}"


@dataclass(frozen=True)
class Person:
    name: str
    email: str


class _Lines:
    """Best-effort line numbers of keys in the manifest's text (tomllib gives none).

    Knows `[table]` and `[[array]]` headers and `key = ` lines (dotted keys too); a key that
    is not found gets the line of its nearest enclosing table, or no line at all.
    """

    _HEADER = re.compile(r"\s*(\[\[?)\s*([A-Za-z0-9_.\-\s\"']+?)\s*\]\]?\s*(#.*)?$")
    _KEY = re.compile(r"\s*([A-Za-z0-9_\-]+(?:\s*\.\s*[A-Za-z0-9_\-]+)*)\s*=")

    def __init__(self, text: str):
        self.lines: dict[str, int] = {}
        counts: dict[str, int] = {}
        table = ""
        array, entries, depth = "", 0, 0  # an array value that spans lines: `runs = [`
        for number, line in enumerate(text.splitlines(), start=1):
            if depth > 0:  # inside a multi-line array: each `{` starts an entry
                entries = self._entries(array, entries, line, number)
                depth += line.count("[") - line.count("]")
                continue
            header = self._HEADER.match(line)
            if header:
                name = ".".join(p.strip().strip("\"'") for p in header[2].split("."))
                if header[1] == "[[":
                    index = counts.get(name, 0)
                    counts[name] = index + 1
                    name = f"{name}[{index}]"
                table = name
                self.lines.setdefault(table, number)
                continue
            key = self._KEY.match(line)
            if key:
                dotted = ".".join(p.strip() for p in key[1].split("."))
                path = f"{table}.{dotted}" if table else dotted
                self.lines.setdefault(path, number)
                value = line[key.end() :]
                if value.lstrip().startswith("["):
                    array = path
                    entries = self._entries(array, 0, value, number)
                    depth = value.count("[") - value.count("]")

    def _entries(self, array: str, first: int, text: str, number: int) -> int:
        for index in range(first, first + text.count("{")):
            self.lines.setdefault(f"{array}[{index}]", number)
        return first + text.count("{")

    def of(self, path: str) -> int | None:
        while path:
            if path in self.lines:
                return self.lines[path]
            cut = max(path.rfind("."), path.rfind("["))
            path = path[:cut] if cut > 0 else ""
        return None


class ManifestReader:
    def __init__(self, folder: Path, text: str, display: str):
        self.folder = folder
        self.display = display
        self.lines = _Lines(text)
        self.problems: list[Problem] = []

    def problem(self, where: str, reason: str) -> None:
        self.problems.append(Problem(self.display, self.lines.of(where) or 1, reason))

    # -- shapes -----------------------------------------------------------------------------

    def unknown_keys(self, table: dict, known: Iterable[str], where: str) -> None:
        known = tuple(known)
        for key in table:
            if key in known:
                continue
            close = difflib.get_close_matches(key, known, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else f" (known: {', '.join(known)})"
            self.problem(f"{where}.{key}" if where else key, f"unknown key {key!r}{hint}")

    def table(self, parent: dict, key: str, where: str, *, required: bool) -> dict | None:
        value = parent.get(key)
        name = f"{where}.{key}" if where else key
        if value is None:
            if required:
                self.problem(where, f"[{name}] is missing")
            return None
        if not isinstance(value, dict):
            self.problem(name, f"{name} must be a table")
            return None
        return value

    def string(self, table: dict, key: str, where: str, *, required: bool) -> str | None:
        name = f"{where}.{key}" if where else key
        value = table.get(key)
        if value is None:
            if required:
                self.problem(where, f"{name} is missing")
            return None
        if not isinstance(value, str) or not value.strip():
            self.problem(name, f"{name} must be a non-empty string")
            return None
        why = text_problem(value, what=name)
        if why is not None:  # the portal refuses it too: it would reach others' screens
            self.problem(name, why)
            return None
        return value.strip()

    def strings(self, table: dict, key: str, what: str) -> list[str]:
        value = table.get(key)
        if value is None:
            self.problem("", f"{key} is missing: {what}")
            return []
        if (
            not isinstance(value, list)
            or not value
            or not all(isinstance(v, str) and v.strip() for v in value)
        ):
            self.problem(key, f"{key} must be a non-empty list of non-empty strings: {what}")
            return []
        refused = False
        for number, text in enumerate(value, start=1):
            why = text_problem(text, what=f"{key} {number}")
            if why is not None:
                self.problem(key, why)
                refused = True
        if refused:
            return []
        values = [v.strip() for v in value]
        repeated = sorted({v for v in values if values.count(v) > 1})
        if repeated:
            self.problem(key, f"{key} names {', '.join(repeated)} more than once")
        return values

    def boolean(self, table: dict, key: str) -> bool | None:
        value = table.get(key)
        if value is not None and not isinstance(value, bool):
            self.problem(key, f"{key} must be true or false")
            return None
        return value

    def number(self, table: dict, key: str, where: str) -> float | None:
        name = f"{where}.{key}"
        value = table.get(key)
        if value is None:
            return None
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(value)
        ):
            self.problem(name, f"{name} must be a finite number")
            return None
        return float(value)

    def person(self, contact: dict, key: str, *, required: bool) -> Person | None:
        where = f"contact.{key}"
        value = self.table(contact, key, "contact", required=False)
        if value is None:
            if required:
                self.problem(
                    "contact",
                    f"{where} is missing: item 3 needs the corresponding author's name and email",
                )
            return None
        self.unknown_keys(value, _PERSON_KEYS, where)
        name = self.string(value, "name", where, required=True)
        email = self.string(value, "email", where, required=True)
        if email is not None and not _EMAIL.match(email):
            self.problem(f"{where}.email", f"{where}.email: {email!r} is not an email address")
            email = None
        if name is None or email is None:
            return None
        return Person(name, email)

    def path(self, value: object, where: str) -> str | None:
        """A path relative to the folder, checked: inside it, an existing regular file."""
        if not isinstance(value, str) or not value.strip():
            self.problem(where, f"{where} must be a file name (a non-empty string)")
            return None
        if "\x00" in value:
            self.problem(where, f"{where} = {quoted(value)}: a file name cannot hold a NUL")
            return None
        if "\\" in value:
            self.problem(where, f"{where} = {quoted(value)}: write paths with / (not \\)")
            return None
        pure = PurePosixPath(value)
        if pure.is_absolute() or re.match(r"[A-Za-z]:", value):
            self.problem(
                where,
                f"{where} = {quoted(value)}: an absolute path; give it relative to the folder",
            )
            return None
        if ".." in pure.parts:
            self.problem(where, f"{where} = {quoted(value)}: .. leads out of the folder")
            return None
        path = self.folder / pure
        try:
            inside = path.resolve().is_relative_to(self.folder.resolve())
            exists, regular = path.exists(), path.is_file()
        except (OSError, RuntimeError) as error:  # a symbolic link loop, a name too long
            reason = getattr(error, "strerror", None) or str(error)
            self.problem(where, f"{where} = {quoted(value)}: cannot use it ({reason})")
            return None
        if not inside:
            self.problem(
                where, f"{where} = {quoted(value)}: a symbolic link that leads out of the folder"
            )
            return None
        if not exists:
            self.problem(
                where, f"{where} = {quoted(value)}: no such file in {shown_path(self.folder)}"
            )
            return None
        if not regular:
            self.problem(where, f"{where} = {quoted(value)}: not a regular file")
            return None
        return pure.as_posix()
