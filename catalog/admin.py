from django.contrib import admin

from catalog.models import BenchmarkProblem, BPInstance, Dataset, Location, SensorStream


@admin.register(SensorStream)
class SensorStreamAdmin(admin.ModelAdmin):
    list_display = ("key", "name", "always_available")


@admin.register(Location)
class LocationAdmin(admin.ModelAdmin):
    list_display = ("key", "name", "synthetic")


@admin.register(Dataset)
class DatasetAdmin(admin.ModelAdmin):
    list_display = ("key", "location", "environment", "duration_s", "synthetic")
    list_filter = ("location", "environment", "synthetic")
    filter_horizontal = ("sensor_streams",)


@admin.register(BenchmarkProblem)
class BenchmarkProblemAdmin(admin.ModelAdmin):
    list_display = ("key", "name", "order")
    filter_horizontal = ("sensor_streams",)


@admin.register(BPInstance)
class BPInstanceAdmin(admin.ModelAdmin):
    list_display = ("bp", "dataset")
    list_filter = ("bp", "dataset__location")
