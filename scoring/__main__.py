"""`python -m scoring` and the `rawseeds-score` command: the portal's scoring engine on a
researcher's own files."""

import os

# A command's matrices are 2×2 and 3×3, so BLAS threads only cost it: OpenBLAS starts one a
# core when numpy is imported (measured 2026-12-18 on 2 cores: ~70 ms of CPU and as much wall
# time on a busy machine, of a 0.45 s `ate`). Set before numpy is imported; a caller's own
# setting stands. The library (`import scoring.engine`) leaves its host's threads alone.
_ONE_BLAS_THREAD = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


def main(argv: list[str] | None = None) -> int:
    for name in _ONE_BLAS_THREAD:
        os.environ.setdefault(name, "1")
    from scoring.engine.cli import main as engine_main

    return engine_main(argv)


if __name__ == "__main__":
    raise SystemExit(main())
