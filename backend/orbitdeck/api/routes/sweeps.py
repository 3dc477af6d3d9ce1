"""Parameter sweeps: a base spec and values of one or more spec paths -> child jobs + aggregate."""

from __future__ import annotations

from fastapi import APIRouter, Depends, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import JSONResponse

from orbitdeck.api.deps import get_service
from orbitdeck.api.routes.jobs import read_json_body
from orbitdeck.api.schemas import ERRORS_404, ERRORS_422, SweepAccepted, SweepStatus
from orbitdeck.execution.service import JobService

router = APIRouter(prefix="/api/sweeps", tags=["sweeps"])


@router.post(
    "",
    status_code=202,
    response_model=SweepAccepted,
    responses=ERRORS_422,
    openapi_extra={
        "requestBody": {
            "required": True,
            "content": {"application/json": {"schema": {"$ref": "#/components/schemas/SweepRequest"}}},
        }
    },
    summary="Submit a sweep",
)
async def submit_sweep(request: Request, service: JobService = Depends(get_service)):
    """``{"base", "path", "values"}``, ``{"base", "grid": {path: [values]}}`` or
    ``{"base", "random": {path: {"low", "high"}}, "samples", "seed"}``."""
    data = await read_json_body(request)
    sweep = await run_in_threadpool(service.submit_sweep, data)
    return JSONResponse(
        {"id": sweep["id"], "job_ids": sweep["job_ids"], "status_url": f"/api/sweeps/{sweep['id']}"}, status_code=202
    )


@router.get("/{sweep_id}", response_model=SweepStatus, responses=ERRORS_404, summary="Sweep status and aggregate")
def sweep_status(sweep_id: str, service: JobService = Depends(get_service)):
    return service.sweep(sweep_id)
