from django.contrib import admin
from django.contrib.auth import views as auth_views
from django.urls import include, path

from portal import security, views

urlpatterns = [
    path("", views.home, name="home"),
    path("favicon.ico", views.favicon, name="favicon"),
    path("accounts/login/", security.LoginView.as_view(), name="login"),
    path("accounts/logout/", auth_views.LogoutView.as_view(), name="logout"),
    path("accounts/signup/", views.signup, name="signup"),
    path("accounts/profile/", views.profile, name="profile"),
    path("accounts/roles/", views.roles, name="roles"),
    path("benchmark/", include("catalog.urls")),
    path("ground-truth/", include("groundtruth.urls")),
    path("solutions/", include("submissions.urls")),
    path("table/", include("scoring.urls")),
    path("api/v1/", include("portal.api.urls")),
    # The admin's log-in view, answering 429 while locked (portal/security.py).
    path("admin/login/", security.admin_login),
    path("admin/", admin.site.urls),
]

# A database error outside any view (a middleware's, the session's save) reaches only these.
handler400 = "portal.unavailable.bad_request"
handler500 = "portal.unavailable.server_error"
