from django.apps import AppConfig


class GroundTruthConfig(AppConfig):
    name = "groundtruth"
    verbose_name = "Ground truth"

    def ready(self) -> None:
        # A component's new poseGT checks its multi-robot datasets again (receivers.py).
        from groundtruth import receivers  # noqa: F401 - connects them
