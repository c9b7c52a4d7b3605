"""Stored files served as downloads: always attachments, never sniffed, never inline.

Uploaded content is checked, but a browser must still never render it: every stored file the
portal hands out goes through here.
"""

from __future__ import annotations

from django.db.models.fields.files import FieldFile
from django.http import FileResponse

TEXT = "text/plain; charset=utf-8"


def attachment(file: FieldFile, *, filename: str, content_type: str = TEXT) -> FileResponse:
    response = FileResponse(
        file.storage.open(file.name, "rb"),
        as_attachment=True,
        filename=filename,
        content_type=content_type,
    )
    response["X-Content-Type-Options"] = "nosniff"
    return response
