"""Factories for the portal's models (factory-boy)."""

import factory
from django.contrib.auth import get_user_model
from django.contrib.auth.models import Group
from django.utils import timezone

from catalog.models import BPInstance
from portal.roles import CURATORS_GROUP, REVIEWERS_GROUP
from submissions.models import Status, Submission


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
