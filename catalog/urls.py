from django.urls import path

from catalog import views

app_name = "catalog"
urlpatterns = [
    path("problems/", views.bp_index, name="bps"),
    path("problems/<slug:key>/", views.bp_detail, name="bp"),
    path("datasets/", views.dataset_index, name="datasets"),
    path("datasets/<str:key>/", views.dataset_detail, name="dataset"),
    path("locations/<slug:key>/", views.location_detail, name="location"),
    path("instances/<slug:bp>/<str:dataset>/", views.instance_detail, name="instance"),
]
