from django.urls import path

from groundtruth import views
from groundtruth.views import rescorings

app_name = "groundtruth"
urlpatterns = [
    path("", views.series_index, name="index"),
    path("new/", views.series_create, name="create"),
    path("multirobot/", views.multirobot, name="multirobot"),
    path("rescorings/", rescorings.rescoring_index, name="rescorings"),
    path("rescorings/<int:pk>/", rescorings.rescoring_detail_by_id, name="rescoring-detail"),
    path("<int:pk>/", views.series_detail, name="series"),
    path("<int:pk>/amend/", views.series_amend, name="amend"),
    path("<int:pk>/v<int:number>/", views.version_detail, name="version"),
    path("<int:pk>/v<int:number>/download/", views.version_download, name="download"),
    path("<int:pk>/v<int:number>/rescoring/", views.rescoring_detail, name="rescoring"),
]
