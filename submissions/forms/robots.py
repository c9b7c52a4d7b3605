"""The trajectory step of a multi-robot BS: one upload and one item 15 per component, named
by the component (`R1 Bicocca_2009-02-25b`), in place of the single trajectory (item 13)."""

from __future__ import annotations

from django import forms

from catalog.models import DatasetComponent
from submissions.models import RTSource, Submission


class RobotFileField(forms.FileField):
    """One robot's trajectory (never required: the draft keeps what is stored)."""

    def __init__(self, component: DatasetComponent) -> None:
        self.component = component
        super().__init__(
            label=f"13 · Trajectory of {component.name}",
            required=False,
            allow_empty_file=True,
            help_text="timestamp x y theta, on the multi-robot dataset's common timeline "
            "(seconds from the earliest shifted start).",
        )


def robot_field_names(component: DatasetComponent) -> dict[str, str]:
    prefix = f"robot_{component.order}"
    return {
        "file": prefix,
        "rt_source": f"{prefix}_rt_source",
        "x": f"{prefix}_rt_x",
        "y": f"{prefix}_rt_y",
        "theta": f"{prefix}_rt_theta",
    }


def add_robot_fields(form: forms.Form, submission: Submission) -> list[DatasetComponent]:
    """Replace the form's single trajectory with one upload and RT choice per component of the
    BS's multi-robot dataset; the components, in order ([] for a single-robot dataset)."""
    dataset = submission.bp_instance.dataset
    if not dataset.multirobot:
        return []
    components = list(dataset.components.select_related("dataset").order_by("order"))
    stored = {r.component_id: r for r in submission.robot_trajectories.all()}
    form.fields.pop("trajectory", None)
    for component in components:
        names = robot_field_names(component)
        record = stored.get(component.pk)
        form.fields[names["file"]] = RobotFileField(component)
        form.fields[names["rt_source"]] = forms.ChoiceField(
            label=f"15 · RT of {component.name}",
            choices=RTSource.choices,
            initial=record.rt_source if record else RTSource.FIT_TRAJECTORY,
            required=False,
        )
        for key in ("x", "y", "theta"):
            unit = "rad" if key == "theta" else "m"
            form.fields[names[key]] = forms.FloatField(
                label=f"{key} ({unit})",
                required=False,
                initial=getattr(record, f"rt_{key}") if record else None,
            )
    return components


def robot_rt(form: forms.Form, component: DatasetComponent) -> tuple[str, tuple | None]:
    """The RT source and value the form gives for a robot (call after is_valid())."""
    names = robot_field_names(component)
    data = form.cleaned_data
    source = data.get(names["rt_source"]) or RTSource.FIT_TRAJECTORY
    values = tuple(data.get(names[key]) for key in ("x", "y", "theta"))
    return source, values if None not in values else None
