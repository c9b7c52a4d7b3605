"""The BS page's charts (scoring/charts.py) as the browser receives them: thinned to screen
resolution with every spike kept, float32 columns, and only trace types the vendored plotly.js
bundle holds (static/vendor/plotly/)."""

from __future__ import annotations

import base64
import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from scoring import charts
from scoring.engine.thinning import SCREEN_COLUMNS

ROOT = Path(__file__).resolve().parents[2]
N = 100_000  # a long run: 100,000 scored instants at 50 Hz


def _figure(chart: charts.Chart | str) -> dict:
    html = chart if isinstance(chart, str) else chart.html
    spec = html.split('data-plotly-for="', 1)[1].split(">", 1)[1].rsplit("</script>", 1)[0]
    return json.loads(spec)


def _values(column: object) -> np.ndarray:
    if isinstance(column, dict):
        return np.frombuffer(base64.b64decode(column["bdata"]), dtype=column["dtype"])
    return np.asarray(column, dtype=float)


def _json(figure) -> str:
    return figure.to_json()


def _run() -> dict[str, np.ndarray]:
    t = 1235603336.0 + np.arange(N) / 50.0
    rng = np.random.default_rng(7)
    errors = np.abs(rng.normal(0.05, 0.01, N))
    errors[61_234] = 3.0  # one spike, one sample wide
    angle = np.linspace(0, 4 * np.pi, N)
    return {
        "t": t,
        "errors": errors,
        "rotation_errors": np.abs(rng.normal(0.01, 0.002, N)),
        "estimate_xy": np.column_stack([40 * np.cos(angle), 25 * np.sin(angle)]),
        "t1": t,
        "translation_errors": errors,
        "running_time": np.cumsum(np.full(N, 0.004)),
    }


def test_the_ate_chart_keeps_its_spike_within_two_points_per_pixel_column():
    arrays = _run()
    figure = _figure(charts.ate_chart(arrays, div_id="ate"))
    for trace in figure["data"]:
        assert trace["x"]["dtype"] == "f4" and trace["y"]["dtype"] == "f4"
        x = _values(trace["x"])
        assert len(x) <= 2 * SCREEN_COLUMNS and np.all(np.diff(x[~np.isnan(x)]) >= 0)
    errors = _values(figure["data"][0]["y"])
    assert errors.max() == np.float32(3.0)  # the one-sample spike survives thinning
    assert errors.min() == np.float32(arrays["errors"].min())


def test_the_trajectory_and_rpe_and_rec_charts_are_thinned_too():
    arrays = _run()
    line = (arrays["estimate_xy"][:, 0], arrays["estimate_xy"][:, 1])
    trajectory = _figure(
        charts.trajectory_chart(arrays, line, pose_source="GT", pose_number=1, div_id="tr")
    )
    estimate = trajectory["data"][1]
    assert len(_values(estimate["x"])) <= 4 * SCREEN_COLUMNS
    assert _values(estimate["x"]).max() == np.float32(40.0)  # the path's far end is kept
    rpe = _figure(charts.rpe_chart(arrays, div_id="rpe"))
    assert all(len(_values(trace["x"])) <= 2 * SCREEN_COLUMNS for trace in rpe["data"])
    assert _values(rpe["data"][0]["y"]).max() == np.float32(3.0)
    rec = _figure(charts.rec_chart({"t": arrays["t"], "running_time": arrays["running_time"]},
                                   div_id="rec"))  # fmt: skip
    assert len(_values(rec["data"][0]["x"])) <= 2 * SCREEN_COLUMNS


def test_the_page_announces_the_charts_height_before_drawing():
    html = charts.ate_chart(_run(), div_id="ate").html
    assert (
        f'<div id="ate" class="plotly-graph-div" style="height:{charts.CHART_HEIGHT_PX}px">' in html
    )


def test_every_trace_type_drawn_is_in_the_vendored_bundle():
    arrays = _run()
    line = (arrays["estimate_xy"][:, 0], arrays["estimate_xy"][:, 1])
    drawn = [
        charts.ate_chart(arrays, div_id="a"),
        charts.trajectory_chart(arrays, line, pose_source="GT", pose_number=1, div_id="b"),
        charts.rpe_chart(arrays, div_id="c"),
        charts.rec_chart({"t": arrays["t"], "running_time": arrays["running_time"]}, div_id="d"),
        charts.me_chart({"normalized": np.linspace(-0.1, 0.1, 500)}, div_id="e"),
        charts.sle_chart({"run": np.repeat(np.arange(3), 10), "errors": np.ones(30)}, div_id="f"),
    ]
    types = {trace.get("type", "scatter") for chart in drawn for trace in _figure(chart)["data"]}
    assert types <= charts.PLOTLY_TRACE_TYPES
    entry = (ROOT / "static" / "vendor" / "plotly" / "entry.js").read_text()
    registered = {"scatter"} | {
        kind for kind in ("bar", "box") if f"plotly.js/lib/{kind}'" in entry
    }
    assert charts.PLOTLY_TRACE_TYPES == registered
    bundle = ROOT / "static" / charts.PLOTLY_BUNDLE
    assert bundle.read_bytes()[:200].startswith(b"/*! plotly.js v4.1.1")


@dataclass
class _Line:
    """One compared BS as the comparison page's figures read it (figures.ComparedLine)."""

    name: str
    color: str
    arrays: dict[str, np.ndarray]
    pose_key: object = 1
    pose_label: str = "poseGT"


def test_the_comparison_keeps_each_bs_s_spike_within_its_bound():
    arrays = _run()
    xy = arrays["estimate_xy"].copy()
    xy[40_001] = (95.0, -70.0)  # the estimate jumps away for one instant
    errors = arrays["errors"].copy()
    errors[50_001] = 4.0  # the stride of 34 used before kept none of the three spikes
    truth = arrays["estimate_xy"]
    reversed_errors = arrays["errors"][::-1].copy()
    common = {**arrays, "estimate_xy": xy, "ground_truth_xy": truth}
    lines = [
        _Line("#1", "#000", {**common, "errors": errors}),
        _Line("#2", "#111", {**common, "errors": reversed_errors}),
    ]
    trajectory = json.loads(_json(charts.trajectory_figure(lines)))
    errors = json.loads(_json(charts.error_figure(lines)))
    for trace in trajectory["data"] + errors["data"]:
        assert len(_values(trace["x"])) <= charts.MAX_COMPARE_POINTS
    estimate = trajectory["data"][1]
    assert _values(estimate["x"]).max() == np.float32(95.0)
    assert _values(estimate["y"]).min() == np.float32(-70.0)
    assert _values(errors["data"][0]["y"]).max() == np.float32(4.0)
    assert _values(errors["data"][1]["y"]).max() == np.float32(3.0)  # at N - 1 - 61,234
