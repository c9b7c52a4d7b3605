"""Figure builders: arrays in, plotly charts out, as HTML divs that static/js/charts.js draws.

Every page with a plot draws it here: the BS page (one chart per score), the comparison per
BP instance (one line per chosen BS) and the helpers page (segments, a map over corners). They
read arrays and engine values only, never the database or a file: what to draw is the
callers' to gather (submissions.presenters, scoring.views, submissions.views.helpers).
The figures of the measures are the engine's (`scoring.engine.figures`, which the command
line's `--plot` draws too); this module puts them into the portal's pages.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import plotly.graph_objects as go
from django.utils.html import format_html
from django.utils.safestring import mark_safe

from scoring.engine import figures
from scoring.engine.align import RT
from scoring.engine.consistency import ConsistencyChart
from scoring.engine.data import Associations, Landmarks
from scoring.engine.figures import (
    CHART_HEIGHT_PX,
    MAX_COMPARE_POINTS,
    MAX_POINTS,
    ComparedLine,
    Drawn,
    break_gaps,
    error_figure,
    every,
    style_figure,
    trajectory_figure,
)
from scoring.engine.maps import CornersResult

__all__ = [
    "MAX_COMPARE_POINTS",
    "MAX_POINTS",
    "Chart",
    "ComparedLine",
    "break_gaps",
    "error_figure",
    "every",
    "trajectory_figure",
]

# The plotly.js the pages load: a partial bundle of the trace types drawn here (scatter, bar,
# box), vendored in static/vendor/plotly/ (its README says how it was built). Its version is
# the `?v=` that lets browsers keep it for a year.
PLOTLY_BUNDLE = "vendor/plotly/plotly-rawseeds-4.1.1.min.js"
PLOTLY_BUNDLE_VERSION = "4.1.1-scatter-bar-box"
PLOTLY_TRACE_TYPES = frozenset({"scatter", "bar", "box"})


@dataclass(frozen=True)
class Chart:
    title: str
    html: str
    note: str = ""
    thinned: bool = (
        False  # its lines keep each pixel column's extremes only (scoring.engine.thinning)
    )


def figure_html(fig: go.Figure, div_id: str, height: int = CHART_HEIGHT_PX) -> str:
    """The figure's div and its JSON as a data block, which static/js/charts.js draws: no
    inline script, which the Content-Security-Policy refuses (portal/security.py)."""
    # The div has the chart's height before it is drawn (static/js/charts.js draws it when it
    # nears the viewport): the page does not jump, and charts below the fold stay below it.
    return format_html(
        '<div id="{}" class="plotly-graph-div" style="height:{}px"></div>'
        '<script type="application/json" data-plotly-for="{}">{}</script>',
        div_id,
        height,
        div_id,
        # JSON with <, > and & escaped (figure_json): inert inside the block
        mark_safe(figures.figure_json(fig, height)),
    )


def _chart(drawn: Drawn, div_id: str) -> Chart:
    html = figure_html(drawn.figure, div_id, height=drawn.height)
    return Chart(drawn.title, html, drawn.note, thinned=drawn.thinned)


# --------------------------------------------------------------------------------------------
# The BS page: one score's charts


def trajectory_chart(
    arrays: dict[str, np.ndarray],
    gt_line: tuple[np.ndarray, np.ndarray],
    *,
    pose_source: str,
    pose_number: int,
    div_id: str,
) -> Chart:
    """The estimate after RT over the poseGT line (`figures.trajectory_drawn`); `pose_source`
    is the source's name."""
    drawn = figures.trajectory_drawn(
        arrays, gt_line, gt_name=pose_source, gt_label=f"poseGT {pose_source} v{pose_number}"
    )
    return _chart(drawn, div_id)


def ate_chart(arrays: dict[str, np.ndarray], *, div_id: str, against: str = "") -> Chart:
    return _chart(figures.ate_drawn(arrays, against=against), div_id)


def rpe_chart(arrays: dict[str, np.ndarray], *, div_id: str) -> Chart:
    return _chart(figures.rpe_drawn(arrays), div_id)


def me_chart(arrays: dict[str, np.ndarray], *, div_id: str) -> Chart:
    return _chart(figures.me_drawn(arrays), div_id)


def map_figure(
    features: Landmarks,
    corners: Landmarks,
    associations: Associations,
    rt: RT,
    *,
    div_id: str,
    corners_label: str = "mappingGT corners",
) -> str:
    """Features moved into the GT frame with `rt`, over the mappingGT corners
    (`figures.map_drawn`), as a page's div."""
    drawn = figures.map_drawn(features, corners, associations, rt, corners_label=corners_label)
    return figure_html(drawn.figure, div_id, height=drawn.height)


def sle_chart(arrays: dict[str, np.ndarray], *, div_id: str) -> Chart:
    return _chart(figures.sle_drawn(arrays), div_id)


def rec_chart(arrays: dict[str, np.ndarray], *, div_id: str) -> Chart:
    return _chart(figures.rec_drawn(arrays), div_id)


def segments_chart(result: CornersResult, *, div_id: str) -> str:
    """The helpers page: a segment map's walls and the corners derived from them."""
    ends = result.segments.ends
    gap = np.full(len(ends), np.nan)
    x = np.column_stack([ends[:, 0, 0], ends[:, 1, 0], gap]).ravel()
    y = np.column_stack([ends[:, 0, 1], ends[:, 1, 1], gap]).ravel()
    corners = result.corners
    fig = go.Figure()
    fig.add_trace(go.Scatter(x=x, y=y, mode="lines", name="segments", line={"color": "#868e96"}))
    fig.add_trace(
        go.Scatter(
            x=corners.xy[:, 0],
            y=corners.xy[:, 1],
            mode="markers+text",
            text=corners.ids,
            textposition="top right",
            name="derived corners",
            marker={"color": "#d9480f", "size": 8},
        )
    )
    style_figure(fig, xaxis_title="x (m)", yaxis_title="y (m)")
    fig.update_yaxes(scaleanchor="x", scaleratio=1)
    return figure_html(fig, div_id, height=460)


# --------------------------------------------------------------------------------------------
# The curator's multi-robot dataset: D4.1's consistency check


def consistency_chart(chart: ConsistencyChart, *, div_id: str) -> Chart:
    """Each component's path in the GT frame (its time on hover), its stretches in conflict
    marked, and a cross at each conflict's place."""
    fig = go.Figure()
    for path in chart.paths:
        hover = f"{path.name}<br>t %{{customdata:.1f}} s<extra></extra>"
        fig.add_trace(
            go.Scatter(
                x=path.xy[:, 0],
                y=path.xy[:, 1],
                customdata=path.t,
                mode="lines",
                name=path.name,
                hovertemplate=hover,
                line={"width": 1.5},
            )
        )
        mark = path.in_conflict
        fig.add_trace(
            go.Scatter(
                x=path.xy[mark, 0],
                y=path.xy[mark, 1],
                customdata=path.t[mark],
                mode="markers",
                name=f"{path.name} in conflict",
                hovertemplate=hover,
                marker={"size": 4},
            )
        )
    conflicts = chart.conflicts
    fig.add_trace(
        go.Scatter(
            x=[c.x for c in conflicts],
            y=[c.y for c in conflicts],
            text=[f"{' / '.join(c.components)}: {c.t0:.1f}–{c.t1:.1f} s" for c in conflicts],
            mode="markers",
            name="conflict",
            hovertemplate="%{text}<extra></extra>",
            marker={"symbol": "x", "size": 11, "color": "#c92a2a"},
        )
    )
    style_figure(fig, xaxis_title="x (m, GT frame)", yaxis_title="y (m)")
    fig.update_yaxes(scaleanchor="x", scaleratio=1)
    note = f"{len(conflicts)} conflict(s)" if conflicts else "no conflict: consistent"
    return Chart("Components on the common timeline", figure_html(fig, div_id, height=520), note)
