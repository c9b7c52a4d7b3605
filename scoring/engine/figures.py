"""The measures' charts as plotly figures: arrays in, figures out, no Django, no file.

The portal's pages (`scoring.charts` wraps each figure in its page's HTML) and the command
line's `--plot` (`scoring.engine.plotfile` writes them into one offline HTML file or static
images) draw the same figures from here. plotly is the `plot` extra of the engine
(`pip install 'rawseeds-scoring[plot]'`): the rest of the engine never imports this module, and
the command line imports it only when `--plot` is given.

The arrays are the ones the portal stores with a score (`scoring.engine.outputs`): ATE's `t`,
`errors`, `estimate_xy`, `ground_truth_xy`, `rotation_errors`; RPE's `t1`, `translation_errors`,
`rotation_errors`; ME's `normalized`; SLE's `errors`, `run`; REC's `t`, `running_time`, `fitted`.
"""

from __future__ import annotations

import html
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

import numpy as np
import plotly.graph_objects as go

from scoring.engine.align import RT, associated_points
from scoring.engine.data import Associations, Landmarks
from scoring.engine.thinning import column_extremes, gap_breaks, path_extremes, with_breaks

# A line thinned by a stride (numpy slicing) keeps at most MAX_POINTS points (SLE's boxes).
# On the comparison page, where up to MAX_COMPARE lines share a chart, each line keeps at most
# MAX_COMPARE_POINTS (the gaps' breaks aside): the extremes of x and y of each of
# COMPARE_COLUMNS time columns for a path, of each of twice as many for an error line.
MAX_POINTS = 5_000
MAX_COMPARE_POINTS = 3_000
COMPARE_COLUMNS = MAX_COMPARE_POINTS // 4
CHART_HEIGHT_PX = 380
MAP_HEIGHT_PX = 520


@dataclass(frozen=True)
class Drawn:
    """One chart: its title, its plotly figure, a note under it, its height (px), and a short
    name (`slug`) for the file of a static image."""

    title: str
    figure: go.Figure
    slug: str
    note: str = ""
    height: int = CHART_HEIGHT_PX
    thinned: bool = False  # its lines keep each pixel column's extremes only (thinning.py)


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


def pose_line(t: np.ndarray, xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """x, y (m) of a poseGT (t: (N,) s, xy: (N, 2) m), thinned to the extremes of x and y of
    each pixel column of time (`thinning.path_extremes`) and broken at its gaps."""
    return with_breaks(path_extremes(t, xy), gap_breaks(t), xy[:, 0], xy[:, 1])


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


# Characters that could end a <script> block early or open a comment in it, escaped in the
# JSON as django.utils.html.json_script does.
def screen(values: np.ndarray) -> np.ndarray:
    """A plotted column as float32: its JSON (base64, 4 bytes a value) is half of float64's,
    and 7 significant digits are far finer than a pixel (0.1 ms over a 1,755 s run)."""
    return np.asarray(values, dtype=np.float32)


_JSON_SCRIPT_ESCAPES = {ord("<"): "\\u003C", ord(">"): "\\u003E", ord("&"): "\\u0026"}


def figure_json(fig: go.Figure, height: int) -> str:
    """The figure as JSON at `height` px, inert inside an HTML <script> block."""
    fig.update_layout(height=height)
    return fig.to_json().translate(_JSON_SCRIPT_ESCAPES)


# --------------------------------------------------------------------------------------------
# One score's charts (the BS page; `rawseeds-score … --plot`)


def trajectory_drawn(
    arrays: Mapping[str, np.ndarray],
    gt_line: tuple[np.ndarray, np.ndarray],
    *,
    gt_name: str,
    gt_label: str,
) -> Drawn:
    """The estimate after RT (`estimate_xy`, (N, 2) m, at the scored instants `t`) over the
    poseGT line `gt_line` (x, y in m, already thinned: `pose_line`); `gt_name` names the
    poseGT in the title, `gt_label` in the legend. The estimate keeps the extremes of x and y
    of each pixel column of time (`thinning.path_extremes`), broken at the poseGT's gaps."""
    t, xy = arrays["t"], arrays["estimate_xy"]
    ex, ey = with_breaks(path_extremes(t, xy), gap_breaks(t), xy[:, 0], xy[:, 1])
    fig = go.Figure()
    gt_style = {"color": "#adb5bd", "width": 4}
    gx, gy = gt_line
    fig.add_trace(
        go.Scatter(x=screen(gx), y=screen(gy), mode="lines", name=gt_label, line=gt_style)
    )
    est_style = {"color": "#0b5cad", "width": 1.5}
    fig.add_trace(
        go.Scatter(
            x=screen(ex), y=screen(ey), mode="lines", name="estimate after RT", line=est_style
        )
    )
    style_figure(fig, xaxis_title="x (m, GT frame)", yaxis_title="y (m)")
    fig.update_yaxes(scaleanchor="x", scaleratio=1)
    return Drawn(
        f"Trajectory over the poseGT {gt_name}, after RT",
        fig,
        "trajectory",
        "the estimate is drawn at the poseGT timestamps it was scored at",
        MAP_HEIGHT_PX,
        thinned=True,
    )


def ate_drawn(arrays: Mapping[str, np.ndarray], *, against: str = "") -> Drawn:
    """ATE's d_j (m) and, where the poseGT has orientation, its orientation error (rad) over
    time (s after the first scored instant), each thinned to its own pixel columns' extremes
    and broken at the poseGT's gaps."""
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
    return Drawn(title, fig, "ate-errors", thinned=True)


def rpe_drawn(arrays: Mapping[str, np.ndarray]) -> Drawn:
    """RPE's translational (m) and rotational (rad) error of each relation, at its t1, as
    markers thinned to each pixel column's extremes."""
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
    return Drawn("RPE errors per relation", fig, "rpe-errors", thinned=True)


def me_drawn(arrays: Mapping[str, np.ndarray]) -> Drawn:
    """The histogram of ME's normalized distance differences (no unit)."""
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
    return Drawn("ME: normalized distance differences", fig, "me-histogram")


def map_drawn(
    features: Landmarks,
    corners: Landmarks,
    associations: Associations,
    rt: RT,
    *,
    corners_label: str = "mappingGT corners",
    note: str = "",
) -> Drawn:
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
    fig.add_trace(_points(corners, corners_label, "corner", marker=_CORNER_MARK))
    fig.add_trace(_points(features, "BS features after RT", "feature", xy=moved))
    style_figure(fig, xaxis_title="x (m, GT frame)", yaxis_title="y (m)")
    fig.update_yaxes(scaleanchor="x", scaleratio=1)
    return Drawn("Map: features over the mappingGT corners", fig, "map", note, MAP_HEIGHT_PX)


_CORNER_MARK = {"color": "#495057", "size": 10, "symbol": "square-open"}


def _points(
    marks: Landmarks,
    name: str,
    what: str,
    *,
    xy: np.ndarray | None = None,
    marker: dict[str, object] | None = None,
) -> go.Scatter:
    xy = marks.xy if xy is None else xy
    return go.Scatter(
        x=xy[:, 0],
        y=xy[:, 1],
        mode="markers",
        name=name,
        text=id_text(marks.ids),
        hovertemplate=f"{what} %{{text}}<br>%{{x:.3f}}, %{{y:.3f}}<extra></extra>",
        marker=marker or {"color": "#0b5cad", "size": 5},
    )


def id_text(ids: np.ndarray) -> list[str]:
    # Ids are the submitter's tokens, and plotly reads a few HTML tags in hover text.
    return [html.escape(str(token)) for token in ids.tolist()]


def sle_drawn(arrays: Mapping[str, np.ndarray]) -> Drawn:
    """SLE's translation errors (m) of each localization run, as a box per run."""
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
    return Drawn("SLE error per run", fig, "sle-runs")


def rec_drawn(arrays: Mapping[str, np.ndarray]) -> Drawn:
    """REC's running time (s) against dataset time (s), its fitted a·t^b and real time, each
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
    return Drawn("REC: running time against dataset time", fig, "rec-curve", thinned=True)


# --------------------------------------------------------------------------------------------
# Several results on one chart (the comparison per BP instance; `rawseeds-score compare`)


# One colour per compared result (the portal compares MAX_COMPARE BSs), the poseGT in grey.
COMPARE_PALETTE = (
    "#0b5cad",
    "#d9480f",
    "#2b8a3e",
    "#862e9c",
    "#c2255c",
    "#1098ad",
    "#e67700",
    "#5c940d",
)


class ComparedLine(Protocol):
    """One compared result, as its charts need it."""

    name: str  # its legend entry, with &, < and > escaped (plotly.js reads a few tags)
    color: str
    arrays: Mapping[str, np.ndarray]  # its ATE's: t, estimate_xy, ground_truth_xy, errors
    pose_key: object  # the poseGT version it was scored against: one grey line per version
    pose_label: str  # that line's legend entry


def _compared_xy(t: np.ndarray, xy: np.ndarray, **trace: object) -> go.Scatter:
    """A path of the comparison: (N,) s and (N, 2) m, keeping the extremes of x and y of each
    time column (`thinning.path_extremes`: no excursion disappears), broken at time gaps."""
    keep = path_extremes(t, xy, COMPARE_COLUMNS)
    x, y = with_breaks(keep, gap_breaks(t), xy[:, 0], xy[:, 1])
    return go.Scatter(x=screen(x), y=screen(y), mode="lines", **trace)


def trajectory_figure(compared: Sequence[ComparedLine]) -> go.Figure:
    """The compared trajectories (after RT, at the poseGT instants they were scored at)
    over the poseGT: one line per poseGT version involved, then one per result."""
    fig = go.Figure()
    drawn: set[object] = set()
    with_arrays = [c for c in compared if "estimate_xy" in c.arrays]
    # The poseGT line: from the result scored over most of it, per poseGT version.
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
    """ATE d_j (m) over time of each compared result, on a common time axis (s), each line
    keeping the lowest and highest d_j of each of its time columns (no spike disappears),
    broken at its gaps."""
    fig = go.Figure()
    with_arrays = [c for c in compared if "errors" in c.arrays and len(c.arrays["t"])]
    origin = min((float(c.arrays["t"][0]) for c in with_arrays), default=0.0)
    for item in with_arrays:
        t, errors = item.arrays["t"], item.arrays["errors"]
        keep = column_extremes(t, errors, MAX_COMPARE_POINTS // 2)
        x, y = with_breaks(keep, gap_breaks(t), t - origin, errors)
        fig.add_trace(
            go.Scatter(
                x=screen(x),
                y=screen(y),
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
