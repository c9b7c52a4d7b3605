from django.urls import path

from scoring import views

app_name = "scoring"
urlpatterns = [
    # The score table; its state is the query string, ?format=csv|json|latex exports it.
    path("", views.score_table_view, name="table"),
    # The comparison of chosen BSs of one BP instance (?bs=1&bs=2…).
    path("compare/<slug:bp>/<str:dataset>/", views.compare_view, name="compare"),
]
