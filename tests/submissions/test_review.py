"""The reviewer's list (/solutions/review/): every submitted BS of every submitter, filtered,
sorted by the date submitted, paginated, for reviewers and curators only."""

import re
from datetime import timedelta

import pytest
from django.urls import reverse
from django.utils import timezone

from catalog.models import BPInstance
from submissions.models import Status
from submissions.views.review import PAGE_SIZE
from tests.factories import CuratorFactory, ReviewerFactory, SubmissionFactory, UserFactory

pytestmark = pytest.mark.django_db

URL = reverse("submissions:review")
LASER = ("laser", "Bicocca_2009-02-25b")
STEREO = ("stereo", "Bovisa_2008-10-04")


def _instance(bp: str, dataset: str) -> BPInstance:
    return BPInstance.objects.get(bp__key=bp, dataset__key=dataset)


@pytest.fixture
def world():
    """Two submitters' BSs in every state, submitted a day apart (oldest first)."""
    ada, bob = UserFactory(username="ada"), UserFactory(username="bob")
    start = timezone.now() - timedelta(days=30)
    specs = [
        ("queued", ada, Status.QUEUED, False, LASER, ["Ada Lovelace"]),
        ("scoring", bob, Status.SCORING, False, LASER, ["Bob Babbage"]),
        ("failed", bob, Status.FAILED, False, STEREO, ["Bob Babbage", "Grace Hopper"]),
        ("hidden", bob, Status.SCORED, False, STEREO, ["Grace Hopper"]),
        ("published", ada, Status.SCORED, True, LASER, ["Ada Lovelace", "Alan Turing"]),
    ]
    out = {}
    for day, (name, owner, status, published, instance, authors) in enumerate(specs):
        out[name] = SubmissionFactory(
            owner=owner,
            status=status,
            published=published,
            bp_instance=_instance(*instance),
            title=f"{name.title()} SLAM",
            authors=authors,
            submitted_at=start + timedelta(days=day),
            failure="fewer than 2 ground-truth timestamps" if status == Status.FAILED else "",
        )
    out["draft"] = SubmissionFactory(
        owner=bob, status=Status.DRAFT, submitted_at=None, title="Bob's draft"
    )
    return out


def _listed(response) -> list[int]:
    assert response.status_code == 200, response.content[:500]
    return [int(pk) for pk in re.findall(r'<tr id="bs-(\d+)"', response.content.decode())]


def _ids(world, *names: str) -> list[int]:
    return [world[name].pk for name in names]


def test_a_reviewer_sees_every_submitted_bs_of_others_newest_first_and_no_draft(client, world):
    client.force_login(ReviewerFactory())
    response = client.get(URL)
    assert _listed(response) == _ids(world, "published", "hidden", "failed", "scoring", "queued")
    html = response.content.decode()
    for name in ("failed", "hidden", "published", "queued", "scoring"):
        row = re.search(rf'<tr id="bs-{world[name].pk}" data-state="(\w+)">.*?</tr>', html, re.S)
        assert row.group(1) == name
        assert f'href="{world[name].get_absolute_url()}"' in row.group(0)
    assert "Bob&#x27;s draft" not in html


def test_a_curators_own_draft_is_not_on_the_list_either(client, world):
    curator = CuratorFactory()
    own = SubmissionFactory(owner=curator, status=Status.DRAFT, submitted_at=None)
    client.force_login(curator)
    listed = _listed(client.get(URL))
    assert own.pk not in listed and len(listed) == 5


@pytest.mark.parametrize(
    ("params", "expected"),
    [
        ({"status": "hidden"}, ["hidden"]),
        ({"status": "failed"}, ["failed"]),
        ({"status": "published"}, ["published"]),
        ({"status": "scored"}, ["published", "hidden"]),
        ({"status": "queued"}, ["queued"]),
        ({"bp": "stereo"}, ["hidden", "failed"]),
        ({"dataset": "Bicocca_2009-02-25b"}, ["published", "scoring", "queued"]),
        ({"submitter": "ADA"}, ["published", "queued"]),
        ({"q": "grace"}, ["hidden", "failed"]),
        ({"q": "scoring sl"}, ["scoring"]),
        ({"q": "nobody at all"}, []),
        ({"status": "hidden", "submitter": "ada"}, []),
        ({"order": "submitted"}, ["queued", "scoring", "failed", "hidden", "published"]),
    ],
)
def test_the_filters_and_the_order(client, world, params, expected):
    client.force_login(ReviewerFactory())
    assert _listed(client.get(URL, params)) == _ids(world, *expected)


def test_a_bad_filter_is_named_and_nothing_is_listed(client, world):
    client.force_login(ReviewerFactory())
    response = client.get(URL, {"status": "draft", "bp": "laser"})
    assert response.status_code == 400
    html = response.content.decode()
    assert "Select a valid choice. draft is not one of the available choices." in html
    assert 'id="bs-' not in html


def test_submitters_are_refused_and_anonymous_visitors_sent_to_log_in(client, world):
    client.force_login(world["hidden"].owner)
    assert client.get(URL).status_code == 403
    assert client.get(URL, {"status": "nonsense"}).status_code == 403
    client.logout()
    response = client.get(URL)
    assert response.status_code == 302 and response["Location"].startswith(reverse("login"))


def test_a_reviewer_opens_another_users_failed_and_hidden_bs_from_the_list(client, world):
    client.force_login(ReviewerFactory())
    for name in ("failed", "hidden"):
        url = world[name].get_absolute_url()
        assert url in client.get(URL, {"status": name}).content.decode()
        assert client.get(url).status_code == 200


def test_the_navigation_links_the_list_for_reviewers_and_curators_only(client):
    for user, linked in (
        (ReviewerFactory(), True),
        (CuratorFactory(), True),
        (UserFactory(), False),
    ):
        client.force_login(user)
        assert ('id="nav-review"' in client.get(reverse("home")).content.decode()) is linked


def test_pages_and_a_bounded_number_of_queries(client, django_assert_max_num_queries):
    owners = UserFactory.create_batch(3)
    start = timezone.now() - timedelta(days=1)
    made = [
        SubmissionFactory(owner=owners[i % 3], submitted_at=start + timedelta(minutes=i))
        for i in range(PAGE_SIZE + 5)
    ]
    client.force_login(ReviewerFactory())
    with django_assert_max_num_queries(10):
        first = client.get(URL)
    assert _listed(first) == [s.pk for s in reversed(made)][:PAGE_SIZE]
    assert "page 1 of 2" in first.content.decode()
    with django_assert_max_num_queries(10):
        second = client.get(URL, {"page": 2, "q": "solution"})
    assert _listed(second) == [s.pk for s in reversed(made)][PAGE_SIZE:]
    assert 'href="?q=solution&amp;page=1"' in second.content.decode()
