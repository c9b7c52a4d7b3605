"""The bad-input corpus: every entry is one malformed upload the portal must refuse.

An entry names its upload kind (which field of which upload path it goes to), its bytes (a
committed file under this folder, or a generator of `generate.py` for the big and hostile
ones), the name and content type it is uploaded under (spoofed where that is the probe), and
what the refusal must say: a fragment of the reason and, for the line-oriented files, the
line. README.md lists every entry and what it probes; `tests/submissions/test_corpus.py` and
`tests/groundtruth/test_corpus.py` submit each through every channel.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

CORPUS = Path(__file__).resolve().parent

# Upload kinds of a BS (the item, or the SLE run / SLE archive) and of the ground truth.
SUBMISSION_KINDS = (
    "trajectory",
    "features",
    "associations",
    "rec",
    "sle_run",
    "document",
    "archive",
    "sle_archive",
)
GROUND_TRUTH_KINDS = ("corners", "pose", "relations", "kidnaps")


@dataclass(frozen=True)
class Entry:
    id: str
    kind: str
    expect: str  # a fragment of the reason the refusal must give
    path: str | None = None  # committed file, relative to this folder
    generator: str | None = None  # or a function of generate.py
    line: int | None = None  # the line the refusal must name (line-oriented files)
    name: str | None = None  # the file name it is uploaded under (default: the file's)
    content_type: str = "application/octet-stream"
    item: str | None = None  # for documents and archives: which item it is uploaded as

    @property
    def upload_name(self) -> str:
        return self.name if self.name is not None else Path(self.path or self.generator).name

    @property
    def field(self) -> str:
        """The BS item (or sle_run / sle_archive) or GT kind the entry is uploaded as."""
        if self.kind == "document":
            return self.item or "algorithm"
        if self.kind == "archive":
            return self.item or "full_output"
        return self.kind

    @property
    def api(self) -> bool:
        return self.kind != "sle_archive"  # the API takes runs one by one, not as a zip


def _e(id: str, kind: str, expect: str, **fields: object) -> Entry:
    if "path" not in fields and "generator" not in fields:
        raise ValueError(id)
    return Entry(id=id, kind=kind, expect=expect, **fields)


T, F, A, R, S, D, Z = (
    "trajectory",
    "features",
    "associations",
    "rec",
    "sle_run",
    "document",
    "archive",
)
NOT_A_NUMBER = "is not a number"
NOT_FINITE = "is not a finite number"
NO_DATA = "no numeric data line"
HEADER_ONLY = "only a header line, no data"
TRAJECTORY_COLUMNS = (
    "expected 4 columns (timestamp, x, y, theta) or 8 (TUM: timestamp, x, y, z, qx, qy, qz, qw)"
)
TOO_LONG = "the line is longer than 65536 bytes"
BINARY = "UTF-16 or binary content"
DOC_BINARY = "binary or UTF-16 content"
MARKUP = "HTML, SVG or XML is not accepted"
SCRIPTS = "scripts and embedded objects are not accepted"
BOMB = "unpacks to more than 200× its size (a bomb?)"
SPOOFED_NAME = "a.php\x00.csv"
RTL_NAME = "trajectory\u202evsc.php"  # shows as "trajectoryphp.csv"
LONG_NAME = "t" * 296 + ".csv"

ENTRIES: tuple[Entry, ...] = (
    # ---- trajectory (item 13): bad numbers
    _e(
        "t-letters",
        T,
        "field 3 is not a number: 'abc'",
        path="trajectory/letters-in-a-field.csv",
        line=2,
    ),
    _e("t-nan", T, f"field 2 {NOT_FINITE}", path="trajectory/nan.csv", line=2),
    _e("t-inf", T, f"field 2 {NOT_FINITE}", path="trajectory/inf.csv", line=3),
    _e("t-1e999", T, f"field 2 {NOT_FINITE}", path="trajectory/1e999.csv", line=2),
    _e("t-hex", T, "'0x10'", path="trajectory/hex-number.csv", line=2),
    _e("t-underscore", T, "'1_000'", path="trajectory/underscore-number.csv", line=2),
    _e("t-arabic-digits", T, NOT_A_NUMBER, path="trajectory/arabic-digits.csv", line=2),
    _e(
        "t-empty-field",
        T,
        "empty field between two commas",
        path="trajectory/empty-field.csv",
        line=2,
    ),
    # ---- trajectory: wrong columns
    _e("t-semicolons", T, NO_DATA, path="trajectory/semicolons.csv", line=1),
    _e(
        "t-three-columns",
        T,
        f"{TRAJECTORY_COLUMNS}, found 3",
        path="trajectory/three-columns.csv",
        line=1,
    ),
    _e(
        "t-five-columns",
        T,
        f"{TRAJECTORY_COLUMNS}, found 5",
        path="trajectory/five-columns.csv",
        line=1,
    ),
    _e(
        "t-ragged",
        T,
        "expected 4 columns (timestamp, x, y, theta), found 3",
        path="trajectory/ragged-columns.csv",
        line=3,
    ),
    _e(
        "t-tum-not-unit",
        T,
        "quaternion is not unit (norm 0.707107): 8 columns are read as TUM",
        path="trajectory/tum-quaternion-not-unit.txt",
        line=2,
    ),
    # ---- trajectory: order
    _e("t-unsorted", T, "does not increase", path="trajectory/unsorted-timestamps.csv", line=3),
    _e(
        "t-duplicate",
        T,
        "duplicate timestamp 1235640000.100000",
        path="trajectory/duplicate-timestamps.csv",
        line=3,
    ),
    # ---- trajectory: empty, header-only, encodings, line ends
    _e("t-empty", T, "the file is empty", path="trajectory/empty.csv", line=1),
    _e("t-blank-lines", T, "the file is empty", path="trajectory/blank-lines-only.csv", line=1),
    _e("t-header-only", T, HEADER_ONLY, path="trajectory/header-only.csv", line=1),
    _e(
        "t-bom-crlf-header-only", T, HEADER_ONLY, path="trajectory/bom-crlf-header-only.csv", line=1
    ),
    _e("t-comments-only", T, NO_DATA, path="trajectory/comments-only.csv", line=1),
    _e("t-utf16-bom", T, BINARY, path="trajectory/utf16-with-bom.csv", line=1),
    _e("t-utf16-no-bom", T, BINARY, path="trajectory/utf16-without-bom.csv", line=1),
    _e(
        "t-lone-cr",
        T,
        "carriage return inside a line",
        path="trajectory/lone-cr-line-ends.csv",
        line=1,
    ),
    _e(
        "t-crlf-line-3",
        T,
        "field 2 is not a number: 'x'",
        path="trajectory/crlf-bad-number-line-3.csv",
        line=3,
    ),
    _e("t-latin1", T, "not UTF-8 text (byte 0xe9)", path="trajectory/latin1-comment.csv", line=1),
    # ---- trajectory: spoofed content and names
    _e(
        "t-png-as-csv",
        T,
        BINARY,
        path="trajectory/png-named-csv.csv",
        content_type="text/csv",
        line=3,
    ),
    _e(
        "t-html-as-csv",
        T,
        NO_DATA,
        path="trajectory/html-named-csv.csv",
        content_type="text/csv",
        line=1,
    ),
    _e(
        "t-pdf-as-csv",
        T,
        NO_DATA,
        path="trajectory/pdf-as-trajectory.csv",
        content_type="text/csv",
        line=1,
    ),
    _e(
        "t-php-nul-name",
        T,
        NO_DATA,
        path="trajectory/php-payload.csv",
        name=SPOOFED_NAME,
        content_type="text/csv",
        line=1,
    ),
    _e("t-rtl-name", T, NO_DATA, path="trajectory/php-payload.csv", name=RTL_NAME, line=1),
    _e("t-300-char-name", T, NO_DATA, path="trajectory/php-payload.csv", name=LONG_NAME, line=1),
    # ---- trajectory: size
    _e(
        "t-100mb-single-line",
        T,
        TOO_LONG,
        generator="trajectory_100mb_single_line",
        name="trajectory.csv",
        line=1,
    ),
    # ---- features (item 10)
    _e(
        "f-control-character-id",
        F,
        "control character U+0001",
        path="features/control-character-id.txt",
        line=2,
    ),
    _e(
        "f-duplicate-id",
        F,
        "duplicate id 1 (first on line 1)",
        path="features/duplicate-id.txt",
        line=3,
    ),
    _e("f-nan", F, f"field 2 {NOT_FINITE}", path="features/nan-coordinate.txt", line=2),
    _e(
        "f-two-columns",
        F,
        "expected 3 columns (id, x, y), found 2",
        path="features/two-columns.txt",
        line=1,
    ),
    _e(
        "f-duplicate-number-id",
        F,
        "duplicate id 7 (first on line 1)",
        path="features/duplicate-number-id.txt",
        line=3,
    ),
    _e("f-empty", F, "the file is empty", path="features/empty.txt", line=1),
    _e(
        "f-7mb-single-line",
        F,
        TOO_LONG,
        generator="features_7mb_single_line",
        name="features.txt",
        line=1,
    ),
    # ---- associations (item 11)
    _e(
        "a-duplicate-gt-id",
        A,
        "duplicate gt_id 1 (first on line 1)",
        path="associations/duplicate-gt-id.txt",
        line=3,
    ),
    _e(
        "a-duplicate-rec-id",
        A,
        "duplicate rec_id 100",
        path="associations/duplicate-rec-id.txt",
        line=2,
    ),
    _e(
        "a-three-columns",
        A,
        "expected 2 columns (gt_id, rec_id), found 3",
        path="associations/three-columns.txt",
        line=1,
    ),
    _e(
        "a-control-character-id",
        A,
        "control character U+007F",
        path="associations/control-character-id.txt",
        line=2,
    ),
    _e("a-header-only", A, HEADER_ONLY, path="associations/header-only.txt", line=1),
    # ---- REC
    # Refused without the dataset's span, and against one it is outside of (the demo's, 2026).
    _e(
        "r-unix-time",
        R,
        "seconds from the dataset's start",
        path="rec/unix-timestamps.txt",
        line=1,
    ),
    _e(
        "r-decreasing",
        R,
        "running time 0.400000 decreases",
        path="rec/running-time-decreases.txt",
        line=3,
    ),
    _e("r-negative", R, "running time is negative", path="rec/negative-running-time.txt", line=2),
    _e(
        "r-duplicate",
        R,
        "duplicate timestamp 1.000000",
        path="rec/duplicate-timestamps.txt",
        line=3,
    ),
    _e("r-words", R, "field 2 is not a number: 'fast'", path="rec/words.txt", line=1),
    _e(
        "r-700k-rows",
        R,
        "running time 0.500000 decreases",
        generator="rec_700k_rows",
        name="rec.txt",
        line=700_000,
    ),
    # ---- SLE localization runs
    _e(
        "s-three-columns",
        S,
        f"{TRAJECTORY_COLUMNS}, found 3",
        path="sle_run/three-columns.csv",
        line=1,
    ),
    _e("s-unsorted", S, "does not increase", path="sle_run/unsorted-timestamps.csv", line=2),
    _e("s-inf", S, f"field 4 {NOT_FINITE}", path="sle_run/inf.csv", line=1),
    # ---- SLE runs as one zip (the form's archive field)
    _e(
        "sa-zip-slip",
        "sle_archive",
        "climbs out of the archive",
        generator="sle_zip_slip",
        name="runs.zip",
    ),
    _e("sa-tar-gz", "sle_archive", "must be a zip", generator="sle_tar_gz", name="runs.zip"),
    _e(
        "sa-nested",
        "sle_archive",
        "nested archives are not accepted",
        generator="sle_zip_nested",
        name="runs.zip",
    ),
    # ---- documents (items 5, 8, 12, 14, 15 and the SLE algorithm)
    _e(
        "d-html-as-pdf",
        D,
        MARKUP,
        path="documents/html-script-as-pdf.pdf",
        content_type="application/pdf",
    ),
    _e(
        "d-svg-as-pdf",
        D,
        MARKUP,
        path="documents/svg-script-as-pdf.pdf",
        content_type="application/pdf",
        item="output_format",
    ),
    _e(
        "d-xml-entities",
        D,
        MARKUP,
        path="documents/xml-entities.pdf",
        content_type="application/pdf",
        item="rt_explanation",
    ),
    _e(
        "d-pdf-html-polyglot",
        D,
        "markup that a browser would run",
        path="documents/pdf-html-polyglot.pdf",
        content_type="application/pdf",
    ),
    _e(
        "d-pdf-javascript",
        D,
        "active content",
        path="documents/pdf-javascript.pdf",
        content_type="application/pdf",
        item="sle_algorithm",
    ),
    _e(
        "d-pdf-escaped-javascript",
        D,
        "active content (/JavaScript)",
        path="documents/pdf-escaped-javascript.pdf",
    ),
    _e(
        "d-pdf-truncated",
        D,
        "must end with %%EOF",
        path="documents/pdf-truncated.pdf",
        item="interpolation",
    ),
    _e(
        "d-markdown-script",
        D,
        SCRIPTS,
        path="documents/markdown-script.md",
        content_type="text/markdown",
        line=4,
    ),
    _e(
        "d-markdown-onerror",
        D,
        SCRIPTS,
        path="documents/markdown-onerror.md",
        item="feature_procedure",
        line=3,
    ),
    _e(
        "d-markdown-javascript-link",
        D,
        SCRIPTS,
        path="documents/markdown-javascript-link.md",
        line=3,
    ),
    _e(
        "d-markdown-iframe",
        D,
        SCRIPTS,
        path="documents/markdown-iframe.md",
        item="output_format",
        line=3,
    ),
    _e("d-utf16", D, DOC_BINARY, path="documents/utf16-text.txt"),
    _e(
        "d-elf-as-pdf",
        D,
        DOC_BINARY,
        path="documents/elf-as-pdf.pdf",
        content_type="application/pdf",
    ),
    _e(
        "d-elf-rtl-name", D, DOC_BINARY, path="documents/elf-as-pdf.pdf", name="report\u202efdp.exe"
    ),
    _e("d-latin1", D, "not a PDF and not UTF-8 text", path="documents/latin1-text.md", line=3),
    _e("d-empty", D, "the file is empty", path="documents/empty.md"),
    _e(
        "d-blank",
        D,
        "the document is empty",
        path="documents/blank-with-bom.md",
        item="rt_explanation",
    ),
    _e(
        "d-over-size-cap",
        D,
        "above the limit of",
        generator="document_over_the_size_cap",
        name="algorithm.md",
    ),
    # ---- archives (items 6 and 7)
    _e(
        "z-text-as-zip",
        Z,
        "not a zip or tar archive",
        path="archives/text-named-zip.zip",
        content_type="application/zip",
    ),
    _e(
        "z-pdf-as-tar-gz",
        Z,
        "not a zip or tar archive",
        path="archives/pdf-named-tar-gz.tar.gz",
        item="source_code",
    ),
    _e("z-zip-slip", Z, "climbs out of the archive", generator="zip_slip", name="output.zip"),
    _e(
        "z-zip-backslash-slip",
        Z,
        "climbs out of the archive",
        generator="zip_backslash_slip",
        name="output.zip",
    ),
    _e(
        "z-zip-absolute",
        Z,
        "has an absolute path",
        generator="zip_absolute_path",
        name="output.zip",
        item="source_code",
    ),
    _e(
        "z-zip-windows-drive",
        Z,
        "has an absolute path",
        generator="zip_windows_drive",
        name="output.zip",
    ),
    _e("z-zip-symlink", Z, "is a symbolic link", generator="zip_symlink", name="output.zip"),
    _e("z-zip-bomb", Z, "(a bomb?)", generator="zip_bomb", name="output.zip"),
    _e(
        "z-zip-overlapping-claims",
        Z,
        "unpacks to more than",
        generator="zip_overlapping_claims",
        name="output.zip",
    ),
    _e(
        "z-zip-nested",
        Z,
        "nested archives are not accepted",
        generator="zip_nested_by_name",
        name="output.zip",
    ),
    _e(
        "z-zip-nested-disguised",
        Z,
        "nested archives are not accepted",
        generator="zip_nested_disguised",
        name="output.zip",
        item="source_code",
    ),
    _e("z-zip-encrypted", Z, "is encrypted", generator="zip_encrypted", name="output.zip"),
    _e("z-zip-empty", Z, "the archive is empty", generator="zip_empty", name="output.zip"),
    _e(
        "z-zip-truncated",
        Z,
        "not a readable zip archive",
        generator="zip_truncated",
        name="output.zip",
    ),
    _e(
        "z-zip-too-many-members",
        Z,
        "more than 20000 members",
        generator="zip_too_many_members",
        name="output.zip",
    ),
    _e(
        "z-zip64-too-many-members",
        Z,
        "more than 20000 members",
        generator="zip64_too_many_members",
        name="output.zip",
    ),
    _e(
        "z-zip-count-wraps",
        Z,
        "more than 20000 members",
        generator="zip_count_wraps",
        name="output.zip",
        item="source_code",
    ),
    _e(
        "z-zip-directory-too-big",
        Z,
        "its member list takes more than 16777216 bytes",
        generator="zip_central_directory_too_big",
        name="output.zip",
    ),
    _e("z-tar-gz-bomb", Z, BOMB, generator="tar_gz_bomb", name="output.tar.gz"),
    _e(
        "z-tar-bz2-bomb",
        Z,
        BOMB,
        generator="tar_bz2_bomb",
        name="source.tar.bz2",
        item="source_code",
    ),
    _e("z-tar-xz-bomb", Z, BOMB, generator="tar_xz_bomb", name="output.tar.xz"),
    _e("z-tar-slip", Z, "climbs out of the archive", generator="tar_slip", name="output.tar.gz"),
    _e(
        "z-tar-absolute",
        Z,
        "has an absolute path",
        generator="tar_absolute_path",
        name="output.tar.gz",
    ),
    _e(
        "z-tar-symlink",
        Z,
        "is a link",
        generator="tar_symlink",
        name="output.tar.gz",
        item="source_code",
    ),
    _e("z-tar-hardlink", Z, "is a link", generator="tar_hardlink", name="output.tar.gz"),
    _e(
        "z-tar-device",
        Z,
        "is a device or special file",
        generator="tar_device",
        name="output.tar.gz",
    ),
    _e("z-tar-fifo", Z, "is a device or special file", generator="tar_fifo", name="output.tar"),
    _e(
        "z-tar-nested",
        Z,
        "nested archives are not accepted",
        generator="tar_nested_by_name",
        name="output.tar.gz",
    ),
    _e(
        "z-tar-nested-disguised",
        Z,
        "nested archives are not accepted",
        generator="tar_nested_disguised",
        name="output.tar.gz",
    ),
    _e(
        "z-gzip-not-tar",
        Z,
        "not a readable tar archive",
        generator="gzip_of_text",
        name="output.tar.gz",
    ),
    _e(
        "z-tar-truncated",
        Z,
        "not a readable tar archive",
        generator="tar_truncated",
        name="output.tar",
    ),
    # ---- ground truth: mappingGT corners
    _e(
        "c-duplicate-id",
        "corners",
        "duplicate id 2 (first on line 2)",
        path="corners/duplicate-id.txt",
        line=3,
    ),
    _e("c-nan", "corners", f"field 2 {NOT_FINITE}", path="corners/nan.txt", line=2),
    _e(
        "c-control-character-id",
        "corners",
        "control character U+001B",
        path="corners/control-character-id.txt",
        line=2,
    ),
    _e("c-header-only", "corners", HEADER_ONLY, path="corners/header-only.txt", line=1),
    _e(
        "c-300-char-rtl-name",
        "corners",
        "duplicate id 2",
        path="corners/duplicate-id.txt",
        name="\u202e" + "c" * 300 + ".txt",
        line=3,
    ),
    # ---- ground truth: poseGT (GROUNDTRUTH 13 columns, GT-extended, RTK-GPS, TUM)
    _e(
        "p-groundtruth-12-columns",
        "pose",
        "expected 4 columns (timestamp, x, y, theta) or 13 (RAWSEEDS GROUNDTRUTH: ",
        path="pose/groundtruth-12-columns.csv",
        line=1,
    ),
    _e(
        "p-groundtruth-negative-variance",
        "pose",
        "negative variance of y",
        path="pose/groundtruth-negative-variance.csv",
        line=2,
    ),
    _e(
        "p-gt-extended-unsorted",
        "pose",
        "does not increase",
        path="pose/gt-extended-unsorted.csv",
        line=3,
    ),
    _e(
        "p-gt-extended-1e999",
        "pose",
        f"field 2 {NOT_FINITE}",
        path="pose/gt-extended-1e999.csv",
        line=2,
    ),
    _e(
        "p-gps-no-good-fix",
        "pose",
        "no fix with $GPGST latitude and longitude deviations below",
        path="pose/gps-no-good-fix.csv",
        line=1,
    ),
    _e(
        "p-gps-bad-hemisphere",
        "pose",
        "hemisphere 'Q' is not N or S",
        path="pose/gps-bad-hemisphere.csv",
        line=1,
    ),
    _e("p-gps-not-nmea", "pose", NO_DATA, path="pose/gps-not-nmea.csv", line=1),
    _e(
        "p-tum-not-unit",
        "pose",
        "quaternion is not unit (norm 0.707107)",
        path="pose/tum-not-unit.txt",
        line=2,
    ),
    # ---- ground truth: RPE relations
    _e(
        "rel-t1-equals-t2",
        "relations",
        "t1 equals t2",
        path="relations/t1-equals-t2.relations",
        line=2,
    ),
    _e(
        "rel-out-of-plane",
        "relations",
        "z is 0.3: relations are planar",
        path="relations/out-of-plane.relations",
        line=1,
    ),
    _e(
        "rel-seven-columns",
        "relations",
        "expected 8 columns (t1, t2, x, y, z, roll, pitch, yaw), found 7",
        path="relations/seven-columns.relations",
        line=1,
    ),
    # ---- ground truth: SLE kidnap timestamps
    _e(
        "k-duplicate",
        "kidnaps",
        "timestamp 1767605420.200000 does not increase",
        path="kidnaps/duplicate.txt",
        line=3,
    ),
    _e(
        "k-two-columns",
        "kidnaps",
        "expected 1 column (kidnap_timestamp), found 2",
        path="kidnaps/two-columns.txt",
        line=1,
    ),
    _e("k-header-only", "kidnaps", HEADER_ONLY, path="kidnaps/header-only.txt", line=1),
    _e(
        "k-date-text",
        "kidnaps",
        "field 1 is not a number: '2026-01-05T10:00:00'",
        path="kidnaps/date-text.txt",
        line=1,
    ),
)

SUBMISSION_ENTRIES = tuple(e for e in ENTRIES if e.kind in SUBMISSION_KINDS)
GROUND_TRUTH_ENTRIES = tuple(e for e in ENTRIES if e.kind in GROUND_TRUTH_KINDS)


def content_of(entry: Entry, cache: Path) -> bytes:
    """The entry's bytes: the committed file, or the generator's output (cached in `cache`)."""
    if entry.path is not None:
        return (CORPUS / entry.path).read_bytes()
    from tests.corpus.generate import materialize

    return materialize(entry.generator, cache)
