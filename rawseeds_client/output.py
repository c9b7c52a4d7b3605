"""What `rawseeds-portal` prints: lines on stdout and stderr with server text made harmless,
JSON, aligned rows, the upload's progress bar, and a BS's scores for people."""

from __future__ import annotations

import json
import sys
import time
from typing import TextIO

from scoring.engine.text import visible

MEASURES = ("ate", "rpe", "me", "sle", "rec")
# Keys of a score that say where it comes from, shown in its heading, not as figures.
_PROVENANCE = (
    "gt_source",
    "gt_source_name",
    "gt_versions",
    "engine_version",
    "score_id",
    "error",
    "arrays_url",
)
_STATS = ("mean", "std", "ci3_low", "ci3_high")
_FIRST = ("translation", "rotation", "normalized", "realtime_factor", "growth_exponent", "shape")


def stdout_line(text: str) -> None:
    """A line on stdout; server text (titles, authors, messages) has its control and bidi
    characters shown as escapes (`\\x1b`), so that it cannot drive the terminal."""
    print(visible(text))


def stderr_line(text: str) -> None:
    print(visible(text), file=sys.stderr)


def json_out(value: object) -> None:
    json.dump(value, sys.stdout, indent=2, allow_nan=False)
    sys.stdout.write("\n")


def _size(n: int) -> str:
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n >= scale:
            return f"{n / scale:.1f} {unit}"
    return f"{n} B"


class ProgressBar:
    """`uploading [#########---------]  45%  1.2 MB / 2.6 MB` on stderr.

    On a terminal it redraws in place (at most ten times a second); elsewhere (a log, a CI
    job) it writes only the finished line.
    """

    WIDTH = 30

    def __init__(self, stream: TextIO, label: str = "uploading"):
        self.stream = stream
        self.label = label
        self.tty = stream.isatty()
        self.drawn_at = 0.0
        self.finished = False

    def __call__(self, sent: int, total: int) -> None:
        if sent < total:
            self.finished = False  # a retried upload starts again
            now = time.monotonic()
            if self.tty and now - self.drawn_at >= 0.1:
                self.drawn_at = now
                self._draw(sent, total, "")
        elif not self.finished:
            self.finished = True
            self._draw(total, total, "\n")

    def close(self) -> None:
        """End a bar left half-drawn (an upload that failed), so that what follows starts on
        its own line."""
        if self.drawn_at and not self.finished:
            self.stream.write("\n")
            self.stream.flush()
            self.finished = True

    def _draw(self, sent: int, total: int, end: str) -> None:
        fraction = sent / total if total else 1.0
        filled = round(self.WIDTH * fraction)
        bar = "#" * filled + "-" * (self.WIDTH - filled)
        start = "\r" if self.tty else ""
        self.stream.write(
            f"{start}{self.label} [{bar}] {fraction:4.0%}  {_size(sent)} / {_size(total)}{end}"
        )
        self.stream.flush()


def _number(value: object) -> str:
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def _is_stats(value: object) -> bool:
    return isinstance(value, dict) and all(key in value for key in _STATS)


def _stats_line(label: str, block: dict) -> str:
    return (
        f"  {label:<22} mean {_number(block['mean'])}  std {_number(block['std'])}  "
        f"3σ [{_number(block['ci3_low'])}, {_number(block['ci3_high'])}]"
        + (f"  rmse {_number(block['rmse'])}" if "rmse" in block else "")
        + (f"  n {block['n']}" if "n" in block else "")
    )


def _figures(label: str, value: object, lines: list[str]) -> None:
    if value is None:
        return
    if _is_stats(value):
        lines.append(_stats_line(label, value))
    elif isinstance(value, dict):
        if all(not isinstance(v, dict | list) for v in value.values()):
            pairs = "  ".join(f"{k} {_number(v)}" for k, v in value.items())
            lines.append(f"  {label:<22} {pairs}")
        else:
            for key, inner in value.items():
                _figures(f"{label}.{key}", inner, lines)
    elif isinstance(value, list):
        shown = f"{len(value)} entries (--json shows them)" if value else "none"
        lines.append(f"  {label:<22} {shown}")
    else:
        lines.append(f"  {label:<22} {_number(value)}")


def _versions_text(versions: object) -> str:
    """`GT Bicocca_2009-02-25b GT-extended poseGT v1`: the ground-truth versions a score was
    computed against, named as the API names them (`v1 (series 3)` from an older portal)."""
    if not isinstance(versions, list) or not versions:
        return ""
    texts = []
    for version in versions:
        if isinstance(version, dict) and version.get("label"):
            texts.append(str(version["label"]))
        elif isinstance(version, dict) and "number" in version:
            series = f" (series {version['series']})" if "series" in version else ""
            texts.append(f"v{version['number']}{series}")
        else:
            texts.append(str(version))
    return "GT " + ", ".join(texts)


def _score_entries(scores: dict, by_source: dict | None) -> list[tuple[str, object, bool]]:
    """(measure, score, is the headline of several) for every score to show: each measure's
    headline, then its scores against the other poseGT sources (the API's order)."""
    by_source = by_source if isinstance(by_source, dict) else {}
    known = set(scores) | set(by_source)
    entries = []
    for measure in [m for m in MEASURES if m in known] + sorted(known - set(MEASURES)):
        headline = scores.get(measure)
        others = by_source.get(measure) if isinstance(by_source.get(measure), dict) else {}
        headline_id = headline.get("score_id") if isinstance(headline, dict) else None
        others = [
            score
            for score in others.values()
            if not (isinstance(score, dict) and score.get("score_id") == headline_id)
        ]
        if headline is not None:
            entries.append((measure, headline, bool(others)))
        entries += [(measure, score, False) for score in others]
    return entries


def scores_text(scores: dict, by_source: dict | None = None) -> str:
    """The scores of a BS for people: one heading per measure and poseGT source (`ATE
    against GROUNDTRUTH (headline)`, then `ATE against GT-extended`), one line per figure."""
    lines: list[str] = []
    for measure, score, marked in _score_entries(scores, by_source):
        if not isinstance(score, dict):
            lines.append(f"{measure.upper()}: {score}")
            continue
        source = score.get("gt_source_name") or score.get("gt_source")
        where = [
            f"against {source}" + (" (headline)" if marked else "") if source else "",
            _versions_text(score.get("gt_versions")),
            f"engine {score['engine_version']}" if score.get("engine_version") else "",
        ]
        lines.append(f"{measure.upper()}  {'; '.join(w for w in where if w)}".rstrip())
        if score.get("error"):
            lines.append(f"  not scored: {score['error']}")
        figures = [key for key in score if key not in _PROVENANCE]
        for key in sorted(figures, key=lambda k: (not _has_stats(score[k]), _rank(k), k)):
            _figures(key, score[key], lines)
    return "\n".join(lines)


def _has_stats(value: object) -> bool:
    return _is_stats(value) or (
        isinstance(value, dict) and any(_is_stats(inner) for inner in value.values())
    )


def _rank(key: str) -> int:
    # The API's JSON keeps no key order (PostgreSQL's jsonb): D4.1's figures come first.
    return _FIRST.index(key) if key in _FIRST else len(_FIRST)


def field_text(solution: dict, *keys: str) -> str:
    for key in keys:
        value = solution.get(key)
        if isinstance(value, dict):
            value = value.get("key") or value.get("name")
        if value not in (None, ""):
            return str(value)
    return ""


def print_rows(rows: list[tuple[str, ...]]) -> None:
    widths = [max(len(row[i]) for row in rows) for i in range(len(rows[0]))]
    for row in rows:
        cells = [cell.ljust(width) for cell, width in zip(row, widths, strict=True)]
        print("  ".join(cells).rstrip())
