"""What a BS's changes tell the apps above submissions (scoring), which it does not import.

Each is sent inside the transaction of the change, with the keyword `submission`: what a
receiver writes commits with the change or not at all."""

from __future__ import annotations

from django.dispatch import Signal

# The BS was submitted, its state now `queued`: scoring leases it and sends its task on commit.
submission_queued = Signal()
# The owner asks to publish the BS: each receiver returns why it may not be published (the
# text ends "not admissible: ..."), or None. Scoring's: ATE and REC are mandatory (D4.1).
submission_publishing = Signal()
# The BS was published or hidden: the score table, scoring's read model, follows.
submission_publication_changed = Signal()
