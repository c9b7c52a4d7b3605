"""Admin: series and versions are read-only here; versions are stored by the amend service
(the curator pages or `manage.py import_rawseeds`), never edited."""

from django.contrib import admin

from groundtruth.models import GroundTruthSeries, GroundTruthVersion


class ReadOnlyAdmin(admin.ModelAdmin):
    def has_add_permission(self, request, obj=None):
        return False

    def has_change_permission(self, request, obj=None):
        return False

    def has_delete_permission(self, request, obj=None):
        return False


@admin.register(GroundTruthSeries)
class GroundTruthSeriesAdmin(ReadOnlyAdmin):
    list_display = ("__str__", "kind", "location", "dataset", "source")
    list_filter = ("kind",)


@admin.register(GroundTruthVersion)
class GroundTruthVersionAdmin(ReadOnlyAdmin):
    list_display = ("__str__", "number", "author_name", "created_at", "sha256")
    list_filter = ("series__kind",)
