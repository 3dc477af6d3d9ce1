"""Downloads of a job: CCSDS OEM 2.0, CSV, the result JSON, and the spec to re-run."""

from __future__ import annotations

from typing import Literal

from fastapi import APIRouter, Depends, HTTPException, Query
from fastapi.responses import FileResponse, Response

from orbitdeck.api.deps import get_service
from orbitdeck.api.schemas import ERRORS_404
from orbitdeck.jobs import exports
from orbitdeck.api import offload
from orbitdeck.jobs.results import safe_filename
from orbitdeck.execution.service import GONE_MESSAGE, JobService, ResultGone

router = APIRouter(prefix="/api/jobs", tags=["exports"])

ExportFormat = Literal["oem", "csv", "json", "spec"]
EXTENSIONS = {"oem": "oem", "csv": "csv", "json": "json", "spec": "spec.json"}


def export_response(service: JobService, job_id: str, fmt: str, frame: str, filename_stem: str):
    """The download. OEM and CSV files are written once, block by block from the memory-mapped
    result, by the helper process (``orbitdeck.api.offload``), then streamed from disk like the
    result JSON: bounded memory for any result size, and the API's event loop and interpreter
    stay free for other requests."""
    disposition = {"Content-Disposition": f'attachment; filename="{safe_filename(filename_stem)}.{EXTENSIONS[fmt]}"'}
    if fmt == "spec":
        spec = service.status(job_id)["spec"]
        return Response(exports.spec_file(spec), media_type=exports.MEDIA_TYPES[fmt], headers=disposition)
    if fmt == "json":
        return FileResponse(service.result_file(job_id), media_type="application/json", headers=disposition)
    folder = service.results.folder(service.result_key(job_id))
    try:
        path = offload.export_file(folder, fmt, frame, filename_stem, safe_filename(filename_stem))
    except exports.ExportError as exc:
        raise HTTPException(409, f"cannot export this result as {fmt}: {exc}") from None
    except FileNotFoundError:  # the result folder was deleted meanwhile
        raise ResultGone(GONE_MESSAGE) from None
    except offload.HelperFailed as exc:
        raise HTTPException(503, str(exc), headers={"Retry-After": "1"}) from None
    return FileResponse(path, media_type=exports.MEDIA_TYPES[fmt], headers=disposition)


@router.get(
    "/{job_id}/export/{fmt}",
    responses={**ERRORS_404, 200: {"content": {"text/plain": {}, "text/csv": {}, "application/json": {}}}},
    summary="Download the trajectory (oem, csv), the result (json) or the spec (spec)",
)
def export_job(
    job_id: str,
    fmt: ExportFormat,
    frame: Literal["inertial", "rotating"] = Query("inertial", description="OEM frame of a lunar trajectory"),
    service: JobService = Depends(get_service),
):
    """``spec`` is the validated spec (defaults filled) and works for any job, finished or not;
    the others need a succeeded job. Re-run a spec with ``orbitdeck run FILE``."""
    return export_response(service, job_id, fmt, frame, job_id)
