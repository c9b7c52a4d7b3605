"""The bad-input corpus (tests/corpus/) through the command-line client, `rawseeds-portal`.

Every BS entry is put into a copy of the example folder in place of the item it probes (the
manifest names it). `validate` refuses each one as the portal would: exit 2, one problem,
`FOLDER/name:line: reason` with the name shown as the portal shows it and the very reason the
portal's upload checks give for the same bytes. `submit --no-validate` of one entry per upload
kind reaches a live portal, whose refusal is printed with the same file, line and reason, exit 2,
and nothing stored. The SLE zip entries are left out: the client sends runs one by one.
"""

from __future__ import annotations

import io
import json
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from portal.demo import demo_benchmark_seed
from rawseeds_client.cli import main
from scoring.engine.errors import FormatError
from scoring.engine.uploads import safe_display_name
from submissions.validation import check_item, check_localization_run
from tests.client.conftest import ROOT
from tests.client.test_client_end_to_end import ISOLATION
from tests.corpus import SUBMISSION_ENTRIES, Entry, content_of
from tests.factories import UserFactory
from tests.submissions.test_corpus import snapshot

EXAMPLE = ROOT / "examples" / "demo-submission"
FIRST_RUN = "sle/DemoOffice_2026-01-05b-run01.csv"
ENTRIES = [e for e in SUBMISSION_ENTRIES if e.kind != "sle_archive"]
# A file name no file can have here (NUL; over NAME_MAX): the client can never send one.
NAME_MAX = os.pathconf("/", "PC_NAME_MAX")


def _storable(name: str) -> bool:
    return "\x00" not in name and len(name.encode()) <= NAME_MAX


ON_DISK = [e for e in ENTRIES if _storable(e.upload_name)]
NO_FILE = [e for e in ENTRIES if not _storable(e.upload_name)]
# One entry per upload kind (two for the trajectory: a line past the first, a hostile name),
# and the one only the server can refuse: its size limit.
SUBMITTED = (
    "t-crlf-line-3",
    "t-rtl-name",
    "f-duplicate-id",
    "a-float-id",
    "r-decreasing",
    "s-unsorted",
    "d-markdown-script",
    "z-zip-slip",
    "z-tar-bz2-bomb",
    "d-over-size-cap",
)
ONLY_THE_SERVER_KNOWS = {"d-over-size-cap"}  # its limit is the server's setting
PASSWORD = "correct horse battery staple"


@pytest.fixture(scope="session")
def corpus_cache(tmp_path_factory):
    """Where the generated entries are built, once for the whole session."""
    return tmp_path_factory.mktemp("client-corpus")


@pytest.fixture
def bs_folder(tmp_path):
    """A fresh copy of the example folder; removed at the end (some entries are 100 MB)."""
    root = tmp_path / "bs"
    shutil.copytree(EXAMPLE, root)
    yield root
    shutil.rmtree(root)


def _toml_string(value: str) -> str:
    # JSON's escapes (\", \\, \uXXXX for controls) are TOML's too.
    return json.dumps(value, ensure_ascii=False)


def _set(text: str, section: str, key: str, value: str) -> str:
    """The manifest with `key` of `[section]` set to the string `value` (added if absent)."""
    lines = text.split("\n")
    start = next(i for i, line in enumerate(lines) if line.startswith(f"[{section}]"))
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("[")), len(lines))
    new = f"{key} = {_toml_string(value)}"
    for i in range(start + 1, end):
        if re.match(rf"{key}\s*=", lines[i]):
            lines[i] = new
            break
    else:
        lines.insert(start + 1, new)
    return "\n".join(lines)


def place(entry: Entry, root: Path, content: bytes | None) -> str:
    """Name the entry in root's manifest as the item it probes, and write it there (unless
    `content` is None); returns its path relative to the folder."""
    manifest = root / "manifest.toml"
    text = manifest.read_text()
    if entry.kind == "sle_run":
        relative = f"sle/{entry.upload_name}"
        text = text.replace(_toml_string(FIRST_RUN), _toml_string(relative))
    else:
        relative = entry.upload_name
        section, key = (
            ("sle", "algorithm") if entry.field == "sle_algorithm" else ("files", entry.field)
        )
        text = _set(text, section, key, relative)
    manifest.write_text(text)
    if content is not None:
        (root / relative).write_bytes(content)
    return relative


def shown(root: Path, relative: str) -> str:
    """The file as the client must name it: FOLDER/path, the name as the portal shows it."""
    folder, _, name = relative.rpartition("/")
    return "/".join(p for p in (str(root), folder, safe_display_name(name)) if p)


def portal_refusal(entry: Entry, content: bytes, name: str) -> str:
    """What the portal's upload checks say of the same bytes under the same name."""
    with pytest.raises(FormatError) as refused:
        if entry.kind == "sle_run":
            check_localization_run(content, name)
        else:
            check_item(entry.field, content, name)
    return str(refused.value)


def assert_clean(text: str) -> None:
    assert "Traceback" not in text, text
    assert "\x00" not in text and "\u202e" not in text, text


# --------------------------------------------------------------------------------------------
# validate


@pytest.mark.parametrize("entry", ON_DISK, ids=lambda e: e.id)
def test_validate_refuses_every_corpus_entry_as_the_portal_does(
    bs_folder, corpus_cache, capsys, entry
):
    content = content_of(entry, corpus_cache)
    relative = place(entry, bs_folder, content)
    name = shown(bs_folder, relative)

    code = main(["validate", str(bs_folder)])

    out, err = capsys.readouterr()
    assert_clean(out + err)
    if entry.id in ONLY_THE_SERVER_KNOWS:
        assert code == 0, err  # submit gets the server's refusal (below)
        return
    assert (code, out) == (2, ""), err
    problem, count = err.splitlines()
    assert count == "1 problem"
    assert problem.startswith(f"{name}:{entry.line or 1}: "), problem
    assert entry.expect in problem
    assert problem == portal_refusal(entry, content, name)


@pytest.mark.parametrize("entry", NO_FILE, ids=lambda e: e.id)
def test_a_name_no_file_can_have_is_refused_in_the_manifest_and_shown_safely(
    bs_folder, capsys, entry
):
    place(entry, bs_folder, content=None)
    text = (bs_folder / "manifest.toml").read_text()
    key = "files.trajectory" if entry.kind == "trajectory" else None
    assert key is not None, entry  # the corpus has such names for the trajectory only
    line = 1 + text[: text.index("\ntrajectory = ")].count("\n") + 1

    code = main(["validate", str(bs_folder)])

    out, err = capsys.readouterr()
    assert_clean(out + err)
    assert (code, out) == (2, ""), err
    problem, count = err.splitlines()
    assert count == "1 problem"
    assert problem.startswith(f"{bs_folder}/manifest.toml:{line}: {key} = '"), problem
    assert entry.upload_name not in problem and len(problem) < len(str(bs_folder)) + 250


@pytest.mark.parametrize(
    "entry_id", ["t-rtl-name", "d-elf-rtl-name", "z-tar-symlink", "z-tar-xz-bomb"]
)
def test_validate_as_a_subprocess_without_the_portal(bs_folder, corpus_cache, tmp_path, entry_id):
    """The client as a researcher runs it, where Django cannot even be imported."""
    entry = next(e for e in ENTRIES if e.id == entry_id)
    content = content_of(entry, corpus_cache)
    relative = place(entry, bs_folder, content)
    isolated = tmp_path / "isolated"
    isolated.mkdir()
    (isolated / "sitecustomize.py").write_text(ISOLATION)
    env = {**os.environ, "PYTHONPATH": str(isolated)}
    env.pop("DJANGO_SETTINGS_MODULE", None)

    done = subprocess.run(
        [sys.executable, "-m", "rawseeds_client", "validate", str(bs_folder)],
        cwd=ROOT,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )

    assert_clean(done.stdout + done.stderr)
    expected = portal_refusal(entry, content, shown(bs_folder, relative))
    assert (done.returncode, done.stdout, done.stderr) == (2, "", f"{expected}\n1 problem\n")


# --------------------------------------------------------------------------------------------
# submit, against a live portal


@pytest.mark.slow
@pytest.mark.django_db(transaction=True, serialized_rollback=True)
def test_submit_reaches_the_portal_whose_refusal_names_file_line_and_reason(
    live_server, settings, tmp_path, monkeypatch, capsys, corpus_cache
):
    settings.MEDIA_ROOT = tmp_path / "media"
    demo_benchmark_seed()
    user = UserFactory(username="ada")
    user.set_password(PASSWORD)
    user.save()
    monkeypatch.setenv("RAWSEEDS_PORTAL_CONFIG", str(tmp_path / "config.toml"))
    monkeypatch.setattr(sys, "stdin", io.StringIO(PASSWORD + "\n"))
    login = ["login", "--url", live_server.url, "--username", "ada", "--password-stdin"]
    assert main(login) == 0, capsys.readouterr().err
    capsys.readouterr()

    for entry in (e for e in ENTRIES if e.id in SUBMITTED):
        root = tmp_path / entry.id
        shutil.copytree(EXAMPLE, root)
        content = content_of(entry, corpus_cache)
        name = shown(root, place(entry, root, content))
        assert main(["validate", str(root)]) == (0 if entry.id in ONLY_THE_SERVER_KNOWS else 2)
        local = capsys.readouterr().err.split("\n")[0]
        before = snapshot(settings.MEDIA_ROOT)
        flags = [] if entry.id in ONLY_THE_SERVER_KNOWS else ["--no-validate"]

        code = main(["submit", str(root), "--no-progress", *flags])

        out, err = capsys.readouterr()
        assert_clean(out + err)
        assert (code, out) == (2, ""), (entry.id, err)
        assert err.startswith(f"{name}:{entry.line or 1}: ") and err.endswith("\n"), err
        (refusal,) = err.splitlines()
        assert entry.expect in refusal, (entry.id, refusal)
        if entry.id not in ONLY_THE_SERVER_KNOWS:
            assert refusal == local, entry.id  # what validate said, word for word
        assert snapshot(settings.MEDIA_ROOT) == before, entry.id
        shutil.rmtree(root)


def test_submit_no_validate_still_stops_at_a_bad_manifest(bs_folder, tmp_path, monkeypatch, capsys):
    """Without the manifest there is nothing to send: its problems end the command before
    the login is even read (none is stored here)."""
    monkeypatch.setenv("RAWSEEDS_PORTAL_CONFIG", str(tmp_path / "no-config.toml"))
    manifest = bs_folder / "manifest.toml"
    manifest.write_text(_set(manifest.read_text(), "files", "rec", "missing.txt"))
    (bs_folder / "trajectory.csv").write_bytes(b"not, a, trajectory\n")

    code = main(["submit", str(bs_folder), "--no-validate", "--no-progress"])

    out, err = capsys.readouterr()
    assert (code, out) == (2, "")
    problem, count, advice = err.splitlines()
    assert problem.startswith(f"{bs_folder}/manifest.toml:") and "'missing.txt'" in problem
    assert (count, advice.startswith("not submitted")) == ("1 problem", True)
