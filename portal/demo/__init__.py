"""The demo benchmark: synthetic locations, datasets and ground truth, and demo BS files.

Everything here comes from the scoring engine's generator (`scoring.engine.synthetic`) with
fixed seeds, so every machine builds the same demo bit for bit, and a second `seed_demo` finds
every file identical to what it stored and changes nothing. None of it is RAWSEEDS data: the
locations and datasets carry `synthetic=True`, and their names and descriptions say so, so that
every page that shows them can label them.

- `demo_benchmark_seed` stores the catalog part (two locations, three datasets, their sensor
  streams and BP instances) and the ground truth (mappingGT corners, poseGT, relations, kidnap
  timestamps) through `ground_truth_amend`, the only way ground truth is stored.
- `demo_solutions` builds the files of the demo Benchmark Solutions of one demo dataset (dead
  reckoning, a laser SLAM, a monocular SLAM) as bytes, for the step that submits them once
  BSs exist; nothing is stored.

`specs` (what the demo is made of), `data` (its generated files), `benchmark` (seeding the
catalog and the ground truth), `solutions` (the demo BSs).
"""

from portal.demo.benchmark import (
    DemoBenchmark,
    demo_benchmark_seed,
)
from portal.demo.solutions import (
    DEMO_SUBMITTER,
    DemoDocument,
    DemoLocalizationRun,
    DemoSolution,
    demo_cache_clear,
    demo_solutions,
    demo_solutions_seed,
)
from portal.demo.specs import (
    DEMO_ASSOCIATIONS,
    DEMO_AUTHOR,
    DEMO_DATASET_KEYS,
    DEMO_LOCATION_KEYS,
    KIDNAPS_PER_DATASET,
    REGENERATED_JUSTIFICATION,
    DemoError,
)

__all__ = [
    "DEMO_ASSOCIATIONS",
    "DEMO_AUTHOR",
    "DEMO_DATASET_KEYS",
    "DEMO_LOCATION_KEYS",
    "DEMO_SUBMITTER",
    "KIDNAPS_PER_DATASET",
    "REGENERATED_JUSTIFICATION",
    "DemoBenchmark",
    "DemoDocument",
    "DemoError",
    "DemoLocalizationRun",
    "DemoSolution",
    "demo_benchmark_seed",
    "demo_cache_clear",
    "demo_solutions",
    "demo_solutions_seed",
]
