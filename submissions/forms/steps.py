"""The forms of the BS form's steps that collect details and items: details, method, map,
trajectory (the SLE step's are sle.py's), and the item file field they share."""

from __future__ import annotations

from django import forms
from django.template.defaultfilters import filesizeformat

from catalog.models import BPInstance, Dataset, SensorStream
from groundtruth.models import GroundTruthKind, GroundTruthVersion
from submissions.forms.robots import add_robot_fields
from submissions.models import (
    ARCHIVE_ITEMS,
    DOCUMENT_ITEMS,
    GivenMap,
    Item,
    RTSource,
    Submission,
)
from submissions.requirements import ItemNeed, Need, instance_item_needs
from submissions.scoreability import instance_ground_truth_notes
from submissions.validation import item_limit

_DATA_HELP = {
    Item.FEATURES: "Plain text, one feature a line: id x y (integer ids, each once).",
    Item.ASSOCIATIONS: (
        "Plain text, one pair a line: gt_id rec_id (a mappingGT corner id and one of your "
        "feature ids, each used once)."
    ),
    Item.TRAJECTORY: (
        "Plain text, one pose a line: timestamp x y theta (Unix seconds, metres, radians; "
        "strictly increasing timestamps), or TUM timestamp x y z qx qy qz qw."
    ),
    Item.REC: (
        "Plain text, one line a second: timestamp running_time (seconds from the dataset's "
        "start; increasing timestamps, non-decreasing running time)."
    ),
}


def _item_help(item: str) -> str:
    limit = item_limit(item)
    if item in DOCUMENT_ITEMS:
        text = "A PDF, or plain UTF-8 text / Markdown (no HTML, no scripts)."
    elif item in ARCHIVE_ITEMS:
        text = (
            "A zip or tar archive (.zip, .tar, .tar.gz, .tar.bz2, .tar.xz): no links, no "
            "absolute or ../ paths, no archives inside."
        )
    else:
        text = _DATA_HELP[Item(item)]
    return f"{text} At most {filesizeformat(limit)}."


class ItemFileField(forms.FileField):
    """The upload of one item of the BS (never required: see the module docstring).

    note: what the item is for; the form adds what is accepted (read from the settings when
    the form is made, so that the limits shown are the limits applied).
    """

    def __init__(self, item: str, *, label: str | None = None, note: str = "") -> None:
        self.item = item
        self.note = note
        # Empty files go on to the services, which say "file:1: the file is empty".
        super().__init__(label=label or Item(item).label, required=False, allow_empty_file=True)


class StepForm(forms.Form):
    """A step: its plain fields, and its file fields (ItemFileField or RunFileField)."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)
        self.describe_items()

    def describe_items(self) -> None:
        for form_field in self.fields.values():
            if isinstance(form_field, ItemFileField):
                form_field.help_text = " ".join(
                    part for part in (form_field.note, _item_help(form_field.item)) if part
                )

    def follow_needs(self, needs: dict[str, ItemNeed], items: tuple[str, ...]) -> None:
        """Say on each of `items` what it is for this BP instance (`submissions.requirements`);
        one that is not applicable is taken off the form and kept in `not_applicable`."""
        self.need_rows = [(item, _need_label(item), needs[item]) for item in items]
        self.not_applicable: dict[str, str] = {}
        for item in items:
            need = needs[item]
            if not need.applicable:
                self.fields.pop(item, None)
                self.not_applicable[item] = need.why
        self.describe_items()

    def file_names(self) -> list[str]:
        return [name for name, f in self.fields.items() if isinstance(f, forms.FileField)]

    def plain_names(self) -> list[str]:
        return [name for name in self.fields if name not in self.file_names()]

    def plain_valid(self) -> bool:
        """The non-file fields are valid (call after is_valid())."""
        return not any(name in self.errors for name in [*self.plain_names(), "__all__"])

    def uploads(self) -> dict[str, object]:
        """field name → the uploaded file, for the file fields that got one and are valid."""
        return {
            name: self.cleaned_data[name]
            for name in self.file_names()
            if name not in self.errors and self.cleaned_data.get(name) is not None
        }


def _need_label(item: str) -> str:
    return Item(item).label if item in Item.values else "the map the robot localized in"


def _checkbox(label: str, help_text: str = "") -> forms.BooleanField:
    return forms.BooleanField(label=label, required=False, help_text=help_text)


# --------------------------------------------------------------------------------------------
# details: items 1–4 and the sensor streams


class DetailsForm(StepForm):
    title = forms.CharField(label="1 · Title of the BS", max_length=200)
    authors = forms.CharField(
        label="2 · Authors",
        widget=forms.Textarea(attrs={"rows": 4}),
        help_text="One author a line, in order.",
    )
    corresponding_name = forms.CharField(label="3 · Corresponding author: name", max_length=150)
    corresponding_email = forms.EmailField(label="3 · Corresponding author: email")
    faculty_name = forms.CharField(
        label="3 · Faculty person: name",
        max_length=150,
        required=False,
        help_text=(
            "D4.1 asks for a faculty person when the corresponding author is a temporary one, "
            "so that the authors can be reached years later. Give both name and email, or "
            "neither."
        ),
    )
    faculty_email = forms.EmailField(label="3 · Faculty person: email", required=False)
    bp_instance = forms.TypedChoiceField(label="4 · BP instance", coerce=int, choices=())
    sensor_streams = forms.MultipleChoiceField(
        label="Sensor streams used",
        widget=forms.CheckboxSelectMultiple,
        choices=(),
        help_text=(
            "The streams your algorithm read. They must be streams of the BP instance's dataset "
            "and fit its BP (IMU and odometry are always available)."
        ),
    )

    def __init__(self, *args: object, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)
        instances = BPInstance.objects.select_related("bp", "dataset__location").order_by(
            "bp__order", "bp__key", "dataset__key"
        )
        groups: dict[str, list[tuple[int, str]]] = {}
        self.instances: dict[int, BPInstance] = {}
        # Still selectable (a draft can wait for the ground truth); the review page blocks submit.
        lacking = instance_ground_truth_notes(instances)
        for instance in instances:
            self.instances[instance.pk] = instance
            dataset = instance.dataset
            label = f"{dataset.key} · {dataset.environment}, {dataset.location.name}"
            if instance.pk in lacking:
                label += f" ({lacking[instance.pk]})"
            groups.setdefault(instance.bp.name, []).append((instance.pk, label))
        self.fields["bp_instance"].choices = [("", "— choose a BP instance —"), *groups.items()]
        self.fields["sensor_streams"].choices = [
            (stream.key, f"{stream.name} ({stream.key})") for stream in SensorStream.objects.all()
        ]

    def clean_authors(self) -> list[str]:
        authors = [line.strip() for line in self.cleaned_data["authors"].splitlines()]
        return [author for author in authors if author]

    def clean_bp_instance(self) -> BPInstance:
        return self.instances[self.cleaned_data["bp_instance"]]

    @staticmethod
    def initial_for(submission: Submission) -> dict[str, object]:
        return {
            "title": submission.title,
            "authors": "\n".join(submission.authors),
            "corresponding_name": submission.corresponding_name,
            "corresponding_email": submission.corresponding_email,
            "faculty_name": submission.faculty_name,
            "faculty_email": submission.faculty_email,
            "bp_instance": submission.bp_instance_id,
            "sensor_streams": [s.key for s in submission.sensor_streams.all()],
        }


def dataset_streams() -> list[tuple[Dataset, list[str]]]:
    """Every dataset with the keys of its sensor streams (shown beside the checkboxes)."""
    datasets = Dataset.objects.prefetch_related("sensor_streams").order_by("key")
    return [(d, sorted(s.key for s in d.sensor_streams.all())) for d in datasets]


# --------------------------------------------------------------------------------------------
# method: items 5, 6 (optional), 7, 8, 15; scale; interpolation flag


class MethodForm(StepForm):
    algorithm = ItemFileField(
        Item.ALGORITHM,
        label="5 · Algorithm and its settings",
        note="Detailed enough to replicate the BS, with the settings used.",
    )
    source_code = ItemFileField(
        Item.SOURCE_CODE,
        label="6 · Source code of the algorithm (optional)",
        note="Not mandatory (D4.1), welcome for replication.",
    )
    full_output = ItemFileField(
        Item.FULL_OUTPUT,
        label="7 · Full output of the algorithm",
        note="Everything the algorithm produced on the dataset, as one archive.",
    )
    output_format = ItemFileField(
        Item.OUTPUT_FORMAT,
        label="8 · Format of the full output",
        note="Enough for anybody to read and interpret item 7.",
    )
    scale_known = _checkbox(
        "The algorithm knows the scale (its output is in metres)",
        "Leave unchecked for a BS that cannot observe scale (monocular): its scale is then "
        "fitted, and the RT must come from a fit.",
    )
    trajectory_interpolated = _checkbox(
        "The trajectory was interpolated",
        "Check it if the algorithm could not give poses at the expected rate and you "
        "interpolated them: item 14 (how) is then asked on the Trajectory step.",
    )
    rt_source = forms.ChoiceField(
        label="15 · How RT(1st pose → GT frame) was determined",
        choices=RTSource.choices,
        widget=forms.RadioSelect,
    )
    rt_x = forms.FloatField(label="RT x (m)", required=False)
    rt_y = forms.FloatField(label="RT y (m)", required=False)
    rt_theta = forms.FloatField(label="RT theta (rad)", required=False)
    rt_explanation = ItemFileField(
        Item.RT_EXPLANATION,
        label="15 · How RT was determined",
        note="How the RT value was obtained, or what the fit is over and why.",
    )

    def rt_value(self) -> tuple[float, float, float] | None:
        values = [self.cleaned_data.get(name) for name in ("rt_x", "rt_y", "rt_theta")]
        if self.cleaned_data.get("rt_source") != RTSource.VALUE or None in values:
            return None
        return (values[0], values[1], values[2])

    @staticmethod
    def initial_for(submission: Submission) -> dict[str, object]:
        return {
            "scale_known": submission.scale_known,
            "trajectory_interpolated": submission.trajectory_interpolated,
            "rt_source": submission.rt_source,
            "rt_x": submission.rt_x,
            "rt_y": submission.rt_y,
            "rt_theta": submission.rt_theta,
        }


# --------------------------------------------------------------------------------------------
# map: items 9, 10, 11, and 12 when the features were derived (all optional: ME is recommended)


def mapping_versions(submission: Submission) -> list[GroundTruthVersion]:
    """The mappingGT versions of the BS's location, newest first."""
    return list(
        GroundTruthVersion.objects.filter(
            series__kind=GroundTruthKind.CORNERS,
            series__location=submission.bp_instance.dataset.location_id,
        ).order_by("-number")
    )


def _map_note(submission: Submission, me: ItemNeed, *, given_map: str) -> str:
    """The map step's first line: what the step is for this BP instance."""
    instance = submission.bp_instance
    where = f"{instance.bp.name} on {instance.dataset.key}"
    if instance.bp.in_given_map and not given_map:
        return (
            f"Mandatory for {where}: name the map the robot localized in, the mappingGT "
            "drawings of the location or a map the BS supplies."
        )
    if given_map == GivenMap.MAPPING_GT:
        return (
            "The map the robot localized in is the mappingGT: name its version (item 9); "
            "items 10–12 are not applicable."
        )
    if me.need == Need.MANDATORY:
        return f"Mandatory for {where}: ME (map error) is, so give item 9 with items 10 and 11."
    weight = "a recommended measure" if me.need == Need.RECOMMENDED else "informative here"
    return (
        f"Optional for {where}: this step gives the material of ME (map error), {weight}. "
        "Give item 9 with items 10 and 11, or nothing."
    )


class MapForm(StepForm):
    mapping_gt_version = forms.TypedChoiceField(
        label="9 · mappingGT (corner list) version the associations refer to",
        coerce=int,
        empty_value=None,
        required=False,
        choices=(),
    )
    features = ItemFileField(Item.FEATURES, label="10 · Map estimate: features (id x y)")
    associations = ItemFileField(
        Item.ASSOCIATIONS, label="11 · Associations with the mappingGT (gt_id rec_id)"
    )
    features_derived = _checkbox(
        "The features were derived from a map that is not made of corners",
        "Check it if your map is not corner-based (segments, points, a grid, ...) and you "
        "derived the corners of item 10 from it: item 12 (how) is then asked.",
    )

    def __init__(self, *args: object, submission: Submission, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)
        versions = mapping_versions(submission)
        current = versions[0].number if versions else None
        choices: list[tuple[object, str]] = [("", "— none (no ME) —")]
        for version in versions:
            note = " (current)" if version.number == current else ""
            choices.append(
                (
                    version.number,
                    f"v{version.number}{note} · {version.rows} corners · "
                    f"{version.created_at:%Y-%m-%d}",
                )
            )
        self.fields["mapping_gt_version"].choices = choices
        self._ask_given_map(submission)
        if "features_derived" in self.fields:
            self._ask_procedure(submission)

    def _posted(self, name: str) -> object:
        return self.fields[name].widget.value_from_datadict(
            self.data, self.files, self.add_prefix(name)
        )

    def _ask_given_map(self, submission: Submission) -> None:
        """The map choice of a BP solved in a given map; items 10 and 11 follow the BP and it
        (as chosen in this POST, or as saved)."""
        bp = submission.bp_instance.bp
        given_map = submission.given_map
        if bp.in_given_map:
            self.fields["given_map"] = forms.ChoiceField(
                label="The map the robot localized in",
                choices=GivenMap.choices,
                widget=forms.RadioSelect,
                required=False,
                help_text=(
                    "The mappingGT drawings: name their version (item 9); items 10 and 11 do "
                    "not apply and ME is not computed. Your own map: give it as item 10, and "
                    "item 11 to have ME computed."
                ),
            )
            if self.is_bound:
                given_map = self._posted("given_map") or ""
        if given_map == GivenMap.MAPPING_GT:
            self.fields["mapping_gt_version"].label = "9 · mappingGT version that was the map"
        needs = instance_item_needs(submission.bp_instance, given_map=given_map)
        items = ("given_map",) if bp.in_given_map else ()
        self.follow_needs(needs, (*items, Item.FEATURES, Item.ASSOCIATIONS))
        if Item.FEATURES in self.not_applicable:
            self.fields.pop("features_derived")  # item 12 goes with item 10
        self.note = _map_note(submission, needs[Item.ASSOCIATIONS], given_map=given_map)
        # Item 9 is asked at submit (missing_items) where the map is mandatory or the drawings.
        self.item9_needed = given_map == GivenMap.MAPPING_GT or (
            needs[Item.ASSOCIATIONS].need == Need.MANDATORY
        )

    def _ask_procedure(self, submission: Submission) -> None:
        """Item 12 is asked when the features were derived: as saved, or as checked now."""
        derived = self._posted("features_derived") if self.is_bound else submission.features_derived
        if derived:
            self.fields["feature_procedure"] = ItemFileField(
                Item.FEATURE_PROCEDURE,
                label="12 · How the features were derived from the original map",
                note="Asked because the features were derived: complete enough to replicate.",
            )
            self.describe_items()

    @staticmethod
    def initial_for(submission: Submission) -> dict[str, object]:
        version = submission.mapping_gt_version
        return {
            "mapping_gt_version": version.number if version else "",
            "features_derived": submission.features_derived,
            "given_map": submission.given_map,
        }


# --------------------------------------------------------------------------------------------
# trajectory: item 13, the REC file, and item 14 when the trajectory was interpolated


class TrajectoryForm(StepForm):
    trajectory = ItemFileField(
        Item.TRAJECTORY,
        label="13 · Trajectory",
        note="In the BS's own frame; ATE moves it into the GT frame with the RT of item 15.",
    )
    rec = ItemFileField(
        Item.REC,
        label="REC · Running times",
        note="The algorithm's cumulated running time, one line per dataset second.",
    )

    def __init__(self, *args: object, submission: Submission, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)
        needs = instance_item_needs(submission.bp_instance, given_map=submission.given_map)
        self.follow_needs(needs, (Item.TRAJECTORY, Item.REC))
        # A multi-robot BS: one upload and item 15 per component instead of item 13.
        self.components = add_robot_fields(self, submission)
        if submission.trajectory_interpolated:
            self.fields["interpolation"] = ItemFileField(
                Item.INTERPOLATION,
                label="14 · How the poses were interpolated",
                note="Asked because the trajectory was interpolated: accurate enough to replicate.",
            )
            self.describe_items()
