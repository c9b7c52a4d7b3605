from django.apps import AppConfig


class GroundTruthConfig(AppConfig):
    name = "groundtruth"
    verbose_name = "Ground truth"
