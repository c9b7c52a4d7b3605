"""What each item of a BS is for a BP: mandatory, recommended, informative or not applicable,
derived from the BP's admissibility rule (`BenchmarkProblem.mandatory_on`), its recommended
measures and, for a BP solved in a given map, the map the BS names (`GivenMap`).

The BP pages show it for both kinds of location (with and without a corner list), the BS
form's steps beside each item (`submissions.requirements`), and `missing_items` requires what
is mandatory here, so that they agree. Nothing here is written per BP. Item keys are the
values of `submissions.models.Item`.
"""

from __future__ import annotations

from dataclasses import dataclass

from catalog.models import BenchmarkProblem, GivenMap, Measure

TRAJECTORY, REC, FEATURES, ASSOCIATIONS = "trajectory", "rec", "features", "associations"
GIVEN_MAP = "given_map"


class Need:
    MANDATORY = "mandatory"
    RECOMMENDED = "recommended"
    INFORMATIVE = "informative"
    NOT_APPLICABLE = "not applicable"


@dataclass(frozen=True)
class ItemNeed:
    """How much an item counts for a BP instance, and why (a phrase for the form)."""

    need: str
    why: str

    @property
    def applicable(self) -> bool:
        return self.need != Need.NOT_APPLICABLE


# The measures each item gives material to.
_TRAJECTORY_MEASURES = (Measure.ATE, Measure.RPE)
_MAP_MEASURES = (Measure.ME,)


def _measure_need(bp: BenchmarkProblem, mandatory: frozenset[str], keys: tuple[str, ...]) -> str:
    if mandatory & set(keys):
        return Need.MANDATORY
    if set(bp.recommended_measures) & set(keys):
        return Need.RECOMMENDED
    return Need.INFORMATIVE


def _labels(keys: set[str] | frozenset[str]) -> str:
    return " and ".join(key.upper() for key in sorted(keys))


def _trajectory_need(bp: BenchmarkProblem, mandatory: frozenset[str]) -> ItemNeed:
    need = _measure_need(bp, mandatory, _TRAJECTORY_MEASURES)
    if need == Need.MANDATORY:
        return ItemNeed(need, f"{_labels(mandatory & set(_TRAJECTORY_MEASURES))} mandatory")
    if need == Need.RECOMMENDED:
        given = set(bp.recommended_measures) & set(_TRAJECTORY_MEASURES)
        return ItemNeed(need, f"optional here: it gives {_labels(given)}, recommended")
    return ItemNeed(need, "optional here: ATE and RPE are computed when it is given")


def _rec_need(bp: BenchmarkProblem, mandatory: frozenset[str]) -> ItemNeed:
    need = _measure_need(bp, mandatory, (Measure.REC,))
    if need == Need.MANDATORY:
        return ItemNeed(need, "REC mandatory")
    if need == Need.RECOMMENDED:
        return ItemNeed(need, "optional here: REC is recommended")
    return ItemNeed(need, "optional here: REC is informative (no online requirement)")


def _map_needs(
    bp: BenchmarkProblem, mandatory: frozenset[str], *, has_corners: bool, given_map: str
) -> tuple[ItemNeed, ItemNeed]:
    """(item 10 features, item 11 associations)."""
    if bp.in_given_map and given_map == GivenMap.MAPPING_GT:
        why = "not applicable: the mappingGT drawings are the map (ME is not computed)"
        return ItemNeed(Need.NOT_APPLICABLE, why), ItemNeed(Need.NOT_APPLICABLE, why)
    need = _measure_need(bp, mandatory, _MAP_MEASURES)
    if need == Need.MANDATORY:
        me = ItemNeed(need, "ME mandatory (the location has a corner list)")
        return me, me
    features_why = "the map the BS supplies; " if bp.in_given_map else ""
    if not has_corners:
        # Still asked: a corner list may come before the BS is submitted (ME is then scored).
        why = "optional: ME is computed once the location has a mappingGT corner list"
        return ItemNeed(Need.INFORMATIVE, features_why + why), ItemNeed(Need.INFORMATIVE, why)
    why = "optional: with item 11 it gives ME" + (
        ", recommended" if need == Need.RECOMMENDED else ""
    )
    return ItemNeed(need, features_why + why), ItemNeed(need, why)


def item_needs(
    bp: BenchmarkProblem, *, has_corners: bool, given_map: str = ""
) -> dict[str, ItemNeed]:
    """The need of the trajectory, REC, features and associations (item keys), and of the
    map choice (`given_map`: mandatory for a BP solved in a given map, else not applicable)."""
    keys = bp.mandatory_on(has_corners=has_corners)
    mandatory = frozenset((Measure.ATE, Measure.REC)) if keys is None else keys
    features, associations = _map_needs(bp, mandatory, has_corners=has_corners, given_map=given_map)
    if bp.in_given_map:
        choice = ItemNeed(Need.MANDATORY, "the mappingGT drawings, or a map the BS supplies")
    else:
        choice = ItemNeed(Need.NOT_APPLICABLE, f"{bp.name} is not solved in a given map")
    return {
        TRAJECTORY: _trajectory_need(bp, mandatory),
        REC: _rec_need(bp, mandatory),
        FEATURES: features,
        ASSOCIATIONS: associations,
        GIVEN_MAP: choice,
    }


@dataclass(frozen=True)
class NeedRow:
    """A line of a BP page's "what a BS gives": the item, and its need on a location with a
    corner list and on one without (the same ItemNeed twice where the rule does not care)."""

    label: str
    with_corners: ItemNeed
    without_corners: ItemNeed


_LABELS = {
    GIVEN_MAP: "the map the robot localized in",
    TRAJECTORY: "13 · trajectory",
    REC: "REC · running times",
    FEATURES: "10 · map estimate (features)",
    ASSOCIATIONS: "11 · associations with the mappingGT",
}


def bp_need_rows(bp: BenchmarkProblem, *, given_map: str = "") -> list[NeedRow]:
    """What a BS of `bp` gives, item by item, where the location has a corner list and where
    it has none (a BP not solved in a given map has no map-choice row)."""
    with_corners = item_needs(bp, has_corners=True, given_map=given_map)
    without = item_needs(bp, has_corners=False, given_map=given_map)
    return [
        NeedRow(label, with_corners[key], without[key])
        for key, label in _LABELS.items()
        if key != GIVEN_MAP or bp.in_given_map
    ]
