"""The OpenAPI schema: generated from the code, committed as docs/openapi.yaml, served at
/api/v1/schema/, with the error answers of every operation; the docs page works offline."""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml
from django.contrib.staticfiles import finders
from django.core.management import call_command

COMMITTED = Path(__file__).resolve().parents[2] / "docs" / "openapi.yaml"
REGENERATE = ".venv/bin/python manage.py spectacular --file docs/openapi.yaml --validate"


def _generated(tmp_path: Path) -> str:
    out = tmp_path / "openapi.yaml"
    # --fail-on-warn: a view whose schema drf-spectacular has to guess fails here.
    call_command("spectacular", "--file", str(out), "--validate", "--fail-on-warn")
    return out.read_text()


def test_the_committed_schema_is_the_code_s(tmp_path):
    assert COMMITTED.is_file(), f"no committed schema: run `{REGENERATE}`"
    assert _generated(tmp_path) == COMMITTED.read_text(), (
        f"docs/openapi.yaml is not what the code generates: run `{REGENERATE}` and commit it"
    )


@pytest.mark.django_db
def test_the_served_schema_is_the_committed_one(client):
    response = client.get("/api/v1/schema/")
    assert response.status_code == 200
    assert yaml.safe_load(response.content) == yaml.safe_load(COMMITTED.read_text())


def test_every_operation_documents_the_error_shape_and_retry_after():
    schema = yaml.safe_load(COMMITTED.read_text())
    assert schema["info"]["version"] == "1.0.0"
    error = schema["components"]["schemas"]["ErrorDetail"]
    assert set(error["properties"]) == {
        "code", "message", "field", "file", "line", "reason", "errors"
    }  # fmt: skip
    assert "errors" not in error["required"]  # only when details break several rules
    assert set(schema["components"]["securitySchemes"]) == {"tokenAuth", "cookieAuth"}
    operations = [
        (path, method, operation)
        for path, item in schema["paths"].items()
        for method, operation in item.items()
    ]
    assert len(operations) >= 29
    for path, method, operation in operations:
        responses = operation["responses"]
        for code in ("400", "401", "403", "404", "429"):
            ref = responses[code]["content"]["application/json"]["schema"]["$ref"]
            assert ref == "#/components/schemas/Error", (path, method, code)
        assert "Retry-After" in responses["429"]["headers"], (path, method)
        assert operation.get("summary"), (path, method)
        if method != "get":
            assert "409" in responses, (path, method)
    paths = set(schema["paths"])
    assert {
        "/api/v1/auth/token/",
        "/api/v1/auth/tokens/",
        "/api/v1/auth/tokens/{id}/",
        "/api/v1/bps/",
        "/api/v1/bps/{key}/",
        "/api/v1/datasets/",
        "/api/v1/datasets/{key}/",
        "/api/v1/instances/",
        "/api/v1/ground-truth/series/",
        "/api/v1/ground-truth/series/{id}/",
        "/api/v1/ground-truth/series/{id}/versions/",
        "/api/v1/rescorings/{id}/",
        "/api/v1/table/",
        "/api/v1/solutions/",
        "/api/v1/solutions/{id}/",
        "/api/v1/solutions/{id}/status/",
        "/api/v1/solutions/{id}/files/{item}/",
        "/api/v1/solutions/{id}/runs/",
        "/api/v1/solutions/{id}/submit/",
        "/api/v1/solutions/{id}/publish/",
        "/api/v1/solutions/{id}/hide/",
        "/api/v1/solutions/{id}/copy/",
        "/api/v1/solutions/{id}/scores/{score}/arrays/",
        "/api/v1/quota/",
    } <= paths
    # The multipart convention of a new BS: a field per item, SLE runs sle_run_0, ...
    create = schema["paths"]["/api/v1/solutions/"]["post"]["requestBody"]["content"]
    fields = schema["components"]["schemas"][
        create["multipart/form-data"]["schema"]["$ref"].rsplit("/", 1)[1]
    ]["properties"]
    assert {"details", "trajectory", "rec", "algorithm", "sle_runs", "sle_run_0"} <= set(fields)


@pytest.mark.django_db
def test_the_docs_page_works_offline(client):
    response = client.get("/api/v1/docs/")
    assert response.status_code == 200
    content = response.content.decode()
    # Swagger UI's start-up script is served by the same view (no inline script: the CSP).
    script = client.get("/api/v1/docs/", {"script": ""}).content.decode()
    assert "/api/v1/schema/" in script
    assert "cdn" not in (content + script).lower() and "https://" not in content + script
    for asset in ("swagger-ui-bundle.js", "swagger-ui.css"):
        assert f"/static/drf_spectacular_sidecar/swagger-ui-dist/{asset}" in content
        assert finders.find(f"drf_spectacular_sidecar/swagger-ui-dist/{asset}")
