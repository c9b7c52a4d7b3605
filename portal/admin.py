"""Admin: the record of role changes, read-only (it is written by portal.roles alone)."""

from django.contrib import admin

from portal.models import RoleChange


@admin.register(RoleChange)
class RoleChangeAdmin(admin.ModelAdmin):
    list_display = ("at", "actor_name", "action", "role", "user", "via")
    list_filter = ("role", "action", "via")
    search_fields = ("user__username", "actor_name")

    def has_add_permission(self, request, obj=None):
        return False

    def has_change_permission(self, request, obj=None):
        return False

    def has_delete_permission(self, request, obj=None):
        return False
