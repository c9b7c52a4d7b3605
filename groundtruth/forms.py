from django import forms
from django.conf import settings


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
