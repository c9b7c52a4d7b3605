"""/api/v1/: every endpoint of the API (included from portal/urls.py)."""

from django.urls import path, re_path
from drf_spectacular.views import SpectacularAPIView, SpectacularSwaggerSplitView

from catalog import api as catalog
from groundtruth import api as groundtruth
from portal.api import tokens
from portal.api.errors import not_found
from scoring import api as scoring
from submissions.api import views as submissions

app_name = "api"
urlpatterns = [
    path("schema/", SpectacularAPIView.as_view(), name="schema"),
    # The split view serves Swagger UI's start-up script itself (?script): no inline script,
    # which the Content-Security-Policy would refuse (portal/security.py).
    path("docs/", SpectacularSwaggerSplitView.as_view(url_name="api:schema"), name="docs"),
    # Tokens
    path("auth/token/", tokens.TokenCreateView.as_view(), name="token-create"),
    path("auth/tokens/", tokens.TokenListView.as_view(), name="tokens"),
    path("auth/tokens/<int:pk>/", tokens.TokenRevokeView.as_view(), name="token"),
    # The catalog
    path("bps/", catalog.BPListView.as_view(), name="bps"),
    path("bps/<slug:key>/", catalog.BPDetailView.as_view(), name="bp"),
    path("datasets/", catalog.DatasetListView.as_view(), name="datasets"),
    path("datasets/<str:key>/", catalog.DatasetDetailView.as_view(), name="dataset"),
    path("instances/", catalog.InstanceListView.as_view(), name="instances"),
    # Ground truth and re-scoring
    path("ground-truth/series/", groundtruth.SeriesListView.as_view(), name="gt-series-list"),
    path(
        "ground-truth/series/<int:pk>/",
        groundtruth.SeriesDetailView.as_view(),
        name="gt-series",
    ),
    path(
        "ground-truth/series/<int:pk>/versions/",
        groundtruth.SeriesVersionCreateView.as_view(),
        name="gt-versions",
    ),
    path("rescorings/<int:pk>/", groundtruth.RescoringDetailView.as_view(), name="rescoring"),
    # The score table
    path("table/", scoring.ScoreTableView.as_view(), name="table"),
    # Benchmark Solutions
    path("solutions/", submissions.SolutionListView.as_view(), name="solutions"),
    path("solutions/<int:pk>/", submissions.SolutionDetailView.as_view(), name="solution"),
    path(
        "solutions/<int:pk>/status/",
        submissions.SolutionStatusView.as_view(),
        name="solution-status",
    ),
    path(
        "solutions/<int:pk>/files/<str:item>/",
        submissions.SolutionFileView.as_view(),
        name="solution-file",
    ),
    path("solutions/<int:pk>/runs/", submissions.SolutionRunsView.as_view(), name="solution-runs"),
    path(
        "solutions/<int:pk>/runs/<int:run>/",
        submissions.SolutionRunFileView.as_view(),
        name="solution-run",
    ),
    path(
        "solutions/<int:pk>/robots/<int:robot>/",
        submissions.SolutionRobotFileView.as_view(),
        name="solution-robot",
    ),
    path(
        "solutions/<int:pk>/submit/",
        submissions.SolutionSubmitView.as_view(),
        name="solution-submit",
    ),
    path(
        "solutions/<int:pk>/publish/",
        submissions.SolutionPublishView.as_view(),
        name="solution-publish",
    ),
    path("solutions/<int:pk>/hide/", submissions.SolutionHideView.as_view(), name="solution-hide"),
    path("solutions/<int:pk>/copy/", submissions.SolutionCopyView.as_view(), name="solution-copy"),
    path(
        "solutions/<int:pk>/scores/<int:score>/arrays/",
        scoring.ScoreArraysView.as_view(),
        name="score-arrays",
    ),
    path("quota/", submissions.QuotaView.as_view(), name="quota"),
    # Anything else under /api/v1/: the error shape, not the HTML 404 page (a newline too).
    re_path(r"^[\s\S]*$", not_found),
]
