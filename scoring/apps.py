from django.apps import AppConfig


class ScoringConfig(AppConfig):
    """The portal's side of scoring: score records, the scoring service and its tasks.

    The numbers come from `scoring.engine`, which never imports Django.
    """

    name = "scoring"
    verbose_name = "Scoring"

    def ready(self) -> None:
        # The apps below scoring tell it of their changes by signals (scoring/receivers.py).
        from scoring import receivers  # noqa: F401 - connects them
