"""How to cite a published BS (issue #16, "Citations"): a BibTeX entry and a plain-text line
naming its authors, title, BP instance, and the ground-truth versions and engine version its
current scores were computed with, so that a number quoted in a paper can be traced to the
exact scoring behind it.

The URL is the BS page's (`/solutions/<pk>/`): a BS's number never changes and a published
BS is never deleted (hiding it makes it private, not gone), so the page is its permanent
address. It is made absolute from `PORTAL_URL` when set (a deployment's public address), else
from the request, whose host Django has checked against `ALLOWED_HOSTS`.
"""

from __future__ import annotations

from dataclasses import dataclass
from datetime import datetime

from scoring.engine.latex import latex_text
from scoring.models import Score
from scoring.selectors import current_scores
from submissions.models import Submission


@dataclass(frozen=True)
class Citation:
    url: str
    key: str
    bibtex: str
    text: str
    gt_versions: tuple[str, ...]
    engine_versions: tuple[str, ...]


def citation_of(*, submission: Submission, scores: list[Score], url: str) -> Citation:
    """The citation of `submission`, whose page is at `url`, from its current `scores`
    (`gt_versions` prefetched, as `scoring.selectors.submission_scores` gives them)."""
    current = current_scores(scores).values()
    gt_versions = tuple(sorted({str(v) for score in current for v in score.gt_versions.all()}))
    engines = tuple(sorted({score.engine_version for score in current}))
    when: datetime = submission.published_at or submission.submitted_at or submission.created_at
    instance = str(submission.bp_instance)
    authors = [str(name) for name in submission.authors] or [submission.corresponding_name]
    key = f"rawseeds-bs{submission.pk}"
    scoring = _scoring_note(gt_versions, engines)
    fields = {
        "author": " and ".join(_bibtex_name(name) for name in authors),
        "title": "{" + latex_text(submission.title) + "}",
        "howpublished": latex_text(f"RAWSEEDS Benchmark Solution for {instance}"),
        "year": str(when.year),
        "month": when.strftime("%b").lower(),
        "url": url,
        "note": latex_text(scoring),
    }
    width = max(len(name) for name in fields)
    body = ",\n".join(f"  {name.ljust(width)} = {{{value}}}" for name, value in fields.items())
    bibtex = f"@misc{{{key},\n{body}\n}}"
    text = (
        f"{', '.join(authors)} ({when.year}). {submission.title}. RAWSEEDS Benchmark Solution "
        f"for {instance}. {scoring}. {url}"
    )
    return Citation(
        url=url,
        key=key,
        bibtex=bibtex,
        text=text,
        gt_versions=gt_versions,
        engine_versions=engines,
    )


def _scoring_note(gt_versions: tuple[str, ...], engines: tuple[str, ...]) -> str:
    if not engines:
        return "Not scored against the current ground truth"
    engine = ", ".join(engines)
    against = "; ".join(gt_versions) if gt_versions else "no ground-truth version"
    return f"Scored by the RAWSEEDS scoring engine {engine} against {against}"


def _bibtex_name(name: str) -> str:
    """One author as BibTeX reads it: LaTeX-safe, and braced when the name itself holds the
    word "and" (a company, "Smith and Sons"), which BibTeX would take for a second author."""
    text = latex_text(name)
    return "{" + text + "}" if " and " in f" {text.lower()} " else text
