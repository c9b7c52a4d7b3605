"""Stored files served as downloads: always attachments, never sniffed, never inline.

Uploaded content is checked, but a browser must still never render it: every stored file the
portal hands out goes through here.
"""

from __future__ import annotations

from django.db.models.fields.files import FieldFile
from django.http import FileResponse

from portal.stored import stored_stream

TEXT = "text/plain; charset=utf-8"
# What a stored file may be served as; anything else (text/html, image/svg+xml, whatever a
# record says) goes out as bytes to save.
SAFE_TYPES = frozenset(
    {
        "text/plain",
        "text/markdown",
        "text/csv",
        "application/pdf",
        "application/zip",
        "application/x-tar",
        "application/gzip",
        "application/json",
    }
)
BYTES = "application/octet-stream"


def safe_content_type(content_type: str) -> str:
    return content_type if content_type.split(";")[0].strip().lower() in SAFE_TYPES else BYTES


def attachment(file: FieldFile, *, filename: str, content_type: str = TEXT) -> FileResponse:
    response = FileResponse(
        stored_stream(file),
        as_attachment=True,
        filename=filename,
        content_type=safe_content_type(content_type),
    )
    if not response.has_header("Content-Length"):  # a stream from the object store
        response["Content-Length"] = str(file.size)
    response["X-Content-Type-Options"] = "nosniff"
    return response
