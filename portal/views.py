"""Site pages: home, sign-up, the profile (API tokens, today's submission quota) and the
curators' roles page."""

from django.contrib import messages
from django.contrib.auth import get_user_model, login
from django.contrib.auth.decorators import login_required
from django.contrib.auth.forms import UserCreationForm
from django.core.exceptions import PermissionDenied, ValidationError
from django.core.paginator import Paginator
from django.http import HttpRequest, HttpResponse
from django.shortcuts import redirect, render
from django.templatetags.static import static
from django.utils.http import urlencode
from django.views.decorators.cache import never_cache
from django.views.decorators.http import require_http_methods, require_safe

from catalog.selectors import catalog_overview
from portal.models import Role, RoleChange
from portal.ratelimits import rate_limit_hit
from portal.roles import (
    RoleError,
    is_curator,
    role_changes_recent,
    role_grant,
    role_revoke,
    role_shown,
    users_with_roles,
)
from portal.tokens import NAME_MAX_LENGTH, TokenError, token_create, token_revoke, tokens_of
from portal.usernames import username_lookalike_exists
from submissions.selectors import quota_of


@require_safe
def favicon(request: HttpRequest) -> HttpResponse:
    """Browsers ask for /favicon.ico whatever the page links: the static icon answers (a 404
    here was a failed request on every page)."""
    return redirect(static("img/favicon.svg"), permanent=True)


@require_safe
def home(request: HttpRequest) -> HttpResponse:
    return render(request, "home.html", catalog_overview())


class SignupForm(UserCreationForm):
    class Meta(UserCreationForm.Meta):
        fields = ("username", "email")

    def clean_username(self) -> str:
        username = super().clean_username()
        if username_lookalike_exists(username):
            raise ValidationError(
                "This username looks like one already taken (letters that pass for others, "
                "such as Cyrillic а for Latin a, count as the same): choose another."
            )
        return username


@require_http_methods(["GET", "POST"])
def signup(request: HttpRequest) -> HttpResponse:
    """Anyone may sign up: a new account is a submitter (portal.roles)."""
    if request.user.is_authenticated:
        return redirect("home")
    form = SignupForm(request.POST or None)
    if request.method == "POST" and form.is_valid():
        user = form.save()
        login(request, user, backend="django.contrib.auth.backends.ModelBackend")
        return redirect("home")
    return render(request, "registration/signup.html", {"form": form})


@never_cache
@login_required
@require_http_methods(["GET", "POST"])
def profile(request: HttpRequest) -> HttpResponse:
    """The user's API tokens (make one: its key is shown on this answer only; name; revoke)
    and what is left of today's submission quota."""
    new_key = None
    new_token = None
    error = ""
    wait = 0
    if request.method == "POST":
        action = request.POST.get("action")
        if action == "create":
            # As the API's token endpoint: a brake on a script minting keys in a loop.
            wait = rate_limit_hit(request=request, scope="token_create")
            if wait:
                error = f"You made too many tokens just now: try again in {wait} seconds."
            else:
                try:
                    new_token, new_key = token_create(
                        user=request.user, name=request.POST.get("name", "")
                    )
                except TokenError as refused:
                    error = refused.message
        elif action == "revoke":
            token = tokens_of(request.user).filter(pk=_int(request.POST.get("token"))).first()
            if token is None:
                messages.error(request, "No such token among yours.")
            else:
                token_revoke(token=token, user=request.user)
                messages.success(request, f"Token “{token.name}” revoked: it no longer works.")
            return redirect("profile")
    context = {
        "tokens": tokens_of(request.user),
        "new_key": new_key,
        "new_token": new_token,
        "error": error,
        "name_max_length": NAME_MAX_LENGTH,
        "quota": quota_of(request.user),
    }
    response = render(
        request, "registration/profile.html", context, status=429 if wait else 400 if error else 200
    )
    if wait:
        response["Retry-After"] = str(wait)
    return response


ROLES_PAGE_SIZE = 50


@never_cache
@login_required
@require_http_methods(["GET", "POST"])
def roles(request: HttpRequest) -> HttpResponse:
    """Curators find accounts, see each one's role, and appoint or remove reviewers (the rules
    are portal.roles'); the latest changes are listed with who made them."""
    if not is_curator(request.user):
        raise PermissionDenied("only curators manage roles")
    if request.method == "POST":
        return _roles_change(request)
    search = request.GET.get("q", "")
    page = Paginator(users_with_roles(search=search), ROLES_PAGE_SIZE).get_page(
        request.GET.get("page")
    )
    context = {
        "page": page,
        "rows": [(account, role_shown(account)) for account in page],
        "search": search,
        "query": urlencode({"q": search}) if search else "",
        "changes": role_changes_recent(),
    }
    return render(request, "registration/roles.html", context)


def _roles_change(request: HttpRequest) -> HttpResponse:
    action = request.POST.get("action")
    account = get_user_model().objects.filter(pk=_int(request.POST.get("user"))).first()
    back = redirect(f"{request.path}?{request.GET.urlencode()}" if request.GET else request.path)
    if account is None or action not in ("grant", "revoke"):
        messages.error(request, "Nothing changed: no such account, or no such change.")
        return back
    change = role_grant if action == "grant" else role_revoke
    name = account.get_username()
    try:
        record = change(
            user=account, role=Role.REVIEWER, actor=request.user, via=RoleChange.Via.PAGE
        )
    except RoleError as refused:
        messages.error(request, f"Nothing changed: {refused.message}.")
        return back
    if record is None:
        already = "already a reviewer" if action == "grant" else "not a reviewer"
        messages.info(request, f"{name} is {already}: nothing changed.")
    elif action == "grant":
        messages.success(request, f"{name} is now a reviewer: they read every submitted BS.")
    else:
        messages.success(request, f"{name} is no longer a reviewer.")
    return back


def _int(text: str | None) -> int | None:
    return int(text) if text and text.isdigit() and len(text) < 19 else None
