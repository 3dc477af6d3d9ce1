"""The FastAPI application: ``create_app()`` is the factory ``orbitdeck serve`` runs.

It opens the durable store, re-queues jobs interrupted by the last stop, starts the executor
(local worker processes, or Dask when ``ORBITDECK_DASK_SCHEDULER`` is set) and mounts one
router per resource plus the dashboard's pages. OpenAPI at ``/openapi.json``, docs at ``/docs``.
"""

from __future__ import annotations

import json
import logging
from contextlib import asynccontextmanager

from fastapi import FastAPI, Request
from fastapi.encoders import jsonable_encoder
from fastapi.exceptions import RequestValidationError
from fastapi.openapi.utils import get_openapi
from fastapi.responses import JSONResponse

from orbitdeck.api.routes import docs, exports, health, jobs, presets, share, sweeps, trades
from orbitdeck.api.security import GuardMiddleware, SecurityHeadersMiddleware
from orbitdeck.api.settings import Settings, get_settings
from orbitdeck.execution.dask_executor import DaskExecutor
from orbitdeck.execution.leases import replica_id
from orbitdeck.execution.local_pool import LocalProcessPool
from orbitdeck.execution.worker_common import import_plugins
from orbitdeck.jobs.results import ResultFiles
from orbitdeck.execution.service import JobNotFound, JobService, QueueFull, ResultGone, ResultNotReady
from orbitdeck.jobs.specs import SpecError, spec_json_schema
from orbitdeck.jobs.specs import load_all as load_all_spec_models
from orbitdeck.execution.store import JobStore
from orbitdeck.execution.studies import StudyService
from orbitdeck.execution.sweeps import SweepRequest

log = logging.getLogger("orbitdeck.api")


def build_service(settings: Settings) -> JobService:
    store = JobStore(settings.database_url, lease_s=settings.lease_s)  # migrates the schema to the latest
    results = ResultFiles(settings.results_dir)
    plugins = settings.plugin_modules()
    owner = replica_id(settings.replica_id)
    if settings.dask_scheduler:
        executor = DaskExecutor(store, results, settings.dask_scheduler, settings.job_time_limit_s, plugins,
                                stall_s=settings.job_stall_s, owner=owner, poll_s=settings.claim_poll_s,
                                in_flight=settings.dask_in_flight)
    else:
        executor = LocalProcessPool(store, results, settings.workers, settings.job_time_limit_s, plugins,
                                    stall_s=settings.job_stall_s, owner=owner, poll_s=settings.claim_poll_s)
    return JobService(
        store,
        results,
        executor,
        cost_budget=settings.cost_budget,
        queue_limit=settings.queue_limit,
        max_sweep_children=settings.max_sweep_children,
    )


def _detail(errors: list[dict]) -> list[dict]:
    return jsonable_encoder(errors, custom_encoder={bytes: lambda b: b.decode("utf-8", "replace")}, sqlalchemy_safe=True)


def _install_error_handlers(app: FastAPI) -> None:
    @app.exception_handler(SpecError)
    async def spec_error(_request: Request, exc: SpecError):
        try:
            detail = _detail(exc.errors)
        except Exception:  # an unencodable input value: show it as text
            detail = [{**e, "value": repr(e.get("value"))} for e in exc.errors]
        return JSONResponse({"detail": detail}, status_code=422)

    @app.exception_handler(RequestValidationError)
    async def request_error(_request: Request, exc: RequestValidationError):
        out = []
        for e in exc.errors():
            loc = ".".join(str(p) for p in e.get("loc", ()))
            out.append({"loc": loc, "value": e.get("input"), "msg": e.get("msg", "invalid")})
        try:
            detail = _detail(out)
        except Exception:
            detail = [{**e, "value": repr(e["value"])} for e in out]
        return JSONResponse({"detail": detail}, status_code=422)

    @app.exception_handler(JobNotFound)
    async def not_found(_request: Request, exc: JobNotFound):
        what = "share link" if str(exc) == "share link" else "job or sweep"
        return JSONResponse({"detail": f"no such {what}"}, status_code=404)

    @app.exception_handler(ResultNotReady)
    async def not_ready(_request: Request, exc: ResultNotReady):
        return JSONResponse({"detail": str(exc)}, status_code=409)

    @app.exception_handler(ResultGone)
    async def result_gone(_request: Request, exc: ResultGone):
        return JSONResponse({"detail": str(exc)}, status_code=410)

    @app.exception_handler(QueueFull)
    async def queue_full(_request: Request, exc: QueueFull):
        return JSONResponse({"detail": str(exc)}, status_code=429, headers={"Retry-After": "5"})


def _openapi_with_spec(app: FastAPI):
    """OpenAPI document whose job and sweep request bodies are the real spec schema."""

    def openapi():
        if app.openapi_schema:
            return app.openapi_schema
        doc = get_openapi(title=app.title, version=app.version, description=app.description, routes=app.routes)
        schemas = doc.setdefault("components", {}).setdefault("schemas", {})
        for name, schema in (("JobSpec", spec_json_schema()), ("SweepRequest", SweepRequest.model_json_schema())):
            text = json.dumps(schema).replace('"#/$defs/', f'"#/components/schemas/{name}_')
            schema = json.loads(text)
            for def_name, def_schema in schema.pop("$defs", {}).items():
                schemas[f"{name}_{def_name}"] = def_schema
            schemas[name] = schema
        app.openapi_schema = doc
        return doc

    return openapi


def create_app(settings: Settings | None = None) -> FastAPI:
    settings = settings or get_settings()
    import_plugins(settings.plugin_modules())
    load_all_spec_models()  # a broken spec module fails the start, loudly

    @asynccontextmanager
    async def lifespan(app: FastAPI):
        service = build_service(settings)
        app.state.service = service
        service.start()
        app.state.studies = StudyService(service)   # trade maps and inverse designs (execution/studies.py)
        app.state.studies.start()
        log.info("orbitdeck service started: %s", service.executor.describe())
        try:
            yield
        finally:
            app.state.studies.stop()
            service.stop()
            service.store.close()
            from orbitdeck.api import offload

            offload.shutdown()

    app = FastAPI(
        title="OrbitDeck mission design service",
        version=__import__("orbitdeck").__version__,
        description="Submit job specs (lunar propagation, low-thrust control, formation flying), "
        "follow their progress, fetch, share and export results, run sweeps.",
        lifespan=lifespan,
        docs_url=None, redoc_url=None,   # served by routes.docs from installed assets, not a CDN
    )
    app.state.settings = settings
    _install_error_handlers(app)
    for module in (health, presets, jobs, sweeps, trades, share, exports, docs):
        app.include_router(module.router)
    try:
        from orbitdeck.api.routes.pages import router as pages_router
    except ImportError as exc:  # the dashboard is optional for the API
        log.warning("dashboard pages not mounted: %s", exc)
    else:
        app.include_router(pages_router)
    app.openapi = _openapi_with_spec(app)
    token = settings.api_token.get_secret_value() if settings.api_token is not None else None
    app.add_middleware(GuardMiddleware, max_body_bytes=settings.max_body_bytes, api_token=token)
    app.add_middleware(SecurityHeadersMiddleware)  # outermost: every answer gets the headers
    return app
