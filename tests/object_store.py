"""An S3-compatible server on loopback for the suite: moto's server (`moto[server]` from
PyPI), a test double of the object-storage service, not of our code. The portal talks to it
through django-storages and boto3 exactly as it would talk to AWS S3 or MinIO.
"""

from __future__ import annotations

import socket
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from uuid import uuid4

import boto3
import pytest

ACCESS_KEY = "rawseeds-test"
SECRET_KEY = "rawseeds-test-secret"
REGION = "us-east-1"


@dataclass
class ObjectStore:
    endpoint: str
    bucket: str = field(default_factory=lambda: f"rawseeds-{uuid4().hex[:12]}")

    def client(self):
        return boto3.client(
            "s3",
            endpoint_url=self.endpoint,
            aws_access_key_id=ACCESS_KEY,
            aws_secret_access_key=SECRET_KEY,
            region_name=REGION,
        )

    def env(self) -> dict[str, str]:
        """The environment a process of the portal needs to use this store (.env.example)."""
        return {
            "STORAGE_BACKEND": "s3",
            "S3_BUCKET": self.bucket,
            "S3_ENDPOINT_URL": self.endpoint,
            "S3_REGION": REGION,
            "S3_ACCESS_KEY_ID": ACCESS_KEY,
            "S3_SECRET_ACCESS_KEY": SECRET_KEY,
        }

    def keys(self) -> list[str]:
        pages = self.client().get_paginator("list_objects_v2").paginate(Bucket=self.bucket)
        return [item["Key"] for page in pages for item in page.get("Contents", [])]


def _free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


@pytest.fixture(scope="session")
def object_store_server(tmp_path_factory) -> Iterator[str]:
    """moto's S3 server, once for the session; its endpoint URL."""
    port = _free_port()
    log = Path(tmp_path_factory.mktemp("moto")) / "moto.log"
    with log.open("wb") as out:
        process = subprocess.Popen(
            [sys.executable, "-m", "moto.server", "-H", "127.0.0.1", "-p", str(port)],
            stdout=out,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
    endpoint = f"http://127.0.0.1:{port}"
    deadline = time.monotonic() + 60
    while True:
        try:
            with socket.create_connection(("127.0.0.1", port), timeout=1):
                break
        except OSError:
            if process.poll() is not None or time.monotonic() > deadline:
                raise AssertionError(f"moto server did not start:\n{log.read_text()}") from None
            time.sleep(0.1)
    yield endpoint
    process.terminate()
    process.wait(timeout=20)


@pytest.fixture
def object_store(object_store_server, settings, monkeypatch) -> ObjectStore:
    """A fresh bucket, and this process's default storage in it, made from the environment
    a deployment would set (STORAGE_BACKEND=s3 and the S3_* variables) by the settings' own
    function (portal/settings/storage.py)."""
    import environ

    from portal.settings.storage import default_storage_of

    store = ObjectStore(endpoint=object_store_server)
    store.client().create_bucket(Bucket=store.bucket)
    for name, value in store.env().items():
        monkeypatch.setenv(name, value)
    storage = default_storage_of(environ.Env(), spool_bytes=settings.FILE_UPLOAD_MAX_MEMORY_SIZE)
    settings.STORAGES = {**settings.STORAGES, "default": storage}
    return store
