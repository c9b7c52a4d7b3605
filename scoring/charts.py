"""Figure builders: arrays in, plotly charts out, as HTML divs that static/js/charts.js draws.

Every page with a plot draws it here: the BS page (one chart per score), the comparison per
BP instance (one line per chosen BS) and the helpers page (segments, a map over corners). They
read arrays and engine values only, never the database or a file: what to draw is the
callers' to gather (submissions.presenters, scoring.views, submissions.views.helpers).
"""

from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import plotly.graph_objects as go
from django.utils.html import format_html
from django.utils.safestring import mark_safe

from scoring.engine.align import RT, associated_points
from scoring.engine.consistency import ConsistencyChart
from scoring.engine.data import Associations, Landmarks
from scoring.engine.maps import CornersResult
from scoring.thinning import column_extremes, gap_breaks, path_extremes, with_breaks

# The BS page's lines and markers are thinned to screen resolution (scoring.thinning: the
# extremes of each pixel column). The comparison page's lines, where up to MAX_COMPARE share a
# chart, and the other plots keep at most this many points each (a stride, numpy slicing).
MAX_POINTS = 5_000
MAX_COMPARE_POINTS = 3_000
CHART_HEIGHT_PX = 380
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
    thinned: bool = False  # its lines keep each pixel column's extremes only (scoring.thinning)


# --------------------------------------------------------------------------------------------
# Thinning, gaps, style


def every(n: int, limit: int = MAX_POINTS) -> slice:
    """A stride keeping at most `limit` of n points."""
    return slice(None, None, max(1, math.ceil(n / limit)))


def break_gaps(t: np.ndarray, *columns: np.ndarray, factor: float = 10.0) -> tuple[np.ndarray, ...]:
    """t and columns with a NaN row inserted wherever consecutive times lie more than `factor`
    times the median step apart, so that a line is not drawn across a gap of the poseGT."""
    t = np.asarray(t, dtype=np.float64)
    if len(t) < 3:
        return (t, *columns)
    step = np.diff(t)
    cut = np.flatnonzero(step > factor * np.median(step)) + 1
    return tuple(np.insert(np.asarray(c, dtype=np.float64), cut, np.nan) for c in (t, *columns))


def right_axis(title: str) -> dict[str, object]:
    """A second y axis on the right, from zero, for a second unit on the same time line."""
    return {
        "title": title,
        "overlaying": "y",
        "side": "right",
        "showgrid": False,
        "rangemode": "tozero",
    }


def style_figure(fig: go.Figure, **extra: object) -> None:
    axis = {"gridcolor": "#e6e9ed", "zerolinecolor": "#c9ced4", "linecolor": "#d9dee4"}
    fig.update_layout(
        template=go.layout.Template(),
        font={"family": "system-ui, sans-serif", "size": 12, "color": "#1d2733"},
        paper_bgcolor="#fff",
        plot_bgcolor="#fff",
        margin={"l": 60, "r": 80 if "yaxis2" in extra else 20, "t": 30, "b": 50},
        legend={"orientation": "h", "y": 1.08, "x": 0},
        colorway=["#0b5cad", "#d9480f", "#2b8a3e", "#862e9c", "#868e96"],
        **extra,
    )
    fig.update_xaxes(**axis)
    fig.update_yaxes(**axis)


def screen(values: np.ndarray) -> np.ndarray:
    """A plotted column as float32: its JSON (base64, 4 bytes a value) is half of float64's,
    and 7 significant digits are far finer than a pixel (0.1 ms over a 1,755 s run)."""
    return np.asarray(values, dtype=np.float32)


# Characters that could end a <script> data block early or open a comment in it, escaped in
# the JSON as django.utils.html.json_script does.
_JSON_SCRIPT_ESCAPES = {ord("<"): "\\u003C", ord(">"): "\\u003E", ord("&"): "\\u0026"}


def figure_html(fig: go.Figure, div_id: str, height: int = CHART_HEIGHT_PX) -> str:
    """The figure's div and its JSON as a data block, which static/js/charts.js draws: no
    inline script, which the Content-Security-Policy refuses (portal/security.py)."""
    fig.update_layout(height=height)
    spec = fig.to_json().translate(_JSON_SCRIPT_ESCAPES)
    # The div has the chart's height before it is drawn (static/js/charts.js draws it when it
    # nears the viewport): the page does not jump, and charts below the fold stay below it.
    return format_html(
        '<div id="{}" class="plotly-graph-div" style="height:{}px"></div>'
        '<script type="application/json" data-plotly-for="{}">{}</script>',
        div_id,
        height,
        div_id,
        mark_safe(spec),  # JSON with <, > and & escaped above: inert inside the block
    )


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
    """The estimate after RT (`estimate_xy`, (N, 2) m, at the scored instants `t`) over the
    poseGT line `gt_line` (x, y in m, already thinned); `pose_source` is the source's name."""
    t, xy = arrays["t"], arrays["estimate_xy"]
    ex, ey = with_breaks(path_extremes(t, xy), gap_breaks(t), xy[:, 0], xy[:, 1])
    fig = go.Figure()
    fig.add_trace(
        go.Scatter(
            x=screen(gt_line[0]),
            y=screen(gt_line[1]),
            mode="lines",
            name=f"poseGT {pose_source} v{pose_number}",
            line={"color": "#adb5bd", "width": 4},
        )
    )
    fig.add_trace(
        go.Scatter(
            x=screen(ex),
            y=screen(ey),
            mode="lines",
            name="estimate after RT",
            line={"color": "#0b5cad", "width": 1.5},
        )
    )
    style_figure(fig, xaxis_title="x (m, GT frame)", yaxis_title="y (m)")
    fig.update_yaxes(scaleanchor="x", scaleratio=1)
    return Chart(
        f"Trajectory over the poseGT {pose_source}, after RT",
        figure_html(fig, div_id, height=520),
        "the estimate is drawn at the poseGT timestamps it was scored at",
        thinned=True,
    )


def ate_chart(arrays: dict[str, np.ndarray], *, div_id: str, against: str = "") -> Chart:
    """d_j (m) and, when stored, the orientation error (rad) over the scored instants `t`
    (s), each thinned to its own pixel columns' extremes and broken at the poseGT's gaps."""
    t = arrays["t"]
    breaks = gap_breaks(t)
    fig = go.Figure()
    x, y = with_breaks(column_extremes(t, arrays["errors"]), breaks, t - t[0], arrays["errors"])
    fig.add_trace(go.Scatter(x=screen(x), y=screen(y), mode="lines", name="d_j (m)"))
    rotation = arrays.get("rotation_errors")
    if rotation is not None:
        x, y = with_breaks(column_extremes(t, rotation), breaks, t - t[0], rotation)
        fig.add_trace(
            go.Scatter(
                x=screen(x),
                y=screen(y),
                mode="lines",
                yaxis="y2",
                name="orientation error (rad)",
                line={"width": 1},
            )
        )
    style_figure(
        fig,
        xaxis_title=f"time (s after {t[0]:.6f})",
        yaxis_title="translation error (m)",
        yaxis_rangemode="tozero",
        yaxis2=right_axis("orientation error (rad)"),
    )
    title = f"ATE error over time, against {against}" if against else "ATE error over time"
    return Chart(title, figure_html(fig, div_id), thinned=True)


def rpe_chart(arrays: dict[str, np.ndarray], *, div_id: str) -> Chart:
    """Each relation's translational (m) and rotational (rad) error at its t1 (s), as markers
    thinned to each pixel column's extremes."""
    t1 = arrays["t1"]
    start = float(np.min(t1)) if len(t1) else 0.0
    fig = go.Figure()
    for column, name, axis, marker in (
        ("translation_errors", "translational ||e.xy|| (m)", "y", {"size": 4}),
        ("rotation_errors", "rotational |e.theta| (rad)", "y2", {"size": 4, "symbol": "x"}),
    ):
        keep = column_extremes(t1, arrays[column])
        fig.add_trace(
            go.Scatter(
                x=screen(t1[keep] - start),
                y=screen(arrays[column][keep]),
                mode="markers",
                yaxis=axis,
                name=name,
                marker=marker,
            )
        )
    style_figure(
        fig,
        xaxis_title=f"t1 of the relation (s after {start:.6f})",
        yaxis_title="translational error (m)",
        yaxis_rangemode="tozero",
        yaxis2=right_axis("rotational error (rad)"),
    )
    return Chart("RPE errors per relation", figure_html(fig, div_id), thinned=True)


def me_chart(arrays: dict[str, np.ndarray], *, div_id: str) -> Chart:
    values = arrays["normalized"]
    counts, edges = np.histogram(values, bins=min(60, max(10, int(np.sqrt(len(values))))))
    fig = go.Figure(
        go.Bar(
            x=(edges[:-1] + edges[1:]) / 2,
            y=counts,
            width=np.diff(edges),
            name="pairs",
            marker={"color": "#0b5cad"},
        )
    )
    style_figure(
        fig,
        xaxis_title="normalized difference (D − Dᴳᵀ)/Dᴳᵀ",
        yaxis_title="pairs",
        bargap=0.02,
        showlegend=False,
    )
    return Chart("ME: normalized distance differences", figure_html(fig, div_id))


def map_figure(
    features: Landmarks,
    corners: Landmarks,
    associations: Associations,
    rt: RT,
    *,
    div_id: str,
    corners_label: str = "mappingGT corners",
) -> str:
    """Features moved into the GT frame with `rt`, over the mappingGT corners, with a line per
    association (those naming ids both files have; the others are left out)."""
    known = np.isin(associations.gt_ids, corners.ids) & np.isin(associations.rec_ids, features.ids)
    usable = Associations(gt_ids=associations.gt_ids[known], rec_ids=associations.rec_ids[known])
    feature_xy, corner_xy = associated_points(features, corners, usable)
    moved = rt.apply_points(features.xy)
    ends = rt.apply_points(feature_xy)
    gap = np.full(len(ends), np.nan)
    line_x = np.column_stack([ends[:, 0], corner_xy[:, 0], gap]).ravel()
    line_y = np.column_stack([ends[:, 1], corner_xy[:, 1], gap]).ravel()
    fig = go.Figure()
    fig.add_trace(
        go.Scatter(
            x=line_x,
            y=line_y,
            mode="lines",
            name="associations",
            line={"color": "#d9480f", "width": 1},
            hoverinfo="skip",
        )
    )
    fig.add_trace(
        go.Scatter(
            x=corners.xy[:, 0],
            y=corners.xy[:, 1],
            mode="markers",
            name=corners_label,
            text=_id_text(corners.ids),
            hovertemplate="corner %{text}<br>%{x:.3f}, %{y:.3f}<extra></extra>",
            marker={"color": "#495057", "size": 10, "symbol": "square-open"},
        )
    )
    fig.add_trace(
        go.Scatter(
            x=moved[:, 0],
            y=moved[:, 1],
            mode="markers",
            name="BS features after RT",
            text=_id_text(features.ids),
            hovertemplate="feature %{text}<br>%{x:.3f}, %{y:.3f}<extra></extra>",
            marker={"color": "#0b5cad", "size": 5},
        )
    )
    style_figure(fig, xaxis_title="x (m, GT frame)", yaxis_title="y (m)")
    fig.update_yaxes(scaleanchor="x", scaleratio=1)
    return figure_html(fig, div_id, height=520)


def _id_text(ids: np.ndarray) -> list[str]:
    # Ids are the submitter's tokens, and plotly reads a few HTML tags in hover text.
    return [html.escape(str(token)) for token in ids.tolist()]


def sle_chart(arrays: dict[str, np.ndarray], *, div_id: str) -> Chart:
    run = np.asarray(arrays["run"], dtype=np.int64)
    keep = every(len(run))
    count = int(run.max()) + 1 if len(run) else 0
    labels = np.array([f"run {i}" for i in range(1, count + 1)])
    fig = go.Figure(
        go.Box(
            x=labels[run[keep]],
            y=arrays["errors"][keep],
            name="translation (m)",
            boxpoints=False,
            marker={"color": "#0b5cad"},
        )
    )
    style_figure(
        fig, xaxis_title="localization run", yaxis_title="translation error (m)", showlegend=False
    )
    return Chart("SLE error per run", figure_html(fig, div_id))


def rec_chart(arrays: dict[str, np.ndarray], *, div_id: str) -> Chart:
    """The running time (s) against dataset time `t` (s), and its fit when stored, each
    thinned to its pixel columns' extremes."""
    t = arrays["t"]
    fig = go.Figure()
    lines = [("running_time", "running time", {})]
    if "fitted" in arrays:
        lines.append(("fitted", "fitted a·t^b", {"dash": "dash"}))
    for column, name, line in lines:
        keep = column_extremes(t, arrays[column])
        fig.add_trace(
            go.Scatter(
                x=screen(t[keep]),
                y=screen(arrays[column][keep]),
                mode="lines",
                name=name,
                line=line,
            )
        )
    end = float(t[-1]) if len(t) else 1.0
    fig.add_trace(
        go.Scatter(
            x=[0.0, end],
            y=[0.0, end],
            mode="lines",
            name="real time (y = t)",
            line={"color": "#868e96", "dash": "dot"},
        )
    )
    style_figure(
        fig, xaxis_title="dataset time (s from the dataset's start)", yaxis_title="running time (s)"
    )
    return Chart("REC: running time against dataset time", figure_html(fig, div_id), thinned=True)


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
# The comparison per BP instance: one line per chosen BS


class ComparedLine(Protocol):
    """One chosen BS on the comparison page, as its charts need it."""

    name: str  # its legend entry, with &, < and > escaped (plotly.js reads a few tags)
    color: str
    arrays: Mapping[str, np.ndarray]  # its ATE's: t, estimate_xy, ground_truth_xy, errors
    pose_key: object  # the poseGT version it was scored against: one grey line per version
    pose_label: str  # that line's legend entry


def _compared_xy(t: np.ndarray, xy: np.ndarray, **trace: object) -> go.Scatter:
    """A path of the comparison page: (N,) s and (N, 2) m, thinned, broken at time gaps."""
    keep = every(len(t), MAX_COMPARE_POINTS)
    _, x, y = break_gaps(t[keep], xy[keep, 0], xy[keep, 1])
    return go.Scatter(x=x, y=y, mode="lines", **trace)


def trajectory_figure(compared: Sequence[ComparedLine]) -> go.Figure:
    """The chosen BSs' trajectories (after RT, at the poseGT instants they were scored at)
    over the poseGT: one line per poseGT version involved, then one per BS."""
    fig = go.Figure()
    drawn: set[object] = set()
    with_arrays = [c for c in compared if "estimate_xy" in c.arrays]
    # The poseGT line: from the BS scored over most of it, per poseGT version.
    for item in sorted(with_arrays, key=lambda c: -len(c.arrays["t"])):
        key = item.pose_key
        if key in drawn or "ground_truth_xy" not in item.arrays:
            continue
        drawn.add(key)
        line = {"color": "#adb5bd", "width": 4}
        fig.add_trace(
            _compared_xy(item.arrays["t"], item.arrays["ground_truth_xy"],
                         name=item.pose_label, line=line, meta="poseGT")
        )  # fmt: skip
    for item in with_arrays:
        line = {"color": item.color, "width": 1.5}
        fig.add_trace(
            _compared_xy(item.arrays["t"], item.arrays["estimate_xy"],
                         name=item.name, line=line, meta="bs")
        )  # fmt: skip
    style_figure(fig, xaxis_title="x (m, GT frame)", yaxis_title="y (m)")
    fig.update_yaxes(scaleanchor="x", scaleratio=1)
    return fig


def error_figure(compared: Sequence[ComparedLine]) -> go.Figure:
    """ATE d_j over time of each chosen BS, on a common time axis."""
    fig = go.Figure()
    with_arrays = [c for c in compared if "errors" in c.arrays and len(c.arrays["t"])]
    origin = min((float(c.arrays["t"][0]) for c in with_arrays), default=0.0)
    for item in with_arrays:
        t, errors = item.arrays["t"], item.arrays["errors"]
        keep = every(len(t), MAX_COMPARE_POINTS)
        x, y = break_gaps(t[keep] - origin, errors[keep])
        fig.add_trace(
            go.Scatter(
                x=x,
                y=y,
                mode="lines",
                name=item.name,
                line={"color": item.color, "width": 1.2},
                meta="bs",
            )
        )
    style_figure(
        fig,
        xaxis_title=f"time (s after {origin:.6f})",
        yaxis_title="ATE translation error d_j (m)",
        yaxis_rangemode="tozero",
    )
    return fig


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
