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


def stored_stream(file: FieldFile) -> BinaryIO:
    """The stored file for a download, read as it is sent. From an object store that is the
    object's body as it arrives (django-storages' own `open` would first copy the whole
    object into a temporary file on the web host); elsewhere `stored_open`. Not seekable:
    for a caller that reads it once, front to back; the caller closes it."""
    storage = file.storage
    if getattr(storage, "bucket_name", None) is None:
        return stored_open(file)
    from storages.utils import clean_name  # only where the S3 backend is configured

    # The object's key as the backend itself makes it (its prefix, `S3_PREFIX`, included).
    key = storage._normalize_name(clean_name(file.name))
    try:
        body = storage.bucket.Object(key).get()["Body"]
    except storage.connection.meta.client.exceptions.NoSuchKey:
        raise FileNotFoundError(f"not in the object store: {file.name}") from None
    return body


def stored_bytes(file: FieldFile) -> bytes:
    """The whole content, for readers that need all of it (the small tables, a GT version)."""
    with stored_open(file) as stored:
        return stored.read()
