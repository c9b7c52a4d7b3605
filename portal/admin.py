"""Admin: the record of role changes, read-only (it is written by portal.roles alone), and the
read-only admin other apps use for records that only their services write."""

from django.contrib import admin

from portal.models import RoleChange


class ReadOnlyAdmin(admin.ModelAdmin):
    def has_add_permission(self, request, obj=None):
        return False

    def has_change_permission(self, request, obj=None):
        return False

    def has_delete_permission(self, request, obj=None):
        return False


@admin.register(RoleChange)
class RoleChangeAdmin(ReadOnlyAdmin):
    list_display = ("at", "actor_name", "action", "role", "user", "via")
    list_filter = ("role", "action", "via")
    search_fields = ("user__username", "actor_name")
