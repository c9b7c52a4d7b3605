"""Every rule of manifest.toml, without a server: `read_manifest` on folders in tmp_path."""

from __future__ import annotations

import os

import pytest

from rawseeds_client.manifest import REQUIRED_ITEMS, Manifest, read_manifest
from tests.client.conftest import readme_manifest

BASE = readme_manifest()


def edit(old: str, new: str, text: str = BASE) -> str:
    assert old in text, old
    return text.replace(old, new, 1)


def line_of(text: str, fragment: str) -> int:
    """1-based number of the first line of `text` containing `fragment`."""
    for number, line in enumerate(text.splitlines(), start=1):
        if fragment in line:
            return number
    raise AssertionError(fragment)


def problems(root) -> list[str]:
    _, found = read_manifest(root)
    return [str(p) for p in found]


def only(root) -> str:
    found = problems(root)
    assert len(found) == 1, found
    return found[0]


def test_the_readme_example_is_valid_and_says_what_the_api_needs(folder):
    root = folder()
    manifest, found = read_manifest(root)
    assert found == []
    assert isinstance(manifest, Manifest)
    assert manifest.details() == {
        "title": "GraphSLAM on Bicocca 25b",
        "authors": ["First Author", "Second Author"],
        "corresponding": {"name": "First Author", "email": "first@example.org"},
        "faculty": {"name": "A Professor", "email": "prof@example.org"},
        "bp": "laser",
        "dataset": "Bicocca_2009-02-25b",
        "sensors": ["laser", "odometry", "imu"],
        "scale_known": True,
        # Left out of the manifest: true because their documents are given.
        "features_derived": True,
        "trajectory_interpolated": True,
        "rt": {"source": "fit-trajectory", "x": None, "y": None, "theta": None},
        "mapping_gt_version": 1,
        "draft": False,
    }
    assert manifest.uploads() == [
        ("algorithm", "algorithm.md"),
        ("source_code", "code.tar.gz"),
        ("full_output", "output.tar.gz"),
        ("output_format", "output-format.md"),
        ("features", "features.txt"),
        ("associations", "associations.txt"),
        ("feature_procedure", "features.md"),
        ("trajectory", "trajectory.csv"),
        ("interpolation", "interpolation.md"),
        ("rt_explanation", "rt.md"),
        ("rec", "rec.csv"),
        ("sle_algorithm", "localization.md"),
        ("sle_run_0", "sle/26a-1.csv"),
    ]
    assert manifest.sle_runs_field() == [{"dataset": "Bicocca_2009-02-26a", "kidnap": 1235640000.5}]


def test_a_folder_without_manifest(folder, tmp_path):
    root = folder()
    (root / "manifest.toml").unlink()
    manifest, found = read_manifest(root)
    assert manifest is None
    assert [str(p) for p in found] == [
        f"{root}/manifest.toml: no manifest.toml: every submission folder needs one"
    ]
    assert [str(p) for p in read_manifest(tmp_path / "nowhere")[1]] == [
        f"{tmp_path / 'nowhere'}: not a folder"
    ]


def test_toml_syntax_errors_name_their_line(folder):
    text = edit('bp = "laser"', "bp = laser")
    manifest, found = read_manifest(folder(text))
    assert manifest is None
    (problem,) = found
    assert problem.line == line_of(text, "bp = laser")
    assert problem.reason.startswith("not valid TOML: Invalid value")


def test_a_manifest_that_is_not_utf8(folder):
    root = folder()
    (root / "manifest.toml").write_bytes(b'title = "caf\xe9"\n')
    assert only(root).endswith("manifest.toml: not UTF-8 text (invalid continuation byte)")


@pytest.mark.parametrize(
    ("old", "new", "key", "expected"),
    [
        (
            "scale_known = true",
            "scale_known = true\nscale_know = 1",
            "scale_know =",
            "unknown key 'scale_know' (did you mean 'scale_known'?)",
        ),
        (
            'rec = "rec.csv"',
            'rec = "rec.csv"\nvideo = "v.mp4"',
            "video =",
            "unknown key 'video' (known: algorithm, source_code, full_output, output_format, "
            "features, associations, feature_procedure, trajectory, interpolation, "
            "rt_explanation, rec)",
        ),
        (
            'source = "fit-trajectory"',
            'source = "fit-trajectory"\nscale = 1.0',
            "scale = 1.0",
            "unknown key 'scale' (known: source, x, y, theta)",
        ),
        (
            'email = "prof@example.org" }',
            'email = "prof@example.org", phone = "1" }',
            "faculty =",
            "unknown key 'phone' (known: name, email)",
        ),
        ("[contact]", '[contact]\nsecretary = "x"', "secretary", "unknown key 'secretary'"),
        (
            'algorithm = "localization.md"',
            'algorithm = "localization.md"\nexpected = 10',
            "expected = 10",
            "unknown key 'expected'",
        ),
        (
            'trajectory = "sle/26a-1.csv" }',
            'trajectory = "sle/26a-1.csv", kidnapped = 1 }',
            "runs = [",
            "unknown key 'kidnapped' (did you mean 'kidnap'?)",
        ),
    ],
)
def test_unknown_keys_are_refused_with_their_line(folder, old, new, key, expected):
    text = edit(old, new)
    root = folder(text)
    problem = only(root)
    assert problem.startswith(f"{root}/manifest.toml:{line_of(text, key)}: ")
    assert expected in problem


def without_first(prefix: str, text: str = BASE) -> str:
    """`text` without its first line that starts with `prefix`."""
    lines = text.splitlines()
    (first,) = [n for n, line in enumerate(lines) if line.startswith(prefix)][:1]
    return "\n".join(lines[:first] + lines[first + 1 :]) + "\n"


@pytest.mark.parametrize("item", REQUIRED_ITEMS)
def test_every_required_item(folder, item):
    text = without_first(f"{item} =")
    number = {"rec": "the REC file"}.get(item) or {
        "algorithm": "item 5",
        "full_output": "item 7",
        "output_format": "item 8",
        "trajectory": "item 13",
        "rt_explanation": "item 15",
    }[item]
    root = folder(text)
    assert only(root) == (
        f"{root}/manifest.toml:{line_of(text, '[files]')}: files.{item} ({number}) is required"
    )


@pytest.mark.parametrize(
    ("key", "reason"),
    [
        ("title", "title is missing"),
        ("authors", "authors is missing: item 2, the authors in order"),
        ("bp", "bp is missing"),
        ("dataset", "dataset is missing"),
        ("sensors", "sensors is missing: the sensor streams the BS used"),
    ],
)
def test_every_required_fact(folder, key, reason):
    root = folder(without_first(f"{key} ="))
    assert only(root) == f"{root}/manifest.toml:1: {reason}"


@pytest.mark.parametrize(
    ("old", "new", "reason"),
    [
        ('title = "GraphSLAM on Bicocca 25b"', 'title = "  "', "title must be a non-empty string"),
        (
            'title = "GraphSLAM on Bicocca 25b"',
            f'title = "{"x" * 201}"',
            "title (item 1) is longer than 200 characters",
        ),
        (
            'authors = ["First Author", "Second Author"]',
            "authors = []",
            "authors must be a non-empty list of non-empty strings",
        ),
        (
            'authors = ["First Author", "Second Author"]',
            'authors = "First Author"',
            "authors must be a non-empty list of non-empty strings",
        ),
        (
            'bp = "laser"',
            'bp = "lidar"',
            "bp 'lidar' is not a Benchmark Problem (laser, "
            "monocular, stereo, trinocular, omnidirectional, sonar, multisensor, mapping, "
            "localization, multirobot-slam, multirobot-mapping)",
        ),
        (
            'sensors = ["laser", "odometry", "imu"]',
            'sensors = ["laser", "laser"]',
            "sensors names laser more than once",
        ),
        ("scale_known = true", 'scale_known = "yes"', "scale_known must be true or false"),
        (
            "mapping_gt_version = 1",
            "mapping_gt_version = 0",
            "mapping_gt_version (item 9) must be a version number",
        ),
        (
            "mapping_gt_version = 1",
            'mapping_gt_version = "1"',
            "mapping_gt_version (item 9) must be a version number",
        ),
        (
            "mapping_gt_version = 1",
            "mapping_gt_version = true",
            "mapping_gt_version (item 9) must be a version number",
        ),
    ],
)
def test_facts_of_the_wrong_kind(folder, old, new, reason):
    text = edit(old, new)
    problem = only(folder(text))
    assert f"manifest.toml:{line_of(text, new.splitlines()[0][:12])}: {reason}" in problem


def test_contact_rules(folder):
    text = edit("[contact]\n", "")
    text = "\n".join(line for line in text.splitlines() if "example.org" not in line)
    assert only(folder(text)).endswith("manifest.toml:1: [contact] is missing")

    text = edit('corresponding = { name = "First Author", email = "first@example.org" }', "")
    assert only(folder(text)).endswith(
        f"manifest.toml:{line_of(text, '[contact]')}: contact.corresponding is missing: "
        "item 3 needs the corresponding author's name and email"
    )
    text = edit('email = "first@example.org"', 'email = "first at example.org"')
    assert only(folder(text)).endswith(
        f"manifest.toml:{line_of(text, 'corresponding =')}: contact.corresponding.email: "
        "'first at example.org' is not an email address"
    )
    # The faculty person is optional, but both name and email when given.
    text = edit('faculty = { name = "A Professor", email = "prof@example.org" }', "")
    assert problems(folder(text)) == []
    text = edit(', email = "prof@example.org" }', " }")
    assert only(folder(text)).endswith(
        f"manifest.toml:{line_of(text, 'faculty =')}: contact.faculty.email is missing"
    )


def test_features_associations_and_mapping_gt_version_go_together(folder):
    without_map = "\n".join(
        line
        for line in BASE.splitlines()
        if not line.startswith(("features", "associations", "feature_procedure"))
    )
    plain = edit(
        "mapping_gt_version = 1            # item 9; omit when there are no features\n",
        "",
        without_map,
    )
    assert problems(folder(plain)) == []
    root = folder(plain)
    manifest, _ = read_manifest(root)
    assert manifest.mapping_gt_version is None and manifest.features_derived is False

    # A version without features.
    assert only(folder(without_map)).endswith(
        f":{line_of(without_map, 'mapping_gt_version')}: mapping_gt_version (item 9) goes with "
        "features and associations: omit it when there are none"
    )
    # Features without associations, and the reverse.
    text = edit('associations = "associations.txt" # 11, with features\n', "")
    assert only(folder(text)).endswith(
        f":{line_of(text, 'features =')}: files.associations (item 11) goes with the features "
        "(item 10)"
    )
    text = edit('features = "features.txt"         # 10, optional\n', "")
    found = problems(folder(text))
    assert any("files.features (item 10) goes with the associations (item 11)" in p for p in found)
    # Features without the version.
    text = edit("mapping_gt_version = 1 ", "")
    assert only(folder(text)).endswith(
        f":{line_of(text, 'features =')}: mapping_gt_version (item 9) is required with the "
        "features: the mappingGT corner list the associations refer to"
    )


def test_feature_procedure_goes_with_derived_features(folder):
    # Left out: derived exactly when item 12 is given.
    text = edit('feature_procedure = "features.md" # 12, with features\n', "")
    manifest, found = read_manifest(folder(text))
    assert found == [] and manifest.features_derived is False
    # Said derived: item 12 is required.
    text = edit("scale_known = true", "scale_known = true\nfeatures_derived = true", text)
    assert only(folder(text)).endswith(
        f":{line_of(text, 'features_derived')}: features_derived = true: "
        "files.feature_procedure (item 12) is required"
    )
    # Said corner-based although item 12 is there: fine, the document is uploaded anyway.
    text = edit("scale_known = true", "scale_known = true\nfeatures_derived = false")
    manifest, found = read_manifest(folder(text))
    assert found == [] and manifest.features_derived is False
    # Item 12 without features.
    text = "\n".join(
        line
        for line in BASE.splitlines()
        if not line.startswith(("features =", "associations", "mapping_gt_version"))
    )
    assert only(folder(text)).endswith(
        f":{line_of(text, 'feature_procedure')}: item 12 says how the features were derived: "
        "give files.features (item 10)"
    )
    text = edit("scale_known = true", "scale_known = true\nfeatures_derived = 1")
    assert only(folder(text)).endswith(
        f":{line_of(text, 'features_derived')}: features_derived must be true or false"
    )


def test_interpolation_goes_with_an_interpolated_trajectory(folder):
    text = edit('interpolation = "interpolation.md"  # 14\n', "")
    manifest, found = read_manifest(folder(text))
    assert found == [] and manifest.trajectory_interpolated is False
    text = edit("scale_known = true", "scale_known = true\ntrajectory_interpolated = true", text)
    assert only(folder(text)).endswith(
        f":{line_of(text, 'trajectory_interpolated')}: trajectory_interpolated = true: "
        "files.interpolation (item 14) is required"
    )
    text = edit("scale_known = true", "scale_known = true\ntrajectory_interpolated = false")
    manifest, found = read_manifest(folder(text))
    assert found == [] and manifest.trajectory_interpolated is False


def test_rt_rules(folder):
    value = 'source = "value"\nx = 1.5\ny = -2\ntheta = 0.25'
    manifest, found = read_manifest(folder(edit('source = "fit-trajectory"', value)))
    assert found == []
    assert manifest.details()["rt"] == {"source": "value", "x": 1.5, "y": -2.0, "theta": 0.25}

    text = edit('source = "fit-trajectory"', 'source = "value"\nx = 1.5\ny = -2')
    assert only(folder(text)).endswith(
        f":{line_of(text, '[rt]')}: an RT given as a value (item 15) needs x, y and theta: "
        "rt.theta missing"
    )
    text = edit('source = "fit-trajectory"', 'source = "value"\nx = 1.5\ny = nan\ntheta = 0')
    assert only(folder(text)).endswith(f":{line_of(text, 'y = nan')}: rt.y must be a finite number")
    text = edit('source = "fit-trajectory"', value)
    text = edit("scale_known = true", "scale_known = false", text)
    assert only(folder(text)).endswith(
        f":{line_of(text, 'source =')}: scale_known = false: the scale is fitted, so the RT must "
        'be too (rt.source = "fit-trajectory" or "fit-corners")'
    )
    text = edit('source = "fit-trajectory"', 'source = "fit-trajectory"\nx = 1.5\ntheta = 0')
    assert only(folder(text)).endswith(
        f':{line_of(text, "x = 1.5")}: rt.x, rt.theta only go with rt.source = "value" '
        "(this RT is fit-trajectory)"
    )
    text = edit('source = "fit-trajectory"', 'source = "guess"')
    assert only(folder(text)).endswith(
        f":{line_of(text, 'guess')}: rt.source 'guess' is not one of value, fit-trajectory, "
        "fit-corners"
    )
    text = edit("[rt]\n", "")
    text = edit(
        'source = "fit-trajectory"         # or "value" (with x, y, theta) or "fit-corners"\n',
        "",
        text,
    )
    assert only(folder(text)).endswith(":1: [rt] is missing")
    # Fitted to the corners: needs the map.
    text = "\n".join(
        line
        for line in edit('source = "fit-trajectory"', 'source = "fit-corners"').splitlines()
        if not line.startswith(("feature", "associations", "mapping_gt_version"))
    )
    assert only(folder(text)).endswith(
        f":{line_of(text, 'fit-corners')}: an RT fitted to the corners needs files.features and "
        "files.associations"
    )


def test_sle_rules(folder):
    # Without [sle] at all: no SLE.
    text = BASE[: BASE.index("[sle]")]
    manifest, found = read_manifest(folder(text))
    assert found == [] and manifest.sle_runs == [] and manifest.sle_algorithm is None

    text = edit('algorithm = "localization.md"\n', "")
    assert only(folder(text)).endswith(
        f":{line_of(text, '[sle]')}: sle.algorithm is missing: SLE runs need the localization "
        "algorithm's document"
    )
    text = BASE[: BASE.index("runs =")]
    assert only(folder(text)).endswith(
        f":{line_of(text, '[sle]')}: sle.runs is missing: give at least one localization run"
    )
    text = BASE[: BASE.index("runs =")] + "runs = []\n"
    assert only(folder(text)).endswith(
        f":{line_of(text, 'runs =')}: sle.runs must be a non-empty list of "
        "{ dataset, kidnap, trajectory }"
    )
    text = edit('dataset = "Bicocca_2009-02-26a"', 'dataset = "Bicocca_2009-02-25b"')
    assert only(folder(text)).endswith(
        f":{line_of(text, 'runs =')}: sle.runs[0]: localization runs come from the location's "
        "other datasets, not from Bicocca_2009-02-25b, the dataset the map was built on (D4.1)"
    )
    text = edit("kidnap = 1235640000.5, ", "")
    assert only(folder(text)).endswith(
        f":{line_of(text, 'runs =')}: sle.runs[0].kidnap is missing: the kidnap timestamp the "
        "run starts from"
    )
    text = edit("kidnap = 1235640000.5", 'kidnap = "noon"')
    assert only(folder(text)).endswith(": sle.runs[0].kidnap must be a finite number")


def test_sle_runs_in_array_of_tables_and_multiline_arrays_get_their_own_lines(folder):
    head = BASE[: BASE.index("runs =")]
    run = '{ dataset = "Bicocca_2009-02-26a", kidnap = 1235640000.5, trajectory = "sle/26a-1.csv" }'
    text = head + f"runs = [\n  {run},\n  {run},\n]\n"
    assert only(folder(text)).endswith(
        f":{line_of(text, 'runs =') + 2}: sle.runs[1] repeats sle.runs[0]: "
        "Bicocca_2009-02-26a at 1235640000.500000"
    )
    text = head + (
        '[[sle.runs]]\ndataset = "Bicocca_2009-02-26a"\nkidnap = 1235640000.5\n'
        'trajectory = "sle/26a-1.csv"\n'
        '[[sle.runs]]\ndataset = "Bicocca_2009-02-26a"\nkidnap = 1235640001.5\n'
        'trajectory = "sle/missing.csv"\n'
    )
    root = folder(text)
    assert only(root).endswith(
        f":{len(text.splitlines())}: sle.runs[1].trajectory = 'sle/missing.csv': no such file "
        f"in {root}"
    )


@pytest.mark.parametrize(
    ("path", "reason"),
    [
        (
            "/etc/passwd",
            "files.rt_explanation = '/etc/passwd': an absolute path; give it "
            "relative to the folder",
        ),
        ("../rt.md", "files.rt_explanation = '../rt.md': .. leads out of the folder"),
        ("docs/../../rt.md", ".. leads out of the folder"),
        ("docs\\\\rt.md", "write paths with / (not \\)"),
        ("C:/rt.md", "an absolute path"),
        ("nothing.md", "files.rt_explanation = 'nothing.md': no such file in"),
        ("sle", "files.rt_explanation = 'sle': not a regular file"),
        ("", "files.rt_explanation must be a file name (a non-empty string)"),
    ],
)
def test_paths_stay_inside_the_folder(folder, path, reason):
    text = edit('rt_explanation = "rt.md"', f'rt_explanation = "{path}"')
    root = folder(text)
    (root.parent / "rt.md").write_bytes(b"outside\n")
    problem = only(root)
    assert problem.startswith(f"{root}/manifest.toml:{line_of(text, 'rt_explanation')}: ")
    assert reason in problem


def test_symbolic_links_may_not_lead_out_of_the_folder(folder, tmp_path):
    outside = tmp_path / "secret.md"
    outside.write_bytes(b"not part of the BS\n")
    text = edit('rt_explanation = "rt.md"', 'rt_explanation = "link.md"')
    root = folder(text)
    os.symlink(outside, root / "link.md")
    assert only(root).endswith(
        "files.rt_explanation = 'link.md': a symbolic link that leads out of the folder"
    )
    # A link inside the folder to a file inside it is a file of the folder.
    (root / "link.md").unlink()
    os.symlink(root / "rt.md", root / "link.md")
    assert problems(root) == []
    # A folder linked from outside counts as outside too.
    (root / "link.md").unlink()
    (tmp_path / "docs").mkdir()
    (tmp_path / "docs" / "rt.md").write_bytes(b"outside\n")
    os.symlink(tmp_path / "docs", root / "docs")
    text = edit('rt_explanation = "rt.md"', 'rt_explanation = "docs/rt.md"')
    (root / "manifest.toml").write_text(text)
    assert only(root).endswith("a symbolic link that leads out of the folder")


def test_every_problem_is_reported_at_once(folder):
    text = BASE
    text = edit('bp = "laser"', 'bp = "lidar"', text)
    text = edit("scale_known = true", "scale_known = true\ncolour = 1", text)
    text = edit('email = "first@example.org"', 'email = "nobody"', text)
    text = edit('source = "fit-trajectory"', 'source = "value"', text)
    text = edit('algorithm = "algorithm.md"        # 5\n', "", text)
    text = edit('trajectory = "trajectory.csv"', 'trajectory = "../trajectory.csv"', text)
    text = edit("kidnap = 1235640000.5", "kidnap = inf", text)
    found = problems(folder(text))
    assert len(found) == 7, found
    reasons = "\n".join(found)
    for expected in (
        "bp 'lidar' is not a Benchmark Problem",
        "unknown key 'colour'",
        "'nobody' is not an email address",
        "an RT given as a value (item 15) needs x, y and theta",
        "files.algorithm (item 5) is required",
        ".. leads out of the folder",
        "sle.runs[0].kidnap must be a finite number",
    ):
        assert expected in reasons
    manifest, _ = read_manifest(folder(text))
    # What could be read is still there, for validate to check the files it names.
    assert "rec" in manifest.files and "trajectory" not in manifest.files


def test_toml_cut_short_names_its_last_line(folder):
    text = BASE[: BASE.index("[sle]")] + 'runs = [ { dataset = "x"'
    manifest, found = read_manifest(folder(text))
    assert manifest is None
    (problem,) = found
    assert problem.line == len(text.splitlines())
    assert problem.reason.startswith("not valid TOML: ")


@pytest.mark.parametrize(
    ("old", "new", "reason"),
    [
        (
            'title = "GraphSLAM on Bicocca 25b"',
            'title = "GraphSLAM\\u001b]0;owned\\u0007"',
            "title: holds the control character U+001B (ESC) at character 10",
        ),
        (
            '"Second Author"',
            '"Second \\u202eAuthor"',
            "authors 2: holds the control character U+202E (RIGHT-TO-LEFT OVERRIDE)",
        ),
        (
            'name = "First Author"',
            'name = "First\\rAuthor"',
            "contact.corresponding.name: holds the control character U+000D (carriage return)",
        ),
    ],
)
def test_control_and_bidi_characters_are_refused_as_the_portal_refuses_them(
    folder, old, new, reason
):
    text = edit(old, new)
    problem = only(folder(text))
    assert f"manifest.toml:{line_of(text, new[:12])}: {reason}" in problem


# --- The further BPs (D4.1): what each manifest must name -----------------------------------


def test_a_mapping_manifest_may_leave_out_the_trajectory_and_rec(folder):
    text = edit('bp = "laser"', 'bp = "mapping"')
    for item in ("trajectory", "rec", "interpolation"):
        text = "\n".join(line for line in text.splitlines() if not line.startswith(f"{item} ="))
    root = folder(manifest=text)
    assert problems(root) == []
    manifest, _ = read_manifest(root)
    assert manifest.bp == "mapping" and "trajectory" not in manifest.files


def test_a_laser_manifest_still_needs_its_trajectory(folder):
    text = "\n".join(line for line in BASE.splitlines() if not line.startswith("rec ="))
    assert "files.rec (the REC file) is required" in " ".join(problems(folder(manifest=text)))


def test_a_localization_manifest_names_its_map(folder):
    text = edit('bp = "laser"', 'bp = "localization"')
    assert 'given_map = "mapping-gt"' in only(folder(manifest=text))
    own = edit('bp = "localization"', 'bp = "localization"\ngiven_map = "own"', text)
    root = folder(manifest=own)
    assert problems(root) == []
    manifest, _ = read_manifest(root)
    assert manifest.details()["given_map"] == "own"
    assert "given_map" not in read_manifest(folder())[0].details()  # the laser BS names none


def test_with_the_mappinggt_as_the_map_items_10_to_12_are_not_applicable(folder):
    text = edit('bp = "laser"', 'bp = "localization"\ngiven_map = "mapping-gt"')
    found = problems(folder(manifest=text))
    for item in ("features", "associations", "feature_procedure"):
        assert any(f"files.{item} (item 1" in p and "is not applicable" in p for p in found)
    kept = "\n".join(
        line
        for line in text.splitlines()
        if not line.startswith(("features =", "associations =", "feature_procedure ="))
    )
    assert problems(folder(manifest=kept)) == []
    bare = "\n".join(line for line in kept.splitlines() if "mapping_gt_version" not in line)
    assert "mapping_gt_version (item 9) names the version that was the map" in only(
        folder(manifest=bare)
    )


def test_only_a_self_localization_manifest_names_a_map(folder):
    text = edit('bp = "laser"', 'bp = "laser"\ngiven_map = "own"')
    assert 'bp = "laser" is not solved in a given map: omit given_map' in only(
        folder(manifest=text)
    )
    text = edit('bp = "laser"', 'bp = "localization"\ngiven_map = "drawings"')
    assert "given_map 'drawings' is not one of mapping-gt, own" in only(folder(manifest=text))
