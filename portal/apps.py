from django.apps import AppConfig


class PortalConfig(AppConfig):
    name = "portal"
    verbose_name = "Portal"

    def ready(self) -> None:
        from django.contrib import admin
        from django.contrib.auth.signals import user_logged_in, user_login_failed
        from django.db.models.signals import post_migrate

        from portal import roles, security

        # Login throttling (portal/security.py): counted for every authenticate(), and the
        # admin's log-in form says when an attempt is locked.
        user_login_failed.connect(security.on_login_failed, dispatch_uid="login-throttle-fail")
        user_logged_in.connect(security.on_logged_in, dispatch_uid="login-throttle-reset")
        admin.site.login_form = security.ThrottledAdminAuthenticationForm
        # After every app's permissions exist (they are made on post_migrate too): the admin
        # a curator opens shows what they may see, never "nothing to view".
        post_migrate.connect(roles.curator_permissions_ensure, dispatch_uid="curator-perms")
