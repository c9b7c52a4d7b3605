from django.http import HttpRequest

from portal.roles import is_curator, is_reviewer


def roles(request: HttpRequest) -> dict[str, bool]:
    user = request.user
    return {"is_curator": is_curator(user), "is_reviewer": is_reviewer(user)}
