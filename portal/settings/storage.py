"""Where uploads and ground-truth files live: the local MEDIA_ROOT (the embedded default, and
one host with a shared volume), or an S3-compatible object store (AWS S3, MinIO, Ceph, ...)
through django-storages, which is what lets workers run on many hosts (docs/scaling.md).

Every file is read and written through Django's storage API (`portal.stored`), never a local
path, so the choice is this one setting: STORAGE_BACKEND=s3 and the S3_* variables.
"""

from __future__ import annotations

from typing import Any

import environ

FILESYSTEM = "django.core.files.storage.FileSystemStorage"
S3 = "storages.backends.s3.S3Storage"
ALIASES = {"filesystem": FILESYSTEM, "s3": S3}


def default_storage_of(env: environ.Env, *, spool_bytes: int) -> dict[str, Any]:
    """The `STORAGES["default"]` entry the environment asks for. With S3 the bucket is
    required (no default: a missing one stops the process with its name); the keys may be
    left out where boto3 finds credentials itself (an instance role, AWS_* variables).
    `spool_bytes`: a file read from the store is kept in memory up to this size, on disk
    above it."""
    backend = env("STORAGE_BACKEND", default="filesystem")
    backend = ALIASES.get(backend, backend)
    if backend != S3:
        return {"BACKEND": backend}
    return {
        "BACKEND": S3,
        "OPTIONS": {
            "bucket_name": env("S3_BUCKET"),
            "endpoint_url": env("S3_ENDPOINT_URL", default=None),
            "region_name": env("S3_REGION", default=None),
            "access_key": env("S3_ACCESS_KEY_ID", default=None),
            "secret_key": env("S3_SECRET_ACCESS_KEY", default=None),
            # A prefix inside the bucket, so that one bucket can hold several portals.
            "location": env("S3_PREFIX", default=""),
            # MinIO and most self-hosted stores serve buckets under the path, not a host name.
            "addressing_style": env("S3_ADDRESSING_STYLE", default="path"),
            # Names are made unique by the portal (content hashes); an existing name is never
            # overwritten, as with the filesystem.
            "file_overwrite": False,
            # Private objects: every download goes through the portal's permission checks.
            "default_acl": None,
            "querystring_auth": True,
            "max_memory_size": spool_bytes,
        },
    }
