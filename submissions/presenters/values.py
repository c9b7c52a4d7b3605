"""Numbers as the BS page shows them: 4 significant digits, the exact value for the title."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from scoring.numbers import figure_text


@dataclass(frozen=True)
class Value:
    """A number as shown (4 significant digits) and as stored (for the title attribute)."""

    text: str
    exact: str = ""
    unit: str = ""


def value_of(number: object) -> Value:
    if number is None:
        return Value("—")
    if isinstance(number, bool):
        return Value("yes" if number else "no")
    if isinstance(number, int):
        return Value(str(number), str(number))
    if isinstance(number, float):
        if not math.isfinite(number):
            return Value(str(number), str(number))
        return Value(figure_text(number), repr(number))
    return Value(str(number))


@dataclass(frozen=True)
class StatsRow:
    """One stats block of a summary: the D4.1 vector and the extra statistics."""

    label: str
    unit: str
    vector: tuple[Value, Value, Value, Value]  # mean, std, mean − 3σ, mean + 3σ
    n: Value
    rmse: Value
    median: Value
    max: Value
    ci_mean: tuple[Value, Value]


def stats_row(label: str, unit: str, block: dict[str, object]) -> StatsRow:
    return StatsRow(
        label=label,
        unit=unit,
        vector=tuple(value_of(block.get(k)) for k in ("mean", "std", "ci3_low", "ci3_high")),
        n=value_of(block.get("n")),
        rmse=value_of(block.get("rmse")),
        median=value_of(block.get("median")),
        max=value_of(block.get("max")),
        ci_mean=(value_of(block.get("ci_mean_low")), value_of(block.get("ci_mean_high"))),
    )


@dataclass(frozen=True)
class Fact:
    label: str
    values: tuple[Value, ...]
    note: str = ""


def fact(label: str, *items: object, note: str = "") -> Fact:
    """A labelled list of numbers; an item is a number or a (number, unit) pair."""
    values = []
    for item in items:
        number, unit = item if isinstance(item, tuple) else (item, "")
        values.append(replace(value_of(number), unit=unit))
    return Fact(label, tuple(values), note)
