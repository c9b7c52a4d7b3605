from django.contrib import admin

from catalog.models import (
    BenchmarkProblem,
    BPInstance,
    Dataset,
    DatasetComponent,
    Location,
    SensorStream,
)


@admin.register(SensorStream)
class SensorStreamAdmin(admin.ModelAdmin):
    list_display = ("key", "name", "always_available")


@admin.register(Location)
class LocationAdmin(admin.ModelAdmin):
    list_display = ("key", "name", "synthetic")


class DatasetComponentInline(admin.TabularInline):
    """A multi-robot dataset's components, to read: they are made, with D4.1's check, on the
    curator's multi-robot page (groundtruth.multirobot), never edited past the check."""

    model = DatasetComponent
    fk_name = "multirobot"
    fields = ("order", "dataset", "shift_s", "range_m")
    readonly_fields = fields
    extra = 0
    can_delete = False

    def has_add_permission(self, request, obj=None) -> bool:
        return False

    def has_change_permission(self, request, obj=None) -> bool:
        return False


@admin.register(Dataset)
class DatasetAdmin(admin.ModelAdmin):
    list_display = (
        "key",
        "location",
        "environment",
        "duration_s",
        "synthetic",
        "multirobot",
        "consistency_verdict",
    )
    list_filter = ("location", "environment", "synthetic", "multirobot")
    filter_horizontal = ("sensor_streams",)
    inlines = (DatasetComponentInline,)
    readonly_fields = (
        "multirobot",
        "consistency_window_s",
        "consistency_cell_m",
        "consistency_verdict",
        "consistency_checked_at",
        "consistency_conflicts",
        "consistency_note",
    )


@admin.register(BenchmarkProblem)
class BenchmarkProblemAdmin(admin.ModelAdmin):
    list_display = ("key", "name", "order")
    filter_horizontal = ("sensor_streams",)


@admin.register(BPInstance)
class BPInstanceAdmin(admin.ModelAdmin):
    list_display = ("bp", "dataset")
    list_filter = ("bp", "dataset__location")
