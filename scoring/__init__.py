"""Scoring of RAWSEEDS Benchmark Solutions.

`scoring.engine` is the pure numeric library (numpy, scipy, pyproj; never Django) that
`python -m scoring` runs offline; the rest of this package is the portal's side of scoring.
Nothing here may import Django at package level, so that the engine stays usable alone: the
engine's own wheel (`rawseeds-scoring`, packages/build.py) ships this file, `__main__.py` and
`engine/`, and the portal's wheel the rest of the package.
"""
