"""The FastAPI application.

``create_app(settings)`` wires settings, the dispatcher (Celery, local pool or
none), the reconciler thread, middleware, error handlers and routes.
``uvicorn app.main:app`` serves :data:`app` built from the environment.
"""

from __future__ import annotations

import logging
from contextlib import asynccontextmanager

from fastapi import FastAPI
from fastapi.openapi.utils import get_openapi

from app import __version__
from app.api import errors, openapi_typed
from app.api.middleware import RequestGuard, RequestMetricsMiddleware, SecurityHeaders
from app.api.routes import catalogue, jobs, outputs, profiles, studies, system
from app.api.routes import events as job_events
from app.api.routes import webhooks
from app.logs import RequestContext
from app.schemas.problems import FieldError, Problem
from app.services.dispatch import make_dispatcher
from app.services.metrics import RequestMetrics
from app.settings import Settings, get_settings
from app.web import routes as web_routes

log = logging.getLogger(__name__)

DESCRIPTION = """\
Predicts wheel and rail wear of trains running through turnouts, as jobs.

Submit a job (`POST /v1/jobs` with a kind from `GET /v1/catalogue/kinds` and its scenario),
poll `GET /v1/jobs/{id}`, then fetch `GET /v1/jobs/{id}/result` and the outputs.
Authenticate with `X-API-Key: <key>` (or `Authorization: Bearer <key>`); keys come from
`turnout-wear keys create`. Every error is `application/problem+json` (RFC 9457) with
`errors: [{field, reason}]` where fields are concerned.
"""

PROBLEM_REF = {"$ref": "#/components/schemas/Problem"}
PROBLEM_CONTENT = {"application/problem+json": {"schema": PROBLEM_REF}}
ERROR_TEXT = {
    400: "Malformed JSON body", 401: "Missing or invalid API key", 404: "Not found",
    409: "Conflict with the job's state", 413: "Request body too large",
    422: "Validation failed", 429: "Too many active jobs (see Retry-After)",
    500: "Internal error",
    503: "Overloaded, timed out, or a dependency is unavailable (see Retry-After)",
}


def _custom_openapi(app: FastAPI, settings: Settings):
    def openapi() -> dict:
        if app.openapi_schema:
            return app.openapi_schema
        schema = get_openapi(title=app.title, version=app.version,
                             description=app.description, routes=app.routes)
        components = schema.setdefault("components", {}).setdefault("schemas", {})
        components["FieldError"] = FieldError.model_json_schema()
        problem = Problem.model_json_schema(ref_template="#/components/schemas/{model}")
        problem.pop("$defs", None)
        components["Problem"] = problem
        for name in ("HTTPValidationError", "ValidationError"):
            components.pop(name, None)
        for path, methods in schema.get("paths", {}).items():
            for method, op in methods.items():
                responses = op.setdefault("responses", {})
                codes = {500, 503}
                if op.get("security"):
                    codes.add(401)
                if op.get("parameters") or op.get("requestBody"):
                    codes.add(422)
                if op.get("requestBody"):
                    codes |= {400, 413}
                if any(p in path for p in ("{job_id}", "{name}", "{study_id}", "{profile_id}")):
                    codes.add(404)
                if path.endswith(("/result", "/cancel", "/table")):
                    codes.add(409)
                if path in ("/v1/jobs", "/v1/studies") and method == "post":
                    codes.add(429)
                for code in codes:
                    entry = responses.setdefault(str(code), {})
                    entry.setdefault("description", ERROR_TEXT[code])
                for code, entry in responses.items():
                    if code.isdigit() and int(code) >= 400:
                        entry["content"] = PROBLEM_CONTENT
                if path == "/v1/jobs" and method == "post":
                    _add_examples(op, settings)
        _add_links(schema)
        openapi_typed.add_kind_union(schema, settings)
        app.openapi_schema = schema
        return schema

    return openapi


#: OpenAPI links (response -> next operation) for clients and stateful testing:
#: (from path, method, status) -> {link name: (to path, method, parameters)}.
LINKS = {
    ("/v1/jobs", "post", ("202", "200")): {
        "GetJob": ("/v1/jobs/{job_id}", "get", {"job_id": "$response.body#/id"}),
        "CancelJob": ("/v1/jobs/{job_id}/cancel", "post", {"job_id": "$response.body#/id"}),
        "GetResult": ("/v1/jobs/{job_id}/result", "get", {"job_id": "$response.body#/id"}),
        "ListOutputs": ("/v1/jobs/{job_id}/outputs", "get", {"job_id": "$response.body#/id"}),
    },
    ("/v1/jobs/{job_id}/outputs", "get", ("200",)): {
        "DownloadOutput": ("/v1/jobs/{job_id}/outputs/{name}", "get",
                           {"job_id": "$request.path.job_id",
                            "name": "$response.body#/items/0/name"}),
    },
    ("/v1/jobs", "get", ("200",)): {
        "GetListedJob": ("/v1/jobs/{job_id}", "get", {"job_id": "$response.body#/items/0/id"}),
    },
}


def _add_links(schema: dict) -> None:
    paths = schema.get("paths", {})
    for (path, method, codes), links in LINKS.items():
        op = paths.get(path, {}).get(method)
        if op is None:
            continue
        for code in codes:
            response = op.get("responses", {}).get(code)
            if response is None:
                continue
            for name, (to_path, to_method, parameters) in links.items():
                target = paths.get(to_path, {}).get(to_method)
                if target is None or "operationId" not in target:
                    continue
                response.setdefault("links", {})[name] = {
                    "operationId": target["operationId"], "parameters": parameters}


def _add_examples(op: dict, settings: Settings) -> None:
    from app.kinds import available_kinds

    examples = {
        name: {"summary": kind.description.splitlines()[0][:120] if kind.description else name,
               "value": {"kind": name, "scenario": kind.example}}
        for name, kind in available_kinds(settings).items()
    }
    content = op.get("requestBody", {}).get("content", {}).get("application/json")
    if content is not None and examples:
        content["examples"] = examples


def create_app(settings: Settings | None = None, dispatcher=None,
               run_reconciler: bool | None = None) -> FastAPI:
    """Build the application.

    Parameters
    ----------
    settings : Settings, optional
        Defaults to the environment (``TW_*``).
    dispatcher : optional
        Overrides the executor chosen by the settings (tests).
    run_reconciler : bool, optional
        Start the reconciler thread (default: unless the executor is ``none``).
    """
    from app.db.session import configure_engines

    settings = settings or get_settings()
    configure_engines(settings)
    dispatcher = dispatcher or make_dispatcher(settings)
    if run_reconciler is None:
        run_reconciler = dispatcher.name != "none"

    @asynccontextmanager
    async def lifespan(app: FastAPI):
        from app.services.reconciler import ReconcilerThread

        dispatcher.start()
        # the readiness checks import simcore (numba), seconds on a cold process:
        # import it now, off the event loop, so that the first probe after a
        # start does not pay for it
        import threading

        from app.api.routes import system as system_routes

        import gc

        serving = threading.Event()
        serving.set()

        def warm_then_freeze():
            system_routes.warm_checks()
            if serving.is_set():  # not after shutdown's unfreeze (short-lived test apps)
                # again: what it imported lives as long as the process too.  No
                # gc.collect() here: a full collection of this heap holds the GIL
                # for long enough (under load) to stall the executor's bookkeeping
                # (a 0.8 s hard-limit test failed with it)
                gc.freeze()

        threading.Thread(target=warm_then_freeze, name="warm-readiness",
                         daemon=True).start()
        reconciler = None
        if run_reconciler:
            reconciler = ReconcilerThread(settings, dispatcher)
            reconciler.start()
        app.state.reconciler = reconciler
        # what start-up built (modules, the app, its schemas) lives as long as the
        # process: move it out of the collector's generations, so that a full
        # collection no longer traverses it while a request waits (CPython's
        # gc.freeze; objects created later are collected as before)
        gc.collect()
        gc.freeze()
        try:
            yield
        finally:
            if reconciler is not None:
                reconciler.stop()
            dispatcher.shutdown()
            serving.clear()
            gc.unfreeze()  # an app built again in this process (tests) frees this one
            from app.services.metrics import process_exited

            process_exited()

    from fastapi import Depends

    from app.api.deps import single_valued_query

    app = FastAPI(
        title="Turnout wear service",
        version=__version__,
        description=DESCRIPTION,
        lifespan=lifespan,
        dependencies=[Depends(single_valued_query)],
        generate_unique_id_function=openapi_typed.operation_id,
        docs_url=None, redoc_url=None,  # self-hosted assets: app.web.routes
    )
    app.state.settings = settings
    app.state.dispatcher = dispatcher
    app.state.metrics = RequestMetrics()
    errors.install(app)
    app.include_router(jobs.router)
    app.include_router(outputs.router)
    app.include_router(studies.router)
    app.include_router(profiles.router)
    app.include_router(catalogue.router)
    app.include_router(system.router)
    app.include_router(job_events.router)
    app.include_router(webhooks.router)
    web_routes.install(app)
    # the last added is the outermost: request id and CORS, headers on every
    # answer, metrics of every answer (refusals included), then the guard,
    # then compression (inside the guard: its time counts as the request's)
    from starlette.middleware.gzip import GZipMiddleware

    app.add_middleware(GZipMiddleware, minimum_size=settings.gzip_min_bytes)
    if settings.request_timing_file:
        from app.api.timing import Entered

        app.add_middleware(Entered)
    app.add_middleware(RequestGuard, max_concurrent=settings.max_concurrent_requests,
                       queue_timeout=settings.request_queue_timeout,
                       request_timeout=settings.request_timeout,
                       retry_after=settings.overload_retry_after,
                       max_bytes=settings.max_body_bytes, max_depth=settings.max_json_depth,
                       metrics=app.state.metrics)
    app.add_middleware(RequestMetricsMiddleware, metrics=app.state.metrics)
    app.add_middleware(SecurityHeaders)
    if settings.cors_origins:
        from starlette.middleware.cors import CORSMiddleware

        app.add_middleware(
            CORSMiddleware, allow_origins=settings.cors_origins, allow_credentials=False,
            allow_methods=["GET", "POST", "DELETE"],
            allow_headers=["X-API-Key", "Authorization", "Content-Type", "Idempotency-Key",
                           "If-None-Match", "X-Request-ID"],
            expose_headers=["Location", "Retry-After", "ETag", "X-Content-SHA256",
                            "X-Request-ID", "Content-Disposition"],
            max_age=600)
    app.add_middleware(RequestContext)
    if settings.request_timing_file:  # diagnosis only: where a request's time goes
        from app.api.timing import RequestTiming

        app.add_middleware(RequestTiming, path=settings.request_timing_file)
    app.openapi = _custom_openapi(app, settings)
    return app


def __getattr__(name: str):
    # ``uvicorn app.main:app`` builds the app on first access only, so that
    # importing this module (tests, CLI) has no side effects.
    if name == "app":
        globals()["app"] = application = create_app()
        return application
    raise AttributeError(name)
