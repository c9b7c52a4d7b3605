"""Which measures are mandatory for a BS: its BP's rule (`BenchmarkProblem.mandatory_measures`)
on its dataset, or the registry's default (`measures.mandatory()`) for a BP that lists none.

Read by the table's `admissible`, the publish gate, scoring's and re-scoring's failure rule
and the BS page, so that they agree.
"""

from __future__ import annotations

from catalog.models import BenchmarkProblem, BPInstance
from groundtruth.selectors import location_has_corners
from scoring import measures


def mandatory_measures_of(instance: BPInstance) -> tuple[str, ...]:
    """The measure keys a BS of `instance` needs a good headline score of, in scoring order.
    The corner list is looked up only when the BP's rule depends on it."""
    bp = instance.bp
    has_corners = bp.mandatory_depends_on_corners and location_has_corners(
        instance.dataset.location
    )
    return mandatory_measures_on(bp, has_corners=has_corners)


def mandatory_measures_on(bp: BenchmarkProblem, *, has_corners: bool) -> tuple[str, ...]:
    """`bp`'s mandatory measures on a dataset whose location has (or has not) a corner list."""
    keys = bp.mandatory_on(has_corners=has_corners)
    if keys is None:
        return measures.mandatory()
    return tuple(sorted(keys, key=measures.rank))
