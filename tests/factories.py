"""Factories for the portal's models (factory-boy)."""

import factory
from django.contrib.auth import get_user_model
from django.contrib.auth.models import Group
from django.utils import timezone

from catalog.models import BPInstance
from groundtruth.services import Amendment, ground_truth_amend
from portal.roles import CURATORS_GROUP, REVIEWERS_GROUP
from scoring.models import Rescoring
from scoring.selectors import version_rescoring
from submissions.models import Status, Submission


def ground_truth_amend_and_rescore(**amend: object) -> tuple[Amendment, Rescoring | None]:
    """A ground-truth version stored as every path stores it (`ground_truth_amend`, same
    keywords), and the re-scoring that storing it started (None when it affected no BS)."""
    amendment = ground_truth_amend(**amend)
    return amendment, version_rescoring(version=amendment.version)


class UserFactory(factory.django.DjangoModelFactory):
    class Meta:
        model = get_user_model()
        skip_postgeneration_save = True

    username = factory.Sequence(lambda n: f"user{n}")
    email = factory.LazyAttribute(lambda u: f"{u.username}@example.org")
    password = factory.PostGenerationMethodCall("set_password", "password")

    @factory.post_generation
    def saved(self, create, extracted, **kwargs):
        if create:
            self.save()


class CuratorFactory(UserFactory):
    """A curator as `manage.py roles grant curator` makes one: staff, in the curators group
    (which carries the admin's view permissions)."""

    is_staff = True

    @factory.post_generation
    def curator_group(self, create, extracted, **kwargs):
        if create:
            self.groups.add(Group.objects.get(name=CURATORS_GROUP))


class ReviewerFactory(UserFactory):
    @factory.post_generation
    def reviewer_group(self, create, extracted, **kwargs):
        if create:
            self.groups.add(Group.objects.get(name=REVIEWERS_GROUP))


class SubmissionFactory(factory.django.DjangoModelFactory):
    """A submitted BS row without files (for lists): queued unless told otherwise; on the
    first RAWSEEDS BP instance of the catalog unless given one."""

    class Meta:
        model = Submission

    owner = factory.SubFactory(UserFactory)
    bp_instance = factory.LazyFunction(lambda: BPInstance.objects.order_by("pk").first())
    title = factory.Sequence(lambda n: f"Benchmark solution {n}")
    authors = factory.LazyFunction(lambda: ["Ada Lovelace", "Alan Turing"])
    corresponding_name = "Ada Lovelace"
    corresponding_email = "ada@example.org"
    status = Status.QUEUED
    submitted_at = factory.LazyFunction(timezone.now)


def failed_submission(owner, solution, *, failure: str, **details):
    """`owner`'s BS of a demo solution (portal.demo) with every item and SLE run, ended
    `failed` with `failure` as a worker leaves it. Made without submitting: no scoring task
    is sent, so no broker is needed and none is left with work."""
    from catalog.models import BPInstance
    from groundtruth.models import GroundTruthKind, GroundTruthVersion
    from submissions.models import Status, Submission
    from submissions.services import (
        Details,
        RunUpload,
        Upload,
        submission_create,
        submission_file_attach,
        submission_run_attach,
    )

    instance = BPInstance.objects.get(bp__key=solution.bp_key, dataset__key=solution.dataset_key)
    corners = GroundTruthVersion.objects.filter(
        series__kind=GroundTruthKind.CORNERS, series__location=instance.dataset.location
    ).order_by("-number")
    uploads = solution.uploads()
    values = {
        "bp_instance": instance,
        "title": "Laser SLAM that failed",
        "authors": ["Ada Lovelace", "Alan Turing"],
        "corresponding_name": "Ada Lovelace",
        "corresponding_email": "ada@example.org",
        "faculty_name": "Charles Babbage",
        "faculty_email": "babbage@example.org",
        "sensor_streams": list(solution.sensor_streams),
        "scale_known": solution.scale_known,
        "features_derived": "feature_procedure" in uploads,
        "trajectory_interpolated": "interpolation" in uploads,
        "rt_source": "value",
        "rt_value": (solution.rt.x, solution.rt.y, solution.rt.theta),
        "mapping_gt_version": corners[0].number if corners else None,
        **details,
    }
    submission = submission_create(owner=owner, details=Details(**values))
    for item, (name, content) in uploads.items():
        submission_file_attach(
            submission=submission, user=owner, item=item, upload=Upload(name, content)
        )
    for number, run in enumerate(solution.localization_runs, start=1):
        upload = Upload(f"run{number:02d}.csv", run.trajectory)
        submission_run_attach(
            submission=submission,
            user=owner,
            run=RunUpload(run.dataset_key, run.kidnap_timestamp, upload),
        )
    Submission.objects.filter(pk=submission.pk).update(
        status=Status.FAILED, attempts=1, failure=failure, submitted_at=submission.created_at
    )
    submission.refresh_from_db()
    return submission
