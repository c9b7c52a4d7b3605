"""`--plot FILE`: the charts of the BS page written to one file that opens offline.

`FILE.html` is one self-contained page: plotly.js inlined (no CDN, no network), each chart
with its title and note, and the printed JSON. `FILE.png`, `.svg` or `.pdf` are static images,
one per chart (`FILE-<chart>.png` when there are several, as evo's `--save_plot` names them),
written through plotly's static-image backend, kaleido, which is not a requirement: without it
the command says so and exits 2 before scoring anything.

plotly itself is the engine's `plot` extra (`pip install 'rawseeds-scoring[plot]'`); this module
imports it (and `scoring.engine.figures`) only when a plot is written.
"""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

from scoring.engine.errors import ScoringError
from scoring.engine.outputs import MeasureOutput

if TYPE_CHECKING:
    from scoring.engine.figures import Drawn

HTML_SUFFIXES = (".html", ".htm")
IMAGE_SUFFIXES = (".png", ".svg", ".pdf")
PLOT_EXTRA = "pip install 'rawseeds-scoring[plot]'"
IMAGE_WIDTH_PX = 1200


class PlotError(ScoringError):
    """A plot that cannot be written: its file's name, and why (exit 2, like bad input)."""


def check_plot_target(path: str) -> None:
    """Refuse, before any scoring, a plot that could not be written: an unknown suffix, no
    plotly, or no static-image backend for an image."""
    suffix = Path(path).suffix.lower()
    if suffix not in HTML_SUFFIXES + IMAGE_SUFFIXES:
        known = ", ".join(HTML_SUFFIXES + IMAGE_SUFFIXES)
        raise PlotError(f"--plot writes {known}; got {suffix or 'no suffix'}", file=path)
    try:
        import plotly  # noqa: F401  (only whether it is there)
    except ImportError:
        raise PlotError(f"--plot needs plotly, the engine's plot extra: {PLOT_EXTRA}") from None
    if suffix in IMAGE_SUFFIXES and not _has_kaleido():
        raise PlotError(
            f"--plot {suffix} needs a static-image backend, which is not installed: "
            "pip install kaleido (or write --plot FILE.html, which needs none)",
            file=path,
        )


def _has_kaleido() -> bool:
    try:
        import kaleido  # noqa: F401  (plotly's static-image backend, an optional install)
    except ImportError:
        return False
    return True


def drawn_for(outputs: Sequence[MeasureOutput]) -> list[Drawn]:
    """The BS page's charts of each measure, in the order the measures were scored."""
    from scoring.engine import figures

    drawn: list[Drawn] = []
    for output in outputs:
        arrays, context = output.arrays, output.context
        if output.measure == "ate":
            if "gt_xy" in context:
                line = figures.pose_line(context["gt_t"], context["gt_xy"])
                name = str(context["gt_name"])
                drawn.append(figures.trajectory_drawn(arrays, line, gt_name=name, gt_label=name))
            drawn.append(figures.ate_drawn(arrays, against=str(context.get("gt_name", ""))))
        elif output.measure == "rpe":
            drawn.append(figures.rpe_drawn(arrays))
        elif output.measure == "me":
            drawn.append(figures.me_drawn(arrays))
            if "rt" in context:
                drawn.append(_map(context))
        elif output.measure == "sle":
            drawn.append(figures.sle_drawn(arrays))
        elif output.measure == "rec":
            drawn.append(figures.rec_drawn(arrays))
    return drawn


def _map(context: Mapping[str, object]) -> Drawn:
    from scoring.engine import figures

    note = "features moved with an RT fitted to the corners through the associations"
    return figures.map_drawn(
        context["features"],
        context["corners"],
        context["associations"],
        context["rt"],
        note=note,
    )


def write_plot(
    path: str,
    drawn: Sequence[Drawn],
    *,
    title: str,
    printed: Mapping[str, object],
    subtitle: str = "the charts of the portal's BS page",
) -> list[Path]:
    """Write the charts to `path` (HTML page or static images); the files written."""
    target = Path(path)
    try:
        if target.suffix.lower() in HTML_SUFFIXES:
            page = _page(drawn, title=title, subtitle=subtitle, printed=printed)
            target.write_text(page, encoding="utf-8")
            return [target]
        return _images(target, drawn)
    except OSError as error:
        raise PlotError(f"cannot write: {error.strerror}", file=path) from None


def _images(target: Path, drawn: Sequence[Drawn]) -> list[Path]:
    written = []
    for item in drawn:
        name = target if len(drawn) == 1 else target.with_stem(f"{target.stem}-{item.slug}")
        try:
            item.figure.write_image(str(name), width=IMAGE_WIDTH_PX, height=item.height)
        except OSError:
            raise
        except Exception as error:  # the backend's own failures (no browser, a crash): its words
            raise PlotError(f"the static-image backend failed: {error}", file=str(name)) from None
        written.append(name)
    return written


_STYLE = """
body{margin:0;font:14px/1.45 system-ui,sans-serif;color:#1d2733;background:#f5f7f9}
header,main{max-width:1200px;margin:0 auto;padding:12px 16px}
h1{font-size:20px;margin:8px 0 2px}h2{font-size:16px;margin:0 0 6px}
header p{margin:0;color:#5b6673}
section{background:#fff;border:1px solid #d9dee4;border-radius:6px;padding:12px;margin:0 0 14px}
.note{color:#5b6673;margin:6px 0 0;font-size:13px}
pre{overflow:auto;font-size:12px;background:#f5f7f9;padding:8px;margin:0}
"""
_DRAW = """
for (const [id, figure] of Object.entries(JSON.parse(
    document.getElementById("figures").textContent))) {
  Plotly.newPlot(id, figure.data, figure.layout || {}, {displaylogo: false, responsive: true});
}
"""


def _page(
    drawn: Sequence[Drawn], *, title: str, subtitle: str, printed: Mapping[str, object]
) -> str:
    """One HTML page: the charts (their JSON in a data block, drawn by the inlined plotly.js)
    and the printed figures."""
    import html  # lazily: `rawseeds-score ate` imports this module

    from plotly.offline import get_plotlyjs

    from scoring.engine import figures

    sections, specs = [], []
    for index, item in enumerate(drawn, start=1):
        div = f"chart-{index}-{item.slug}"
        note = f'<p class="note">{html.escape(item.note)}</p>' if item.note else ""
        sections.append(
            f'<section><h2>{html.escape(item.title)}</h2><div id="{div}" '
            f'class="plotly-graph-div"></div>{note}</section>'
        )
        specs.append(f"{json.dumps(div)}:{figures.figure_json(item.figure, item.height)}")
    figures_text = html.escape(json.dumps(printed, indent=2, default=str))
    return (
        '<!doctype html>\n<html lang="en"><head><meta charset="utf-8">'
        '<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{html.escape(title)}</title><style>{_STYLE}</style>"
        f"<script>{get_plotlyjs()}</script></head><body>"
        f"<header><h1>{html.escape(title)}</h1>"
        f"<p>written offline by the RAWSEEDS scoring engine: {html.escape(subtitle)}</p>"
        "</header><main>"
        + "".join(sections)
        + f"<section><h2>Figures</h2><pre>{figures_text}</pre></section></main>"
        + f'<script type="application/json" id="figures">{{{",".join(specs)}}}</script>'
        + f"<script>{_DRAW}</script></body></html>\n"
    )
