"""Jobs: submit, status, result (downsampled for plots), cancel, progress events, 3-D scene."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import orjson
from fastapi import APIRouter, Depends, Header, HTTPException, Query, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import FileResponse, JSONResponse, Response, StreamingResponse

from orbitdeck.api.deps import get_service, is_admin
from orbitdeck.api.schemas import ERRORS_404, ERRORS_422, JobAccepted, JobStatus, MessageBody
from orbitdeck.execution.service import JobService
from orbitdeck.jobs.specs import SpecError
from orbitdeck.execution.store import FINISHED

router = APIRouter(prefix="/api/jobs", tags=["jobs"])

MAX_BODY_BYTES = 1_000_000
MAX_JSON_DEPTH = 32  # a job spec nests 4 levels, a sweep 6; deeper input is refused before parsing
MAX_POINTS_LIMIT = 10_000_000
MAX_IDS = 180
SSE_POLL_S = 0.25
SSE_HEARTBEAT_S = 10.0
MAX_WAIT_S = 60.0  # longest long poll of a job's status



_JSON_STRING = re.compile(rb'"(?:[^"\\]|\\.)*"', re.S)


def json_depth(body: bytes) -> int:
    """Deepest nesting of arrays/objects in a JSON text (brackets inside strings ignored), in
    linear time and without parsing, so absurdly deep input never reaches a recursive parser."""
    stripped = np.frombuffer(_JSON_STRING.sub(b'""', body), dtype=np.uint8)
    if stripped.size == 0:
        return 0
    step = np.isin(stripped, (ord("["), ord("{"))).astype(np.int32) - np.isin(stripped, (ord("]"), ord("}")))
    return int(np.cumsum(step).max())


async def read_json_body(request: Request):
    body = await request.body()
    limit = getattr(request.app.state.settings, "max_body_bytes", MAX_BODY_BYTES)
    if len(body) > limit:
        raise HTTPException(413, f"request body of {len(body)} bytes is too large; allowed at most {limit} bytes")
    depth = json_depth(body)
    if depth > MAX_JSON_DEPTH:
        raise SpecError.single("(body)", f"nesting depth {depth}", f"JSON nested too deeply; allowed depth <= {MAX_JSON_DEPTH}")
    try:
        return orjson.loads(body)
    except orjson.JSONDecodeError as exc:
        raise SpecError.single("(body)", body[:200].decode("utf-8", "replace"), f"not valid JSON: {exc}") from None


def accepted(job: dict) -> dict:
    base = f"/api/jobs/{job['id']}"
    return {
        "id": job["id"],
        "status": job["status"],
        "status_url": base,
        "result_url": f"{base}/result",
        "events_url": f"{base}/events",
    }


@router.post(
    "",
    status_code=202,
    response_model=JobAccepted,
    responses={**ERRORS_422, 429: {"model": MessageBody, "description": "queue full"}},
    openapi_extra={
        "requestBody": {
            "required": True,
            "content": {"application/json": {"schema": {"$ref": "#/components/schemas/JobSpec"}}},
        }
    },
    summary="Submit a job spec",
)
async def submit_job(
    request: Request,
    cache: bool = Query(True, description="serve an identical earlier spec's result from the cache"),
    idempotency_key: str | None = Header(None, description="a retried request with the same key returns the first job"),
    service: JobService = Depends(get_service),
):
    """Body: a job spec (see ``GET /api/schema``). Returns at once; poll ``status_url``. With an
    ``Idempotency-Key`` header, a repeat of the request (a retry, a double click) gets the job the
    first one created (status 200 instead of 202)."""
    data = await read_json_body(request)
    if idempotency_key is None:
        job = await run_in_threadpool(service.submit, data, cache)
        return JSONResponse(accepted(job), status_code=202)
    from orbitdeck.api.idempotency import IdempotencyKeys

    keys = IdempotencyKeys(service.results.root)
    first = await run_in_threadpool(keys.claim, idempotency_key, await request.body())
    if first is not None:
        return JSONResponse(accepted(service.status(first)), status_code=200)
    try:
        job = await run_in_threadpool(service.submit, data, cache)
    except BaseException:
        keys.release(idempotency_key)
        raise
    keys.record(idempotency_key, job["id"])
    return JSONResponse(accepted(job), status_code=202)


@router.post(
    "/validate",
    responses=ERRORS_422,
    openapi_extra={
        "requestBody": {
            "required": True,
            "content": {"application/json": {"schema": {"$ref": "#/components/schemas/JobSpec"}}},
        }
    },
    summary="Check a job spec exactly as a submission would, without creating a job (dry run)",
)
async def validate_job(request: Request, service: JobService = Depends(get_service)):
    """200 ``{"ok": true, "spec": …}`` (the spec as it would be stored, defaults filled in), or the same 422
    a submission gets (validation, the gravity file's degree, the ephemeris span, the cost guard)."""
    data = await read_json_body(request)
    model = await run_in_threadpool(service.validate, data)
    return JSONResponse({"ok": True, "spec": model.model_dump(mode="json")})


@router.get(
    "",
    response_model=list[JobStatus],
    responses={403: {"model": MessageBody, "description": "listing all jobs needs the admin token"}},
    summary="Statuses of the given job ids (all jobs: admin only)",
)
def list_jobs(
    request: Request,
    ids: str | None = Query(None, max_length=6000, description="comma-separated job ids (at most 180)"),
    limit: int = Query(1000, ge=1, le=100_000, description="admin listing: most recent N"),
    x_admin_token: str | None = Header(None),
    service: JobService = Depends(get_service),
):
    if ids is not None:
        wanted = [i.strip() for i in ids.split(",") if i.strip()][:MAX_IDS]
        return service.store.get_many(wanted)
    if not is_admin(request, x_admin_token):
        raise HTTPException(
            403, "listing all jobs needs the X-Admin-Token header of an administrator; pass ?ids=a,b,c for your own"
        )
    return service.store.list_all(limit)


@router.get("/{job_id}", response_model=JobStatus, responses=ERRORS_404, summary="Job status")
async def job_status(
    job_id: str,
    wait_s: float = Query(0.0, ge=0.0, le=MAX_WAIT_S, description="if the job is queued or running, answer when it "
                          "finishes or after this many seconds, whichever comes first (long polling) [s]"),
    service: JobService = Depends(get_service),
):
    if wait_s > 0:
        return await service.wait_finished(job_id, wait_s)
    return await run_in_threadpool(service.status, job_id)


@router.get(
    "/{job_id}/result",
    responses={**ERRORS_404, 409: {"model": MessageBody, "description": "not finished, or failed"}},
    summary="Job result (JSON); ?max_points=N downsamples every time series",
)
def job_result(
    job_id: str,
    max_points: int | None = Query(
        None, ge=2, le=MAX_POINTS_LIMIT, description="keep at most N samples of each time series (first and last kept)"
    ),
    service: JobService = Depends(get_service),
):
    out = service.result_json(job_id, max_points)
    if isinstance(out, Path):
        return FileResponse(out, media_type="application/json")
    return Response(out, media_type="application/json")


@router.post("/{job_id}/cancel", response_model=JobStatus, responses=ERRORS_404, summary="Cancel a job")
def cancel_job(job_id: str, service: JobService = Depends(get_service)):
    """Queued: cancelled at once. Running: the job is stopped (its worker process killed if it
    does not stop within a second); the response comes when it has."""
    return service.cancel(job_id)


@router.get(
    "/{job_id}/partial",
    responses=ERRORS_404,
    summary="A running job's histories so far (chunks from ?since=k), its phase and ETA",
)
def job_partial(
    job_id: str,
    since: int = Query(0, ge=0, le=10_000_000, description="first chunk wanted (the previous answer's next)"),
    service: JobService = Depends(get_service),
):
    """``{status, progress, next, chunks, histories, phase, text, eta_s, computing_s}``: ``histories``
    holds the samples of chunks ``since`` … ``next - 1`` in the result's keys and units (``t_s``,
    ``elements``, ``thrust_N``, …), or null; poll again with ``since=next`` until the status is final,
    then fetch the result."""
    from orbitdeck.jobs import partials

    job = service.status(job_id)
    live = partials.read_partial(service.results.root, job_id, since) if job["status"] == "running" else \
        partials.empty_partial(since)
    # the newest chunk's progress is fresher than the store's (written every PROGRESS_STORE_INTERVAL_S)
    fraction = max(live["fraction"] or 0.0, float(job.get("progress") or 0.0))
    message = live["message"] if live["message"] is not None else job.get("message") or ""
    report = partials.progress_report(live, job["status"], fraction, message)
    body = {"status": job["status"], "progress": fraction, "message": message,
            **{k: live[k] for k in ("next", "chunks", "histories")}, **report}
    return Response(orjson.dumps(body), media_type="application/json")


def _sse(event: str, data: dict) -> bytes:
    return b"event: " + event.encode() + b"\ndata: " + orjson.dumps(data) + b"\n\n"


async def progress_events(request: Request, service: JobService, job_id: str, public_id: bool = True):
    """SSE stream: ``progress`` events while queued/running, then one ``done`` event."""
    last = None
    idle = 0.0
    while True:
        job = await run_in_threadpool(service.store.get, job_id)
        if job is None:
            return
        if not public_id:
            job["id"] = None
        if job["status"] in FINISHED:
            yield _sse("done", job)
            return
        snapshot = (job["status"], job["progress"], job["message"])
        if snapshot != last:
            last = snapshot
            idle = 0.0
            yield _sse("progress", {"status": job["status"], "progress": job["progress"], "message": job["message"]})
        elif idle >= SSE_HEARTBEAT_S:
            idle = 0.0
            yield b": keep-alive\n\n"
        if await request.is_disconnected():
            return
        await service.finishes.pause(job_id, SSE_POLL_S)  # the done event goes out as the job ends
        idle += SSE_POLL_S


@router.get(
    "/{job_id}/events",
    responses={**ERRORS_404, 200: {"content": {"text/event-stream": {}}, "description": "Server-Sent Events"}},
    summary="Progress as Server-Sent Events",
)
def job_events(job_id: str, request: Request, service: JobService = Depends(get_service)):
    service.status(job_id)  # 404 before the stream starts
    return StreamingResponse(
        progress_events(request, service, job_id),
        media_type="text/event-stream",
        headers={"Cache-Control": "no-cache", "X-Accel-Buffering": "no"},
    )


SCENE_MAX_SAMPLES = 20_000  # samples a scene is built from (its drawn trail has its own ~3000-point budget)


def scene_file(service: JobService, job_id: str) -> Path:
    """The viser scene recording of a result, built once by the helper process (from the result
    cut to ``SCENE_MAX_SAMPLES`` samples through the memory map, so its cost is bounded whatever
    the result's size) and kept next to the result. Never built in the API process."""
    from orbitdeck.api import offload
    from orbitdeck.execution.service import GONE_MESSAGE, ResultGone

    folder = service.results.folder(service.result_key(job_id))
    try:
        return offload.scene_file(folder, SCENE_MAX_SAMPLES)
    except ImportError as exc:
        raise HTTPException(501, f"3-D scenes are not available in this installation ({exc})") from None
    except FileNotFoundError:
        raise ResultGone(GONE_MESSAGE) from None
    except ValueError as exc:
        raise HTTPException(409, f"cannot draw a 3-D scene of this result: {exc}") from None
    except offload.HelperFailed as exc:
        raise HTTPException(503, str(exc), headers={"Retry-After": "1"}) from None


@router.get(
    "/{job_id}/scene.viser",
    responses={**ERRORS_404, 200: {"content": {"application/octet-stream": {}}, "description": "viser recording"}},
    summary="3-D scene recording for the viser client",
)
def job_scene(job_id: str, service: JobService = Depends(get_service)):
    return FileResponse(scene_file(service, job_id), media_type="application/octet-stream")
