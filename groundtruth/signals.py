"""What storing ground truth tells the apps above groundtruth, which it does not import."""

from __future__ import annotations

from django.dispatch import Signal

# Sent by `ground_truth_amend`, the only way a version is stored, inside the transaction that
# stores it, once its row is saved: keywords `version`, `author` (a user or None) and
# `author_name`. What a receiver writes commits with the version or not at all, and a
# receiver's error refuses the version; work outside the database belongs in an on-commit
# callback (scoring's receiver records the re-scoring and enqueues it on commit).
version_stored = Signal()
