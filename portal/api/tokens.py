"""Personal API tokens in the API: made from a username and password (the key is in that
answer only), listed and revoked by their owner. The profile page (/accounts/profile/) does
the same in the browser."""

from __future__ import annotations

from django.contrib.auth import authenticate
from django.shortcuts import get_object_or_404
from drf_spectacular.utils import extend_schema
from rest_framework import exceptions, serializers, status
from rest_framework.parsers import FormParser
from rest_framework.permissions import AllowAny, IsAuthenticated
from rest_framework.request import Request
from rest_framework.response import Response

from portal.api import ApiView
from portal.api.errors import ApiError
from portal.api.parsers import JSONParser
from portal.api.throttles import TokenCreateThrottle
from portal.models import ApiToken
from portal.security import locked_message, login_locked_for
from portal.tokens import NAME_MAX_LENGTH, token_create, token_revoke, tokens_of

TAG = "tokens"


class TokenRequestSerializer(serializers.Serializer):
    username = serializers.CharField(max_length=150)
    password = serializers.CharField(max_length=4096, trim_whitespace=False)
    name = serializers.CharField(
        max_length=NAME_MAX_LENGTH, help_text="What the token is for (a machine, a script)."
    )


class NewTokenSerializer(serializers.Serializer):
    id = serializers.IntegerField()
    name = serializers.CharField()
    token = serializers.CharField(help_text="The key: shown this once, never stored.")


class TokenSerializer(serializers.ModelSerializer):
    revoked = serializers.BooleanField()

    class Meta:
        model = ApiToken
        fields = ("id", "name", "prefix", "created_at", "last_used_at", "revoked", "revoked_at")


class TokenCreateView(ApiView):
    """Credentials in the body: no session (no CSRF) and no token needed."""

    authentication_classes = ()
    permission_classes = (AllowAny,)
    throttle_classes = (TokenCreateThrottle,)
    parser_classes = (JSONParser, FormParser)

    @extend_schema(
        tags=[TAG],
        summary="Make a personal API token from your username and password",
        description="The answer holds the key, the only time it is shown: keep it. Use it as "
        "`Authorization: Token <key>`. Throttled per address.",
        request=TokenRequestSerializer,
        responses={201: NewTokenSerializer},
        auth=[],
    )
    def post(self, request: Request) -> Response:
        given = TokenRequestSerializer(data=request.data)
        given.is_valid(raise_exception=True)
        # Failed passwords are counted per username and per address (portal/security.py).
        username = given.validated_data["username"]
        wait = login_locked_for(request=request._request, username=username)
        if wait:
            raise exceptions.Throttled(wait=wait, detail=locked_message(wait))
        user = authenticate(
            request._request,
            username=given.validated_data["username"],
            password=given.validated_data["password"],
        )
        if user is None or not user.is_active:
            raise ApiError("wrong username or password", code="invalid_credentials")
        token, key = token_create(user=user, name=given.validated_data["name"])
        body = {"id": token.pk, "name": token.name, "token": key}
        return Response(NewTokenSerializer(body).data, status=status.HTTP_201_CREATED)


class TokenListView(ApiView):
    permission_classes = (IsAuthenticated,)

    @extend_schema(
        tags=[TAG], summary="Your tokens (never their keys)", responses=TokenSerializer(many=True)
    )
    def get(self, request: Request) -> Response:
        return Response(TokenSerializer(tokens_of(request.user), many=True).data)


class TokenRevokeView(ApiView):
    permission_classes = (IsAuthenticated,)

    @extend_schema(tags=[TAG], summary="Revoke one of your tokens", responses={204: None})
    def delete(self, request: Request, pk: int) -> Response:
        token = get_object_or_404(tokens_of(request.user), pk=pk)
        token_revoke(token=token, user=request.user)
        return Response(status=status.HTTP_204_NO_CONTENT)
