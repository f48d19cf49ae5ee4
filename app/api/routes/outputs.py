"""/v1/jobs/{id}/outputs: list and download stored outputs."""

from __future__ import annotations

import uuid
from typing import Annotated, Literal

from fastapi import APIRouter, Path, Query, Request, Response

from app.api.deps import BaseUrlDep, CallerDep, SessionDep, SettingsDep
from app.api.etags import (
    CACHE_CONTROL,
    ETAG_HEADER,
    NOT_MODIFIED,
    matches,
    not_modified,
    strong_etag,
)
from app.api.problems import ProblemException
from app.exporters import (
    EXPORT_FORMATS,
    ExportError,
    ExportParams,
    formats_for,
    get_exporter,
)
from app.schemas.outputs import OutputLinks, OutputList, OutputOut
from app.services import jobs as service

router = APIRouter(prefix="/v1/jobs/{job_id}/outputs", tags=["outputs"])

DOWNLOAD_CONTENT = {
    "application/json": {}, "text/csv": {}, "application/octet-stream": {}, "image/png": {},
    "image/svg+xml": {}, "text/plain": {},
}


def figures_pending(job) -> bool:
    """The job's figures are rendered after its result was stored and are not yet."""
    return any(o.kind == "summary" and (o.meta or {}).get("figures_pending")
               for o in job.outputs)


@router.get("", response_model=OutputList, summary="List the job's outputs")
def list_outputs(job_id: uuid.UUID, session: SessionDep, caller: CallerDep,
                 base_url: BaseUrlDep) -> OutputList:
    job = service.get_owned_job(session, caller, job_id)
    root = f"{base_url}/v1/jobs/{job.id}/outputs"
    return OutputList(items=[
        OutputOut(name=o.name, kind=o.kind, stored_format=o.format,
                  formats=formats_for(o.kind, o.meta),
                  size=o.size, sha256=o.sha256, created_at=o.created_at,
                  partial=bool((o.meta or {}).get("partial")), meta=o.meta,
                  links=OutputLinks(download=f"{root}/{o.name}"))
        for o in job.outputs
    ])


@router.get(
    "/{name}",
    summary="Download one output",
    description="Traces export as json (default), csv or npz; `channels=a,b` picks channels "
    "(the index channel is always included) and `start`/`stop` select a range of the "
    "trace's index channel (inclusive); CSV has a units row under the channel names. "
    "Figures download as image/png (150 dpi or more) or image/svg+xml (`format=svg`, "
    "the same figure as vectors), the summary as JSON. Profile traces (wear_evolution's "
    "wheel_profile_*, rail_profile_*) also download as profile files: whl/ban (MiniProf "
    "wheel/rail), prw/prr (SIMPACK), profile_csv, profile_json; `channels=y_step<k>` picks "
    "the step (default the last). Content is verified against the stored sha256 first.",
    response_class=Response,
    responses={200: {"content": DOWNLOAD_CONTENT, "description": "The exported output",
                     "headers": {**ETAG_HEADER, "X-Content-SHA256": {
                         "description": "sha256 (hex) of the body, when it is the stored "
                         "file unchanged", "schema": {"type": "string"}},
                         "Content-Disposition": {"description": "attachment; filename=...",
                                                 "schema": {"type": "string"}}}},
               **NOT_MODIFIED},
)
def download_output(
    request: Request,
    job_id: uuid.UUID,
    name: Annotated[str, Path(max_length=200)],
    session: SessionDep,
    settings: SettingsDep,
    caller: CallerDep,
    format: Annotated[Literal[EXPORT_FORMATS] | None, Query(
        description="Export format; which ones an output offers is in its `formats`")] = None,
    channels: Annotated[str | None, Query(max_length=2000,
                                          description="Comma-separated channel names")] = None,
    start: Annotated[float | None, Query(allow_inf_nan=False)] = None,
    stop: Annotated[float | None, Query(allow_inf_nan=False)] = None,
) -> Response:
    job = service.get_owned_job(session, caller, job_id)
    try:
        output = service.find_output(session, job, name)
    except ProblemException as exc:
        if exc.status == 404 and figures_pending(job):
            raise ProblemException(
                503, "figures-pending", "Figures not rendered yet",
                f"job {job.id}'s figures are being rendered after its result was stored; "
                "retry shortly (they are listed once stored)",
                headers={"Retry-After": "2"}) from None
        raise
    names = None
    if channels is not None:
        names = [c.strip() for c in channels.split(",") if c.strip()]
    params = ExportParams(channels=names, start=start, stop=stop)
    # the stored sha256 and the export parameters determine the bytes
    etag = strong_etag(output.sha256, format or "", ",".join(names or []) if names is not
                       None else "\x01", repr(start), repr(stop))
    if matches(request, etag):
        return not_modified(etag)
    try:
        exporter = get_exporter(output.kind, format, output.meta)
        data, sha256 = service.read_export_input(settings, output, exporter)
        content = exporter.func(data, output.meta or {}, params)
    except ExportError as exc:
        raise ProblemException(422, "validation-error", "Invalid export request", str(exc),
                               errors=[{"field": exc.field, "reason": exc.reason}]) from None
    filename = f"{job.id}-{output.name}.{exporter.extension}"
    headers = {"Content-Disposition": f'attachment; filename="{filename}"', "ETag": etag,
               "Cache-Control": CACHE_CONTROL}
    if content is data:  # the stored bytes unchanged: their checksum applies
        headers["X-Content-SHA256"] = sha256
    return Response(content=content, media_type=exporter.media_type, headers=headers)
