"""Admin: series and versions are read-only here; versions are stored by the amend service
(the curator pages or `manage.py import_rawseeds`), never edited."""

from django.contrib import admin

from groundtruth.models import GroundTruthSeries, GroundTruthVersion
from portal.admin import ReadOnlyAdmin


@admin.register(GroundTruthSeries)
class GroundTruthSeriesAdmin(ReadOnlyAdmin):
    list_display = ("__str__", "kind", "location", "dataset", "source")
    list_filter = ("kind",)


@admin.register(GroundTruthVersion)
class GroundTruthVersionAdmin(ReadOnlyAdmin):
    list_display = ("__str__", "number", "author_name", "created_at", "sha256")
    list_filter = ("series__kind",)
