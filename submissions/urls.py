from django.urls import path

from submissions.views import form, helpers, page, review

app_name = "submissions"
urlpatterns = [
    # The author's side: drafts and the multi-step form (submissions/views/form.py).
    path("", form.submission_list, name="list"),
    path("new/", form.submission_new, name="new"),
    path("<int:pk>/edit/<slug:step>/", form.submission_edit, name="edit"),
    path("<int:pk>/submit/", form.submission_submit_view, name="submit"),
    path("<int:pk>/delete/", form.submission_delete, name="delete"),
    # The reviewer's list: every submitted BS, for reviewers and curators.
    path("review/", review.review_list, name="review"),
    # The BS page, its downloads, progress and publication (submissions/views/page.py).
    path("<int:pk>/", page.submission_detail, name="detail"),
    path("<int:pk>/status/", page.submission_status, name="status"),
    path("<int:pk>/files/<slug:item>/", page.file_download, name="download"),
    path("<int:pk>/runs/<int:run>/", page.run_download, name="run_download"),
    path("<int:pk>/robots/<int:robot>/", page.robot_download, name="robot_download"),
    path("<int:pk>/scores/<int:score>.csv", page.score_csv, name="score_csv"),
    path("<int:pk>/publish/", page.submission_publish_view, name="publish"),
    path("<int:pk>/hide/", page.submission_hide_view, name="hide"),
    path("<int:pk>/copy/", page.submission_copy_view, name="copy"),
    # plotly.js for the BS page's plots, served from the installed plotly package.
    path("plotly.min.js", page.plotly_js, name="plotly_js"),
    # Helpers D4.1 asks for: corners from segments, RT from associations.
    path("helpers/", helpers.helpers_page, name="helpers"),
]
