"""D4.1's "very simple software helpers", in the browser; nothing is stored.

(a) Corners from a segment map: upload `x1 y1 x2 y2` (or 3D `x1 y1 z1 x2 y2 z2`) walls, get
    the corners where adjacent non-parallel walls meet (`corners_from_segments`), as a table
    and as an `id x y` corner file for items 10 and 11.
(b) RT from associations: choose a location and its mappingGT version, upload features and
    associations, get the RT that fits the features onto the corners (`fit_corners`, with a
    scale when the BS cannot know it), its residual per association, and the mirrored flag.

Engine errors are shown beside the field they concern, as `file:line: reason`.
"""

from __future__ import annotations

import math

import numpy as np
from django import forms
from django.conf import settings
from django.contrib.auth.decorators import login_required
from django.core.files.uploadedfile import UploadedFile
from django.http import HttpRequest, HttpResponse
from django.shortcuts import render
from django.utils.http import content_disposition_header
from django.views.decorators.http import require_http_methods

from catalog.models import Location
from groundtruth.models import GroundTruthKind, GroundTruthVersion
from groundtruth.selectors import version_parse
from portal.ratelimits import rate_limited
from scoring.charts import PLOTLY_BUNDLE_VERSION, map_figure, segments_chart
from scoring.engine import readers
from scoring.engine.align import Fit, ScaleMode, fit_corners
from scoring.engine.data import Associations, Landmarks
from scoring.engine.errors import ScoringError
from scoring.engine.maps import (
    MAX_CORNERS,
    MAX_TOLERANCE_M,
    MIN_ANGLE_FLOOR_DEG,
    CornersResult,
    corners_from_segments,
    corners_text,
)
from scoring.engine.uploads import safe_display_name
from submissions.presenters.values import value_of


class CornersForm(forms.Form):
    segments = forms.FileField(
        label="Segment map",
        help_text="One wall per line: x1 y1 x2 y2, or x1 y1 z1 x2 y2 z2 (projected on the floor).",
    )
    tolerance = forms.FloatField(
        label="Adjacency tolerance (m)",
        initial=0.5,
        min_value=0.0,
        max_value=MAX_TOLERANCE_M,
        help_text="Two walls are adjacent when an end of one is this close to an end of the other"
        f" (at most {MAX_TOLERANCE_M:g} m; a map may make at most {MAX_CORNERS:,} corners).",
    )
    min_angle_deg = forms.FloatField(
        label="Smallest corner angle (degrees)",
        initial=20.0,
        min_value=MIN_ANGLE_FLOOR_DEG,
        max_value=90.0,
        help_text="Adjacent walls closer than this to parallel make no corner.",
    )


def _locations_with_corners():
    return Location.objects.filter(gt_series__kind=GroundTruthKind.CORNERS).distinct()


class RTForm(forms.Form):
    location = forms.ModelChoiceField(
        queryset=Location.objects.none(), to_field_name="key", label="Location (its mappingGT)"
    )
    version = forms.IntegerField(
        label="mappingGT version",
        required=False,
        min_value=1,
        help_text="Empty: the current version.",
    )
    features = forms.FileField(label="Features (item 10)", help_text="id x y per line.")
    associations = forms.FileField(
        label="Associations (item 11)", help_text="gt_id rec_id per line."
    )
    scale_unknown = forms.BooleanField(
        label="The scale is unknown (monocular): fit it too", required=False
    )

    def __init__(self, *args: object, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)
        self.fields["location"].queryset = _locations_with_corners()


def _content(form: forms.Form, name: str) -> bytes | None:
    """The bytes of an uploaded field, or None with an error on the field when too large."""
    upload: UploadedFile = form.cleaned_data[name]
    limit = settings.SUBMISSION_TABLE_MAX_BYTES  # read whole: small tables only
    if upload.size > limit:
        form.add_error(name, f"{upload.size} bytes is above the limit of {limit} bytes")
        return None
    return upload.read()


def _corners_result(form: CornersForm) -> CornersResult | None:
    content = _content(form, "segments")
    if content is None:
        return None
    name = safe_display_name(form.cleaned_data["segments"].name)
    try:
        segments = readers.read_segments(content, name=name)
        return corners_from_segments(
            segments,
            tolerance=form.cleaned_data["tolerance"],
            min_angle_deg=form.cleaned_data["min_angle_deg"],
        )
    except ScoringError as error:
        form.add_error("segments", str(error))
        return None


def _corner_version(form: RTForm) -> GroundTruthVersion | None:
    location = form.cleaned_data["location"]
    versions = GroundTruthVersion.objects.select_related("series__location").filter(
        series__kind=GroundTruthKind.CORNERS, series__location=location
    )
    number = form.cleaned_data.get("version")
    version = (
        versions.filter(number=number).first() if number else versions.order_by("-number").first()
    )
    if version is None:
        form.add_error(
            "version" if number else "location",
            f"{location.name} has no mappingGT version {number}"
            if number
            else f"{location.name} has no mappingGT yet",
        )
    return version


def _rt_result(form: RTForm) -> dict[str, object] | None:
    version = _corner_version(form)
    features_bytes = _content(form, "features")
    associations_bytes = _content(form, "associations")
    if version is None or features_bytes is None or associations_bytes is None:
        return None
    try:
        features = readers.read_landmarks(
            features_bytes, name=safe_display_name(form.cleaned_data["features"].name)
        )
    except ScoringError as error:
        form.add_error("features", str(error))
        return None
    try:
        associations = readers.read_associations(
            associations_bytes, name=safe_display_name(form.cleaned_data["associations"].name)
        )
        corners = version_parse(version)
        assert isinstance(corners, Landmarks)
        scale = ScaleMode.UNKNOWN if form.cleaned_data["scale_unknown"] else ScaleMode.KNOWN
        fit = fit_corners(features, corners, associations, scale=scale)
    except ScoringError as error:
        form.add_error("associations", str(error))
        return None
    return {
        "version": version,
        "fit": fit,
        "rt": _rt_rows(fit),
        "residuals": _residual_rows(associations, fit),
        "chart": map_figure(
            features,
            corners,
            associations,
            fit.rt,
            div_id="helper-map",
            corners_label=f"corners ({version})",
        ),
    }


def _residual_rows(associations: Associations, fit: Fit) -> list[dict[str, object]]:
    """One row per association, the largest residual first."""
    order = np.argsort(-fit.residuals, kind="stable")
    return [
        {"gt_id": gt_id, "rec_id": rec_id, "residual": value_of(residual)}
        for gt_id, rec_id, residual in zip(
            associations.gt_ids[order].tolist(),
            associations.rec_ids[order].tolist(),
            fit.residuals[order].tolist(),
            strict=True,
        )
    ]


def _rt_rows(fit: Fit) -> list[tuple[str, object, str]]:
    rt = fit.rt
    return [
        ("x", value_of(rt.x), "m"),
        ("y", value_of(rt.y), "m"),
        ("theta", value_of(rt.theta), f"rad ({math.degrees(rt.theta):.4g}°)"),
        ("scale", value_of(rt.scale), "fitted" if rt.scale != 1.0 else ""),
        ("pairs", value_of(fit.pairs), ""),
        ("residual RMSE", value_of(fit.rmse), "m"),
        ("residual max", value_of(float(fit.residuals.max())), "m"),
        ("mirrored fit (y → −y) residual RMSE", value_of(fit.mirrored_rmse), "m"),
    ]


def _corner_file(result: CornersResult, upload_name: str) -> HttpResponse:
    stem = safe_display_name(upload_name).rsplit(".", 1)[0] or "segments"
    response = HttpResponse(corners_text(result.corners), content_type="text/plain; charset=utf-8")
    response["Content-Disposition"] = content_disposition_header(
        as_attachment=True, filename=f"corners-from-{stem}.txt"
    )
    response["X-Content-Type-Options"] = "nosniff"
    return response


def _corners_context(result: CornersResult) -> dict[str, object]:
    rows = [
        {
            **corner,
            "x": value_of(corner["x"]),
            "y": value_of(corner["y"]),
            "angle": value_of(corner["angle_deg"]),
        }
        for corner in result.summary()["corners"]
    ]
    return {
        "corners_result": result,
        "corners_rows": rows,
        "corners_text": corners_text(result.corners),
        "corners_chart": segments_chart(result, div_id="helper-segments") if len(result) else "",
    }


@login_required
@require_http_methods(["GET", "POST"])
@rate_limited("helpers")
def helpers_page(request: HttpRequest) -> HttpResponse:
    corners_form = CornersForm(prefix="corners")
    rt_form = RTForm(prefix="rt")
    context: dict[str, object] = {}
    status = 200
    if request.method == "POST" and request.POST.get("helper") == "rt":
        rt_form = RTForm(request.POST, request.FILES, prefix="rt")
        result = _rt_result(rt_form) if rt_form.is_valid() else None
        context["rt_result"] = result
        status = 200 if result is not None else 400
    elif request.method == "POST":
        corners_form = CornersForm(request.POST, request.FILES, prefix="corners")
        result = _corners_result(corners_form) if corners_form.is_valid() else None
        if result is not None and "corners_file" in request.POST:
            if len(result):
                return _corner_file(result, corners_form.cleaned_data["segments"].name)
            corners_form.add_error("segments", "no corners: no two adjacent, non-parallel segments")
            result = None
        if result is not None:
            context.update(_corners_context(result))
        status = 200 if result is not None else 400
    context.update(
        {
            "corners_form": corners_form,
            "rt_form": rt_form,
            "locations": _locations_with_corners(),
            "has_charts": bool(context.get("corners_chart") or context.get("rt_result")),
            "plotly_version": PLOTLY_BUNDLE_VERSION,
        }
    )
    return render(request, "submissions/helpers.html", context, status=status)
