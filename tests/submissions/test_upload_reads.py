"""A stored upload is read twice, not three times: the check hashes it as it reads it, and the
copy into storage is the only other read. A zip, whose check reads only its end, is hashed
apart; the digest is the file's either way."""

from __future__ import annotations

import hashlib
import io
import zipfile

import pytest

from submissions.hashing import HashingReader
from submissions.models import Item, Status
from submissions.services import Upload, submission_file_attach
from tests.factories import SubmissionFactory

pytestmark = pytest.mark.django_db
ALGORITHM = b"The algorithm: a laser scan matcher, then a pose graph.\n" * 2000


class CountedStream(io.BytesIO):
    """Counts the bytes read from it, whoever reads."""

    def __init__(self, content: bytes) -> None:
        super().__init__(content)
        self.bytes_read = 0

    def read(self, size: int | None = -1) -> bytes:
        chunk = super().read(size)
        self.bytes_read += len(chunk)
        return chunk


@pytest.fixture(autouse=True)
def media(settings, tmp_path):
    settings.MEDIA_ROOT = tmp_path / "media"


def _attach(item: str, name: str, content: bytes) -> tuple[CountedStream, object]:
    draft = SubmissionFactory(status=Status.DRAFT, submitted_at=None)
    stream = CountedStream(content)
    stored = submission_file_attach(
        submission=draft, user=draft.owner, item=item, upload=Upload(name, stream)
    )
    return stream, stored


def test_a_document_is_read_once_to_check_and_hash_it_and_once_to_store_it():
    stream, stored = _attach(Item.ALGORITHM, "algorithm.txt", ALGORITHM)
    assert stored.sha256 == hashlib.sha256(ALGORITHM).hexdigest()
    assert stream.bytes_read == 2 * len(ALGORITHM)
    with stored.file.open("rb") as kept:
        assert kept.read() == ALGORITHM


def test_a_zip_is_hashed_apart_as_its_check_skips_most_of_it():
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w") as archive:
        archive.writestr("full_output/run.txt", ALGORITHM)
    content = buffer.getvalue()
    stream, stored = _attach(Item.FULL_OUTPUT, "full_output.zip", content)
    assert stored.sha256 == hashlib.sha256(content).hexdigest()
    assert stream.bytes_read > 2 * len(content)  # the check's reads, the hash's, the copy's


def test_the_reader_hashes_what_is_read_in_order_and_again():
    content = bytes(range(256)) * 100
    reader = HashingReader(io.BytesIO(content))
    reader.read(10)
    reader.seek(0)  # a sniff of the start, then the whole file: nothing hashed twice
    while reader.read(999):
        pass
    assert reader.sha256() == hashlib.sha256(content).hexdigest()
    skipping = HashingReader(io.BytesIO(content))
    skipping.seek(100)
    skipping.read()
    assert skipping.sha256() is None
