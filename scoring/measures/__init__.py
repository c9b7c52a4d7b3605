"""The measure registry: every measure the portal scores, in scoring order, one module each.

`ate`, `rpe`, `me`, `sle`, `rec` declare D4.1's five (`MeasureSpec`, `base`); `run` is what a
measure's `score` receives and how a score is stored. Everything that lists measures reads the
registry: scoring and re-scoring (`scoring.measuring`, `scoring.rescoring`), the table's row
(`scoring.table`), its columns and exports (`scoring.score_table`), the BS page
(`submissions.presenters`), the API's measure order and the publish gate (`mandatory()`).

Adding a measure is one module that declares its spec, `register(spec)` here, and its tests.

The table's row: `TableEntry` keeps a typed, indexed column for each figure of the five
built-in measures, so that the table sorts and picks bests in SQL at any size. Every figure,
built-in or not, is also in the JSON field `TableEntry.figures`; a column whose figure is not
a model field sorts on a cast of its JSON key (`Cast(KeyTextTransform(key, "figures"),
FloatField())`), so that a new measure needs no migration. Giving it a typed, indexed column
of its own (a field named as its figure) is a later optimisation, for tables large enough.
"""

from __future__ import annotations

from portal.errors import DomainError
from scoring.measures.base import MeasureColumn, MeasureSpec

_REGISTRY: dict[str, MeasureSpec] = {}
_changes = 0


class UnknownMeasure(DomainError):
    """A measure key that no registered measure has."""

    code = "unknown_measure"
    field = "measure"

    def __init__(self, key: str) -> None:
        super().__init__(f"no measure {key!r}; known: {', '.join(_REGISTRY)}")


def register(spec: MeasureSpec) -> MeasureSpec:
    """Add a measure, scored after those registered before it."""
    global _changes
    if spec.key in _REGISTRY:
        raise ValueError(f"measure {spec.key!r} is registered already")
    taken = {column.key for other in _REGISTRY.values() for column in other.columns}
    clash = taken & {column.key for column in spec.columns}
    if clash:
        raise ValueError(f"columns {', '.join(sorted(clash))} belong to another measure")
    if any(column.is_figure and not column.lower_is_better for column in spec.columns):
        # The table's sorting and bests take the minimum (`scoring.score_table.queries`).
        raise ValueError("a figure where higher is better is not supported by the table yet")
    _REGISTRY[spec.key] = spec
    _changes += 1
    return spec


def unregister(key: str) -> None:
    global _changes
    del _REGISTRY[key]
    _changes += 1


def registered() -> tuple[MeasureSpec, ...]:
    """Every measure, in scoring order (ATE first: others use its RT)."""
    return tuple(_REGISTRY.values())


def keys() -> tuple[str, ...]:
    return tuple(_REGISTRY)


def get(key: str) -> MeasureSpec:
    try:
        return _REGISTRY[key]
    except KeyError:
        raise UnknownMeasure(key) from None


def mandatory() -> tuple[str, ...]:
    """The measures a BS needs a good headline score of to be admissible (D4.1: ATE, REC)."""
    return tuple(spec.key for spec in _REGISTRY.values() if spec.mandatory)


def rank(key: str) -> int:
    """A measure's place in scoring order (an unknown one last)."""
    order = keys()
    return order.index(key) if key in order else len(order)


def table_columns() -> tuple[MeasureColumn, ...]:
    """The table's measure columns: every figure column in scoring order, then the text ones."""
    columns = [column for spec in _REGISTRY.values() for column in spec.columns]
    return tuple(c for c in columns if c.is_figure) + tuple(c for c in columns if not c.is_figure)


def figure_keys() -> tuple[str, ...]:
    """Every headline figure that a table column shows, in scoring order."""
    return tuple(column.key for column in table_columns() if column.is_figure)


def version() -> int:
    """Changes whenever a measure is registered or unregistered (for caches of pages)."""
    return _changes


def _register_built_ins() -> None:
    from scoring.measures import ate, me, rec, rpe, sle

    for module in (ate, rpe, me, sle, rec):
        register(module.SPEC)


_register_built_ins()
