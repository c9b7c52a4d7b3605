"""What the curator's multi-robot page shows of a check: the verdict, the conflicts as table
rows, the chart and the suggested shifts."""

from __future__ import annotations

from dataclasses import dataclass

from groundtruth.multirobot import MultiRobotCheck
from scoring.charts import Chart
from scoring.charts import consistency_chart as draw_consistency_chart
from scoring.engine.consistency import consistency_chart

CHART_DIV_ID = "consistency-chart"


@dataclass(frozen=True)
class ConflictRow:
    pair: str
    t0: str
    t1: str
    x: str
    y: str


@dataclass(frozen=True)
class SuggestedShift:
    index: int  # the component's row in the form (0-based)
    name: str
    given_s: float
    suggested_s: float | None

    @property
    def changed(self) -> bool:
        return self.suggested_s is not None and self.suggested_s != self.given_s


@dataclass(frozen=True)
class CheckView:
    consistent: bool
    conflicts: list[ConflictRow]
    chart: Chart
    parameters: str
    suggested: list[SuggestedShift]

    @property
    def can_apply(self) -> bool:
        """Whether the suggestion clears every component (then the button fills them in)."""
        return bool(self.suggested) and all(s.suggested_s is not None for s in self.suggested)


def check_view(check: MultiRobotCheck, *, suggested: list[float | None] | None) -> CheckView:
    result = check.result
    rows = [
        ConflictRow(
            pair=" / ".join(conflict.components),
            t0=f"{conflict.t0:.1f}",
            t1=f"{conflict.t1:.1f}",
            x=f"{conflict.x:.1f}",
            y=f"{conflict.y:.1f}",
        )
        for conflict in result.conflicts
    ]
    chart = draw_consistency_chart(consistency_chart(check.components, result), div_id=CHART_DIV_ID)
    ranges = ", ".join(f"{r:g}" for r in result.ranges_m.values())
    parameters = f"ranges {ranges} m, window {result.window_s:g} s, cell {result.cell_m:g} m"
    shifts = [
        SuggestedShift(
            index=index,
            name=component.name,
            given_s=component.shift_s,
            suggested_s=value,
        )
        for index, (component, value) in enumerate(
            zip(check.components, suggested or [], strict=False)
        )
    ]
    return CheckView(
        consistent=result.consistent,
        conflicts=rows,
        chart=chart,
        parameters=parameters,
        suggested=shifts,
    )
