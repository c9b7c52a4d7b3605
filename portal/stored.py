"""Reading a stored file: always through its storage (Django's storage API), never a local
path, so that a worker on another machine reads what the web process stored (object storage
in production). Imports no app: every app reads its files through here.
"""

from __future__ import annotations

from typing import BinaryIO

from django.db.models.fields.files import FieldFile


def stored_open(file: FieldFile) -> BinaryIO:
    """The stored file opened for reading from its start, for a caller that streams it (a
    download, a copy, a trajectory checked a block at a time); the caller closes it."""
    return file.storage.open(file.name, "rb")


def stored_bytes(file: FieldFile) -> bytes:
    """The whole content, for readers that need all of it (the small tables, a GT version)."""
    with stored_open(file) as stored:
        return stored.read()
