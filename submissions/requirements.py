"""What each item of a BS is for its BP instance (`catalog.requirements`, from the BP's rule),
on the instance's dataset: the form's steps say it beside each item."""

from __future__ import annotations

from catalog.models import BPInstance
from catalog.requirements import ItemNeed, Need, item_needs
from groundtruth.selectors import location_has_corners

__all__ = ["ItemNeed", "Need", "instance_item_needs", "item_needs"]


def instance_item_needs(instance: BPInstance, *, given_map: str = "") -> dict[str, ItemNeed]:
    """`item_needs` on the instance's dataset (its location's corner list looked up once)."""
    return item_needs(
        instance.bp,
        has_corners=location_has_corners(instance.dataset.location),
        given_map=given_map,
    )
