"""What a request to the solutions API gives: the details and SLE runs (serializers that
validate them), the uploads, and the Idempotency-Key of a submission."""

from __future__ import annotations

import hashlib
import json
import math
import re
from collections.abc import Mapping, Sequence

from django.conf import settings
from django.core.files.uploadedfile import UploadedFile
from django.template.defaultfilters import pluralize
from rest_framework import exceptions, serializers
from rest_framework.request import Request

from catalog.models import BPInstance
from portal.api.errors import ApiError
from portal.api.parsers import JSONError, JSONTooLarge, json_loads
from scoring.engine.errors import ScoringError
from scoring.engine.uploads import safe_display_name
from submissions.models import (
    GivenMap,
    Item,
    RTSource,
    Submission,
)
from submissions.services import (
    Details,
    RobotUpload,
    RunUpload,
    Upload,
)

TAG = "solutions"
RUN_FIELD = re.compile(r"sle_run_(0|[1-9][0-9]{0,3})")
ROBOT_FIELD = re.compile(r"robot_(0|[1-9][0-9]?)")
TEXT_FIELDS = ("details", "sle_runs", "robots")


# --------------------------------------------------------------------------------------------
# Input


class _Finite(serializers.FloatField):
    def to_internal_value(self, data: object) -> float:
        value = super().to_internal_value(data)
        if not math.isfinite(value):
            raise serializers.ValidationError("a finite number is required")
        return value


class ContactSerializer(serializers.Serializer):
    name = serializers.CharField(allow_blank=True, max_length=150)
    email = serializers.EmailField(allow_blank=True)


class RTSerializer(serializers.Serializer):
    source = serializers.ChoiceField(
        choices=RTSource.values, help_text="Item 15: how RT(1st pose → GT frame) was found."
    )
    x = _Finite(required=False, allow_null=True, default=None, help_text="m (source value)")
    y = _Finite(required=False, allow_null=True, default=None, help_text="m (source value)")
    theta = _Finite(required=False, allow_null=True, default=None, help_text="rad")


class _Strict(serializers.Serializer):
    """Unknown keys are refused (a typo is not silently ignored)."""

    def to_internal_value(self, data: object) -> dict[str, object]:
        if isinstance(data, dict):
            unknown = sorted(set(data) - set(self.fields))
            if unknown:
                raise serializers.ValidationError(
                    {unknown[0]: f"unknown field; known: {', '.join(self.fields)}"}
                )
        return super().to_internal_value(data)


class SolutionDetailsSerializer(_Strict):
    """Items 1–4, 9, 15 and the choices: what the form's Details, Method and Map steps ask.
    The rules (a title, an author, streams that fit the BP, ...) are the services'."""

    title = serializers.CharField(max_length=200, allow_blank=True, help_text="Item 1.")
    authors = serializers.ListField(
        child=serializers.CharField(allow_blank=True, max_length=200), help_text="Item 2."
    )
    corresponding = ContactSerializer(help_text="Item 3: the corresponding author.")
    faculty = ContactSerializer(
        allow_null=True, required=False, default=None, help_text="Item 3: a faculty person."
    )
    bp = serializers.CharField(help_text="Item 4: the BP's key, e.g. laser.")
    dataset = serializers.CharField(help_text="Item 4: the dataset's key.")
    sensors = serializers.ListField(
        child=serializers.CharField(max_length=40), help_text="The sensor streams used (keys)."
    )
    scale_known = serializers.BooleanField(default=True)
    features_derived = serializers.BooleanField(default=False, help_text="Item 12 applies.")
    trajectory_interpolated = serializers.BooleanField(default=False, help_text="Item 14.")
    rt = RTSerializer(required=False, default=None, allow_null=True)
    mapping_gt_version = serializers.IntegerField(
        required=False,
        allow_null=True,
        default=None,
        min_value=1,
        max_value=2**31 - 1,
        help_text="Item 9: the number of the location's mappingGT version.",
    )
    given_map = serializers.ChoiceField(
        choices=[("", "not solved in a given map"), *GivenMap.choices],
        required=False,
        default="",
        help_text=(
            "Self-localization only (required there): the map the robot localized in. "
            "mapping-gt: the mappingGT drawings, whose version is mapping_gt_version (item 9); "
            "items 10 and 11 are then not applicable and ME is not computed. own: a map the BS "
            "supplies, as item 10 (with item 11, ME is computed). Blank for every other BP."
        ),
    )

    def validate(self, data: dict[str, object]) -> dict[str, object]:
        instance = (
            BPInstance.objects.select_related("bp", "dataset__location")
            .filter(bp__key=data["bp"], dataset__key=data["dataset"])
            .first()
        )
        if instance is None:
            raise serializers.ValidationError(
                {"bp": f"no BP instance {data['bp']} on {data['dataset']}"}
            )
        data["instance"] = instance
        return data


class NewSolutionDetailsSerializer(SolutionDetailsSerializer):
    draft = serializers.BooleanField(
        default=False, help_text="true: a private draft; false: submit now, all or nothing."
    )


class RunSpecSerializer(_Strict):
    dataset = serializers.CharField(help_text="Another dataset of the BS's location.")
    kidnap = _Finite(help_text="The kidnap timestamp the run starts at (Unix seconds).")


class RobotSpecSerializer(_Strict):
    component = serializers.CharField(
        max_length=200, help_text="The robot: its component's number, R1, R2, ... (or 1, 2, ...)."
    )
    rt = RTSerializer(
        required=False,
        default=None,
        allow_null=True,
        help_text="Item 15 of this robot (default: fitted to its poseGT); "
        '{"source": "value", "x": 0, "y": 0, "theta": 0}: given in the GT frame.',
    )


class RunUploadSerializer(serializers.Serializer):
    file = serializers.FileField(allow_empty_file=True, help_text="The localization trajectory.")
    dataset = serializers.CharField()
    kidnap = _Finite()


class FileUploadSerializer(serializers.Serializer):
    # Empty files go on to the services, which say "file:1: the file is empty" (as the form).
    file = serializers.FileField(allow_empty_file=True)


# For the schema: the multipart fields of a new BS.
NewSolutionSerializer = type(
    "NewSolutionSerializer",
    (serializers.Serializer,),
    {
        "__module__": __name__,
        "__doc__": "A new BS: its details, a file per item, its SLE runs.",
        "details": serializers.CharField(
            help_text="A JSON object: the fields of SolutionDetails, and draft (boolean)."
        ),
        **{
            item.value: serializers.FileField(required=False, help_text=f"Item {item.label}.")
            for item in Item
        },
        "sle_runs": serializers.CharField(
            required=False,
            help_text='JSON: [{"dataset": "...", "kidnap": 1235676452.20854}, ...]; entry i '
            "describes the file field sle_run_i.",
        ),
        "sle_run_0": serializers.FileField(
            required=False, help_text="The first SLE run's file (then sle_run_1, ...)."
        ),
        "robots": serializers.CharField(
            required=False,
            help_text='A multi-robot BS: JSON [{"component": "R1", "rt": {...}}, ...]; entry i '
            "describes the file field robot_i, that robot's trajectory (item 13).",
        ),
        "robot_0": serializers.FileField(
            required=False, help_text="The first robot's trajectory (then robot_1, ...)."
        ),
    },
)


def json_field(request: Request, name: str) -> object:
    """A JSON field of the request: parsed already (a JSON body), or text (multipart; a file
    part is read too, for `-F details=@details.json`, never more than one byte past
    API_JSON_MAX_BYTES: 413 above)."""
    if name in request.FILES:
        limit = settings.API_JSON_MAX_BYTES
        value = request.FILES[name].read(limit + 1).decode("utf-8", errors="replace")
    else:
        value = request.data.get(name)
    if isinstance(value, str):
        try:
            return json_loads(value)
        except JSONTooLarge:
            raise ApiError(
                f"{name}: above the limit of {settings.API_JSON_MAX_BYTES} bytes of JSON",
                field=name,
                code="too_large",
                status_code=413,
            ) from None
        except JSONError as error:
            raise ApiError(f"{name}: not accepted as JSON ({error})", field=name) from None
    return value


def sle_runs_field(request: Request) -> object:
    """The sle_runs field's JSON (read once: a file part cannot be read again)."""
    return json_field(request, "sle_runs") if "sle_runs" in request.data else []


def validated_data_of(serializer: serializers.Serializer) -> dict[str, object]:
    serializer.is_valid(raise_exception=True)
    return serializer.validated_data


def details_of(data: dict[str, object]) -> Details:
    faculty = data.get("faculty") or {}
    rt = data.get("rt") or {"source": RTSource.FIT_TRAJECTORY}
    values = (rt.get("x"), rt.get("y"), rt.get("theta"))
    given = rt["source"] == RTSource.VALUE and None not in values
    return Details(
        bp_instance=data["instance"],
        title=data["title"],
        authors=list(data["authors"]),
        corresponding_name=data["corresponding"]["name"],
        corresponding_email=data["corresponding"]["email"],
        faculty_name=faculty.get("name", ""),
        faculty_email=faculty.get("email", ""),
        sensor_streams=list(data["sensors"]),
        scale_known=data["scale_known"],
        features_derived=data["features_derived"],
        trajectory_interpolated=data["trajectory_interpolated"],
        rt_source=rt["source"],
        rt_value=values if given else None,
        mapping_gt_version=data.get("mapping_gt_version"),
        given_map=data.get("given_map", ""),
    )


def details_json(submission: Submission) -> dict[str, object]:
    """A BS's details in the shape SolutionDetailsSerializer reads (for GET and PATCH)."""
    version = submission.mapping_gt_version
    faculty = None
    if submission.faculty_name or submission.faculty_email:
        faculty = {"name": submission.faculty_name, "email": submission.faculty_email}
    return {
        "title": submission.title,
        "authors": list(submission.authors),
        "corresponding": {
            "name": submission.corresponding_name,
            "email": submission.corresponding_email,
        },
        "faculty": faculty,
        "bp": submission.bp_instance.bp.key,
        "dataset": submission.bp_instance.dataset.key,
        "sensors": sorted(stream.key for stream in submission.sensor_streams.all()),
        "scale_known": submission.scale_known,
        "features_derived": submission.features_derived,
        "trajectory_interpolated": submission.trajectory_interpolated,
        "rt": {
            "source": submission.rt_source,
            "x": submission.rt_x,
            "y": submission.rt_y,
            "theta": submission.rt_theta,
        },
        "mapping_gt_version": version.number if version is not None else None,
        "given_map": submission.given_map,
    }


def upload_received(upload: UploadedFile, item: str, field: str) -> Upload:
    """Upload.received, a refusal answered naming the request's field."""
    try:
        return Upload.received(upload, limit_item=item)
    except ScoringError as error:
        raise ApiError.from_scoring_error(error, field=field) from error


def _item_and_run_fields(request: Request) -> list[str]:
    """The file fields of items and SLE runs (robots' are `request_robots`')."""
    return [n for n in request.FILES if n not in TEXT_FIELDS and not ROBOT_FIELD.fullmatch(n)]


def request_uploads(
    request: Request, specs: object
) -> tuple[dict[str, Upload], list[RunUpload], dict[str, str]]:
    """The item files and SLE runs (`specs`: the sle_runs field's JSON) of a new BS, and
    which field each file name came from."""
    for name in request.data:
        if name not in TEXT_FIELDS and name not in request.FILES:
            raise ApiError(
                f"{name}: unknown field; give details, sle_runs, a file per item "
                f"({', '.join(Item.values)}) and sle_run_0, sle_run_1, …",
                field=name,
            )
    run_files: dict[int, object] = {}
    files: dict[str, Upload] = {}
    fields: dict[str, str] = {}
    for name in _item_and_run_fields(request):
        uploads = request.FILES.getlist(name)
        if len(uploads) != 1:
            raise ApiError(f"{name}: give one file, not {len(uploads)}", field=name)
        match = RUN_FIELD.fullmatch(name)
        if match:
            run_files[int(match.group(1))] = uploads[0]
        elif name in Item.values:
            files[name] = upload_received(uploads[0], name, name)
            fields.setdefault(safe_display_name(uploads[0].name), name)
        else:
            raise ApiError(
                f"{name}: unknown item; items are {', '.join(Item.values)}, SLE runs "
                "sle_run_0, sle_run_1, …",
                field=name,
            )
    if not isinstance(specs, list):
        raise ApiError("sle_runs: a JSON list of {dataset, kidnap}", field="sle_runs")
    given = RunSpecSerializer(data=specs, many=True)
    if not given.is_valid():
        raise exceptions.ValidationError({"sle_runs": given.errors})
    _numbered_files_described(
        run_files, len(specs), field="sle_runs", prefix="sle_run", noun="run", what="SLE run"
    )
    runs = []
    for index, spec in enumerate(given.validated_data):
        name = f"sle_run_{index}"
        upload = upload_received(run_files[index], Item.TRAJECTORY, name)
        fields.setdefault(safe_display_name(run_files[index].name), name)
        runs.append(RunUpload(dataset=spec["dataset"], kidnap=spec["kidnap"], upload=upload))
    return files, runs, fields


def _numbered_files_described(
    numbered: dict[int, object], described: int, *, field: str, prefix: str, noun: str, what: str
) -> None:
    """The file parts `prefix`_0 … `prefix`_(n-1) are exactly the n entries `field` describes."""
    if sorted(numbered) == list(range(described)):
        return
    raise ApiError(
        f"{field} describes {described} {noun}{pluralize(described)}: give the files "
        f"{prefix}_0 … {prefix}_{described - 1} (got {len(numbered)})"
        if described
        else f"{len(numbered)} {what} files without {field} to describe them",
        field=field,
    )


def robots_field(request: Request) -> object:
    """The robots field's JSON (read once: a file part cannot be read again)."""
    return json_field(request, "robots") if "robots" in request.data else []


def request_robots(request: Request, specs: object, fields: dict[str, str]) -> list[RobotUpload]:
    """The robots' trajectories of a multi-robot BS (`specs`: the robots field's JSON,
    entry i describing the file field robot_i); `fields` learns which field each file name
    came from."""
    if not isinstance(specs, list):
        raise ApiError("robots: a JSON list of {component, rt}", field="robots")
    given = RobotSpecSerializer(data=specs, many=True)
    if not given.is_valid():
        raise exceptions.ValidationError({"robots": given.errors})
    files = {int(n.split("_")[1]): n for n in request.FILES if ROBOT_FIELD.fullmatch(n)}
    _numbered_files_described(
        files, len(specs), field="robots", prefix="robot", noun="robot", what="robot trajectory"
    )
    robots = []
    for index, spec in enumerate(given.validated_data):
        name = f"robot_{index}"
        uploads = request.FILES.getlist(name)
        if len(uploads) != 1:
            raise ApiError(f"{name}: give one file, not {len(uploads)}", field=name)
        fields.setdefault(safe_display_name(uploads[0].name), name)
        rt = spec.get("rt") or {"source": RTSource.FIT_TRAJECTORY}
        values = (rt.get("x"), rt.get("y"), rt.get("theta"))
        robots.append(
            RobotUpload(
                component=spec["component"],
                upload=upload_received(uploads[0], Item.TRAJECTORY, name),
                rt_source=rt["source"],
                rt_value=values if None not in values else None,
            )
        )
    return robots


def request_specs(request: Request) -> object:
    """What the fingerprint of a request holds beside its details: its SLE runs, and its
    robots when it gives some (a request without robots fingerprints as before)."""
    runs = sle_runs_field(request)
    robots = robots_field(request)
    return {"sle_runs": runs, "robots": robots} if robots else runs


IDEMPOTENCY_HEADER = "Idempotency-Key"
IDEMPOTENCY_KEY_MAX_CHARS = 255
PRINTABLE_ASCII = re.compile(r"[\x20-\x7e]*")


def idempotency_key_of(request: Request) -> str | None:
    """The request's Idempotency-Key (None without one); a malformed one is a 400."""
    key = request.headers.get(IDEMPOTENCY_HEADER)
    if key is None:
        return None
    problem = None
    if not key:
        problem = "empty"
    elif len(key) > IDEMPOTENCY_KEY_MAX_CHARS:
        problem = f"{len(key)} characters, above the limit of {IDEMPOTENCY_KEY_MAX_CHARS}"
    else:
        odd = PRINTABLE_ASCII.match(key).end()
        if odd < len(key):
            problem = f"character {odd + 1} is U+{ord(key[odd]):04X}, not printable ASCII"
    if problem:
        raise ApiError(
            f"{IDEMPOTENCY_HEADER}: {problem}; send printable ASCII of at most "
            f"{IDEMPOTENCY_KEY_MAX_CHARS} characters, e.g. a uuid4, one per submission",
            field=IDEMPOTENCY_HEADER,
        )
    return key


def request_fingerprint(details: object, specs: object, sha256s: Mapping[str, str]) -> str:
    """What makes a creating request the same request: its details and SLE runs (as
    parsed JSON, so spacing and key order do not count) and each file field's sha256."""
    canonical = json.dumps(
        {"details": details, "sle_runs": specs, "files": dict(sha256s)},
        sort_keys=True,
        separators=(",", ":"),
    )
    return hashlib.sha256(canonical.encode()).hexdigest()


def field_sha256s(fields: Mapping[str, Sequence[Upload]]) -> dict[str, str]:
    """Each file field's sha256: of its files' content one after the other (a field is given
    one file, or the request is refused later). A lone file is hashed by Upload.sha256, once:
    the stored file takes that digest instead of reading the file again."""
    sha256s = {}
    for name, uploads in fields.items():
        if len(uploads) == 1:
            sha256s[name] = uploads[0].sha256()
            continue
        digest = hashlib.sha256()
        for upload in uploads:
            stream = upload.open()
            while chunk := stream.read(1024 * 1024):
                digest.update(chunk)
        sha256s[name] = digest.hexdigest()
    return sha256s


def received_fields(request: Request) -> dict[str, list[Upload]]:
    """The request's file fields as received, nothing checked (an Idempotency-Key's replay is
    answered before the uploads are judged)."""
    return {
        name: [Upload(name=upload.name, content=upload) for upload in request.FILES.getlist(name)]
        for name in request.FILES
        if name not in TEXT_FIELDS
    }


def created_fields(
    files: Mapping[str, Upload], runs: list[RunUpload], robots: Sequence[RobotUpload] = ()
) -> dict[str, list[Upload]]:
    """The file fields of a new BS as `request_uploads` and `request_robots` took them."""
    fields = {item: [upload] for item, upload in files.items()}
    fields.update({f"sle_run_{index}": [run.upload] for index, run in enumerate(runs)})
    fields.update({f"robot_{index}": [robot.upload] for index, robot in enumerate(robots)})
    return fields
