"""The web page: HTML pages, their vendored static assets, self-hosted API docs,
and signed file URLs (figures and downloads a browser opens without a key).

Pages are static HTML + JavaScript that call the API with the key the user
typed (kept in the tab's ``sessionStorage``); ``<img>`` and download links
use signed URLs from ``POST /v1/signed-urls``, so the API stays key-only.
"""

from __future__ import annotations

import uuid
from datetime import UTC, datetime
from pathlib import Path
from typing import Annotated, Literal

from fastapi import APIRouter, FastAPI, Query
from fastapi.openapi.docs import get_redoc_html, get_swagger_ui_html
from fastapi.responses import HTMLResponse, Response
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel, Field

from app.api.deps import BaseUrlDep, CallerDep, SessionDep, SettingsDep
from app.api.problems import ProblemException
from app.exporters import EXPORT_FORMATS
from app.web import signing

HERE = Path(__file__).resolve().parent
STATIC = HERE / "static"
PAGES = {"index": HERE / "index.html", "job": HERE / "job.html", "study": HERE / "study.html"}

pages = APIRouter(include_in_schema=False)
api = APIRouter(tags=["web"])


def _page(name: str) -> HTMLResponse:
    return HTMLResponse(PAGES[name].read_text(encoding="utf-8"))


@pages.get("/", response_class=HTMLResponse)
def index_page() -> HTMLResponse:
    return _page("index")


@pages.get("/web/jobs/{job_id}", response_class=HTMLResponse)
def job_page(job_id: uuid.UUID) -> HTMLResponse:
    return _page("job")


@pages.get("/web/studies/{study_id}", response_class=HTMLResponse)
def study_page(study_id: uuid.UUID) -> HTMLResponse:
    return _page("study")


@pages.get("/favicon.ico")
def favicon() -> Response:
    return Response((STATIC / "vendor" / "swagger-ui" / "favicon-32x32.png").read_bytes(),
                    media_type="image/png", headers={"Cache-Control": "max-age=86400"})


@pages.get("/docs", response_class=HTMLResponse)
def swagger_ui() -> HTMLResponse:
    return get_swagger_ui_html(
        openapi_url="/openapi.json", title="Turnout wear service - API",
        swagger_js_url="/static/vendor/swagger-ui/swagger-ui-bundle.js",
        swagger_css_url="/static/vendor/swagger-ui/swagger-ui.css",
        swagger_favicon_url="/static/vendor/swagger-ui/favicon-32x32.png",
        # no badge from the public validator service
        swagger_ui_parameters={"validatorUrl": None})


@pages.get("/redoc", response_class=HTMLResponse)
def redoc() -> HTMLResponse:
    return get_redoc_html(openapi_url="/openapi.json", title="Turnout wear service - API",
                          redoc_js_url="/static/vendor/redoc/redoc.standalone.js",
                          redoc_favicon_url="/static/vendor/swagger-ui/favicon-32x32.png",
                          with_google_fonts=False)


# --- signed URLs ------------------------------------------------------------------


class SignedUrlRequest(BaseModel):
    path: str = Field(..., max_length=400, description="API path of a job output "
                      "(`/v1/jobs/{id}/outputs/{name}`) or study figure "
                      "(`/v1/studies/{id}/figures/{name}`) of your key",
                      examples=["/v1/jobs/5b1c0c1e-0000-4000-8000-000000000000/outputs/forces"])
    format: Literal[EXPORT_FORMATS] | None = Field(
        None, description="Export format of a job output (default: the output's default)")


class SignedUrl(BaseModel):
    url: str = Field(..., description="Opens without a key until expires_at")
    expires_at: datetime


@api.post("/v1/signed-urls", response_model=SignedUrl, operation_id="createSignedUrl",
          responses={404: {"description": "No such job, output, study or figure of your key"}},
          summary="A short-lived URL of one output or figure, to open in a browser",
          description="For `<img src>` and download links: the URL works without a key "
          "until `expires_at` (TW_SIGNED_URL_TTL). A bad or expired signature is a 403 "
          "problem. The API itself only takes keys.")
def create_signed_url(body: SignedUrlRequest, session: SessionDep, settings: SettingsDep,
                      caller: CallerDep, base_url: BaseUrlDep) -> SignedUrl:
    target = signing.parse_target(body.path)
    if target is None:
        raise ProblemException(422, "validation-error", "Invalid request", errors=[{
            "field": "body.path", "reason": "not a job output or study figure path"}])
    if target.resource == "studies" and body.format not in (None, "png"):
        raise ProblemException(422, "validation-error", "Invalid request", errors=[{
            "field": "body.format", "reason": "study figures are PNG"}])
    _resolve(session, settings, caller, target, body.format)  # 404 for others' resources
    path, expires = signing.sign(settings, target, body.format or "", caller.id)
    return SignedUrl(url=f"{base_url}{path}",
                     expires_at=datetime.fromtimestamp(expires, tz=UTC))


def _resolve(session, settings, caller, target: signing.Target, fmt: str | None,
             content: bool = False):
    """Check the resource exists for ``caller``; with ``content``, return
    (bytes, media type, filename, sha256 or None)."""
    from app.exporters import ExportError, ExportParams, get_exporter
    from app.services import jobs as jobs_service
    from app.services import studies as studies_service

    try:
        rid = uuid.UUID(target.id)
    except ValueError:
        raise ProblemException(404, "not-found", "Not found") from None
    if target.resource == "jobs":
        job = jobs_service.get_owned_job(session, caller, rid)
        output = jobs_service.find_output(session, job, target.name)
        try:
            exporter = get_exporter(output.kind, fmt, output.meta)
        except ExportError as exc:
            raise ProblemException(422, "validation-error", "Invalid export request", str(exc),
                                   errors=[{"field": "body.format" if not content else
                                            "query.format", "reason": exc.reason}]) from None
        if not content:
            return None
        data, sha256 = jobs_service.read_export_input(settings, output, exporter)
        body = exporter.func(data, output.meta or {}, ExportParams())
        return (body, exporter.media_type, f"{job.id}-{output.name}.{exporter.extension}",
                sha256 if body is data else None)
    from simcore.studies.figures import figure_specs

    study = studies_service.get_owned_study(session, caller, rid)
    spec = next((f for f in figure_specs(studies_service.definition_of(study))
                 if f.name == target.name), None)
    if spec is None:
        raise ProblemException(404, "not-found", "Figure not found",
                               f"study {study.id} has no figure {target.name!r}")
    if not content:
        return None
    from app.api.routes.studies import figure_response

    figure = figure_response(session, settings, study, spec)  # the API's PNG (>= 150 dpi)
    return (figure.body, "image/png", f"study-{study.id}-{target.name}.png", None)


def _signed_file(resource: str, rid: str, name: str, session, settings, fmt: str | None,
                 key: str, expires: int, signature: str) -> Response:
    from app.db.models import ApiKey

    target = signing.Target(resource, rid, name)
    reason = signing.check(settings, target.file_path, fmt or "", key, expires, signature)
    if reason is not None:
        raise ProblemException(403, "signed-url-invalid", "Invalid signed URL", reason)
    caller = session.get(ApiKey, key)
    if caller is None or caller.revoked_at is not None:
        raise ProblemException(403, "signed-url-invalid", "Invalid signed URL",
                               "the key that signed it is revoked")
    body, media_type, filename, sha = _resolve(session, settings, caller, target, fmt,
                                               content=True)
    headers = {"Content-Disposition": f'inline; filename="{filename}"',
               "Cache-Control": "private, max-age=60"}
    if sha:
        headers["X-Content-SHA256"] = sha
    return Response(body, media_type=media_type, headers=headers)


Hex = Annotated[str, Query(min_length=64, max_length=64, pattern=r"^[0-9a-fA-F]{64}$")]
KeyId = Annotated[str, Query(min_length=12, max_length=12, pattern=r"^[0-9a-f]{12}$")]
Expires = Annotated[int, Query(ge=0, le=2**40)]


@pages.get("/files/jobs/{job_id}/{name}")
def signed_job_output(job_id: uuid.UUID, name: str, session: SessionDep,
                      settings: SettingsDep, key: KeyId, expires: Expires,
                      signature: Hex,
                      format: Literal[EXPORT_FORMATS] | None = None,
                      ) -> Response:
    return _signed_file("jobs", str(job_id), name, session, settings, format, key, expires,
                        signature)


@pages.get("/files/studies/{study_id}/{name}")
def signed_study_figure(study_id: uuid.UUID, name: str, session: SessionDep,
                        settings: SettingsDep, key: KeyId, expires: Expires,
                        signature: Hex) -> Response:
    return _signed_file("studies", str(study_id), name, session, settings, None, key,
                        expires, signature)


def install(app: FastAPI) -> None:
    """Pages, static assets, docs and signed URLs (call before the app's
    ``docs_url``/``redoc_url`` would be added: create the app with both None)."""
    app.include_router(pages)
    app.include_router(api)
    app.mount("/static", StaticFiles(directory=STATIC), name="static")
