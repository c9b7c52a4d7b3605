"""Reads of scores: the current headline score of each measure."""

from __future__ import annotations

import pytest

from scoring.models import Score
from scoring.selectors import headline_scores
from scoring.table import table_entry_refresh
from submissions.models import Status
from submissions.services import SubmissionError, submission_publish
from tests.factories import SubmissionFactory

pytestmark = pytest.mark.django_db

ATE_OK = {"translation": {"mean": 0.25, "std": 0.1}}
REC_OK = {"realtime_factor": 0.5, "shape": "linear", "total_s": 10.0, "growth_exponent": 1.0}


def _score(submission, measure: str, key: str, *, summary=None, error: str = "") -> Score:
    return Score.objects.create(
        submission=submission,
        measure=measure,
        gt_source="groundtruth" if measure == "ate" else "",
        gt_key=key,
        engine_version="test",
        headline=True,
        summary=summary,
        error=error,
    )


@pytest.mark.parametrize("last_stored", ["ok", "failed"])
def test_on_a_created_at_tie_the_publication_rule_and_the_table_judge_the_same_score(
    last_stored,
):
    """Two ATE scores of one BS stored in the same instant (a re-scoring racing a retry):
    the table's row and the publication rule must both take the same one."""
    submission = SubmissionFactory(status=Status.SCORED)
    _score(submission, "rec", "", summary=REC_OK)
    ok = {"summary": ATE_OK}
    failed = {"error": "est.csv: no ground-truth timestamp inside its span"}
    first, last = (failed, ok) if last_stored == "ok" else (ok, failed)
    earlier = _score(submission, "ate", "1", **first)
    later = _score(submission, "ate", "2", **last)
    Score.objects.filter(pk=later.pk).update(created_at=earlier.created_at)

    entry = table_entry_refresh(submission=submission)
    assert headline_scores(submission)["ate"].pk == later.pk  # the last stored
    assert entry.admissible == (last_stored == "ok")
    if entry.admissible:
        assert submission_publish(submission=submission, user=submission.owner).published
    else:
        with pytest.raises(SubmissionError, match="not admissible: ATE is mandatory"):
            submission_publish(submission=submission, user=submission.owner)
