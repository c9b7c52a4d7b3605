from django.apps import AppConfig
from django.db.models.signals import post_migrate, pre_migrate


class ScoringConfig(AppConfig):
    """The portal's side of scoring: score records, the scoring service and its tasks.

    The numbers come from `scoring.engine`, which never imports Django.
    """

    name = "scoring"
    verbose_name = "Scoring"

    def ready(self) -> None:
        # The apps below scoring tell it of their changes by signals (scoring/receivers.py).
        from scoring import receivers  # noqa: F401 - connects them
        from scoring.sort_copies import install_after_migrate, uninstall_before_migrate

        pre_migrate.connect(
            uninstall_before_migrate, sender=self, dispatch_uid="scoring-sort-copies-off"
        )
        post_migrate.connect(install_after_migrate, sender=self, dispatch_uid="scoring-sort-copies")
