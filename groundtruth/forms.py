from django import forms
from django.conf import settings

from catalog.models import Dataset
from groundtruth.multirobot import (
    MAX_CELL_M,
    MAX_COMPONENTS,
    MAX_RANGE_M,
    MAX_WINDOW_S,
    MIN_CELL_M,
    MIN_COMPONENTS,
)
from scoring.engine.consistency import DEFAULT_CELL_M, DEFAULT_RANGE_M, DEFAULT_WINDOW_S


class AmendForm(forms.Form):
    file = forms.FileField(help_text="Any format the scoring engine reads for this kind.")
    justification = forms.CharField(
        widget=forms.Textarea(attrs={"rows": 4}),
        required=False,
        help_text="Required for every version after the first: what was wrong, how you know.",
    )

    def clean_file(self):
        upload = self.cleaned_data["file"]
        if upload.size > settings.GROUND_TRUTH_MAX_BYTES:
            raise forms.ValidationError(
                f"{upload.name}: {upload.size} bytes is above the limit of "
                f"{settings.GROUND_TRUTH_MAX_BYTES} bytes"
            )
        return upload


class MultiRobotForm(forms.Form):
    """A multi-robot dataset's own fields; its components are `ComponentFormSet`'s rows."""

    # Checked by the service on Save only: Check works before the dataset has a name.
    key = forms.CharField(
        max_length=60,
        required=False,
        help_text="The dataset's key, e.g. Bicocca_multirobot-1 (letters, digits, _ . -); "
        "needed to save.",
    )
    description = forms.CharField(
        required=False, widget=forms.Textarea(attrs={"rows": 2}), help_text="Shown on its page."
    )
    window_s = forms.FloatField(
        label="Window (s)",
        initial=DEFAULT_WINDOW_S,
        min_value=0.001,
        max_value=MAX_WINDOW_S,
        help_text="How long a robot's view of a place lasts (docs/consistency.md).",
    )
    cell_m = forms.FloatField(
        label="Cell (m)",
        initial=DEFAULT_CELL_M,
        min_value=MIN_CELL_M,
        max_value=MAX_CELL_M,
        help_text="The grid the paths and regions are drawn on.",
    )


class ComponentForm(forms.Form):
    dataset = forms.ModelChoiceField(
        queryset=Dataset.objects.filter(multirobot=False).select_related("location"),
        to_field_name="key",
        help_text="A single-robot dataset; all of one location.",
    )
    shift_s = forms.FloatField(
        label="Shift (s)",
        initial=0.0,
        help_text="Where its first pose falls on the common timeline (0: starts with the others).",
    )
    range_m = forms.FloatField(
        label="Range (m)",
        initial=DEFAULT_RANGE_M,
        min_value=0.001,
        max_value=MAX_RANGE_M,
        help_text="How far its sensors would show another robot.",
    )


ComponentFormSet = forms.formset_factory(
    ComponentForm,
    extra=0,
    min_num=MIN_COMPONENTS,
    max_num=MAX_COMPONENTS,
    validate_min=True,
    validate_max=True,
    absolute_max=MAX_COMPONENTS,
)
