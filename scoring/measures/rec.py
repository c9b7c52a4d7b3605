"""REC, the Rough Estimate of Complexity (D4.1): the BS's running times against dataset time,
fitted by running_time ≈ a·t^b; its figure is the real-time factor, its shape the text beside
it. Its D4.1 vector is its summary: total running time, real-time factor, growth exponent,
shape."""

from __future__ import annotations

from functools import partial

from catalog.models import Measure
from scoring.charts import Chart, rec_chart
from scoring.engine.outputs import rec_arrays
from scoring.engine.rec import rec
from scoring.material import Material
from scoring.measures.base import ChartInput, CsvColumn, MeasureColumn, MeasureSpec
from scoring.measures.run import Computed, MeasureRun
from submissions.models import Item


def score(run: MeasureRun) -> None:
    if not run.material.has(Item.REC):
        return  # informative for an offline BP (mapping), which may come without it
    run.store(Measure.REC, "", [], compute=partial(_compute, run.material))


def _compute(material: Material) -> Computed:
    result = rec(material.rec)
    return result.summary(), rec_arrays(result)


def figures(summary: dict) -> dict[str, object]:
    return {"rec_realtime_factor": summary["realtime_factor"], "rec_shape": summary["shape"]}


def vectors(summary: dict) -> dict[str, object]:
    return {
        "rec": [
            summary["total_s"],
            summary["realtime_factor"],
            summary["growth_exponent"],
            summary["shape"],
        ]
    }


def charts(chart_input: ChartInput) -> list[Chart]:
    return [rec_chart(chart_input.arrays, div_id=f"{chart_input.div_key}-curve")]


SPEC = MeasureSpec(
    key=Measure.REC,
    label="REC",
    name="Rough Estimate of Complexity",
    mandatory=True,
    items=(Item.REC,),
    score=score,
    figures=figures,
    vectors=vectors,
    columns=(
        MeasureColumn(
            "rec_realtime_factor",
            "REC real-time factor",
            "",
            2,
            "REC RTF",
            vector="rec",
            csv_vector=(("rec_total_s", 0), ("rec_growth_exponent", 2)),
        ),
        MeasureColumn("rec_shape", "REC shape", latex_label="REC", kind="text"),
    ),
    csv_columns=(
        CsvColumn("timestamp", "t", "%.6f"),
        CsvColumn("running_time", "running_time", "%.12g"),
        CsvColumn("fitted", "fitted", "%.12g"),
    ),
    charts=charts,
)
