"""Read-only share links: ``POST /api/jobs/{id}/share`` -> ``/s/{token}``.

The token (192 random bits) reveals that one job's status, result, scene and exports, and
nothing else: the job id is not shown, and an unknown token is a plain 404.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from fastapi import APIRouter, Depends, Query, Request
from fastapi.responses import FileResponse, Response, StreamingResponse

from orbitdeck.api.deps import get_service
from orbitdeck.api.routes.exports import ExportFormat, export_response
from orbitdeck.api.routes.jobs import MAX_POINTS_LIMIT, progress_events, scene_file
from orbitdeck.api.schemas import ERRORS_404, JobStatus, ShareLink
from orbitdeck.execution.service import JobService

router = APIRouter(tags=["share"])


@router.post("/api/jobs/{job_id}/share", response_model=ShareLink, responses=ERRORS_404, summary="Create a share link")
def create_share(job_id: str, service: JobService = Depends(get_service)):
    token = service.share(job_id)
    return {"token": token, "url": f"/s/{token}"}


@router.get("/api/share/{token}", response_model=JobStatus, responses=ERRORS_404, summary="Shared job status")
def shared_status(token: str, service: JobService = Depends(get_service)):
    job = service.status(service.shared_job_id(token))
    job["id"] = None
    return job


@router.get("/api/share/{token}/result", responses=ERRORS_404, summary="Shared job result")
def shared_result(
    token: str,
    max_points: int | None = Query(None, ge=2, le=MAX_POINTS_LIMIT),
    service: JobService = Depends(get_service),
):
    out = service.result_json(service.shared_job_id(token), max_points)
    if isinstance(out, Path):
        return FileResponse(out, media_type="application/json")
    return Response(out, media_type="application/json")


@router.get("/api/share/{token}/events", responses=ERRORS_404, summary="Shared job progress (SSE)")
def shared_events(token: str, request: Request, service: JobService = Depends(get_service)):
    job_id = service.shared_job_id(token)
    return StreamingResponse(
        progress_events(request, service, job_id, public_id=False),
        media_type="text/event-stream",
        headers={"Cache-Control": "no-cache"},
    )


@router.get("/api/share/{token}/scene.viser", responses=ERRORS_404, summary="Shared 3-D scene")
def shared_scene(token: str, service: JobService = Depends(get_service)):
    return FileResponse(scene_file(service, service.shared_job_id(token)), media_type="application/octet-stream")


@router.get("/api/share/{token}/export/{fmt}", responses=ERRORS_404, summary="Shared downloads")
def shared_export(
    token: str,
    fmt: ExportFormat,
    frame: Literal["inertial", "rotating"] = Query("inertial"),
    service: JobService = Depends(get_service),
):
    job_id = service.shared_job_id(token)
    return export_response(service, job_id, fmt, frame, "shared")
