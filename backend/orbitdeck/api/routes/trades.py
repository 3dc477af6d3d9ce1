"""Trade maps and inverse designs: ``POST /api/trades``, ``POST /api/designs``, their status, cancel, export."""

from __future__ import annotations

import csv
import io
import json

from fastapi import APIRouter, Depends, Request
from fastapi.concurrency import run_in_threadpool
from fastapi.responses import JSONResponse, Response

from orbitdeck.api.routes.jobs import read_json_body
from orbitdeck.api.schemas import ERRORS_404, ERRORS_422
from orbitdeck.execution.service import JobNotFound
from orbitdeck.execution.studies import StudyService

router = APIRouter(tags=["design space"])


def get_studies(request: Request) -> StudyService:
    return request.app.state.studies


def _accepted(study: dict, kind: str) -> JSONResponse:
    return JSONResponse({"id": study["id"], "status": study["status"], "status_url": f"/api/{kind}s/{study['id']}"},
                        status_code=202)


@router.post("/api/trades", status_code=202, responses=ERRORS_422, summary="Submit a trade map")
async def submit_trade(request: Request, studies: StudyService = Depends(get_studies)):
    """``{"kind": "trade", "map": "mass-thruster" | "inclination-thrust" | "altitude-inclination", ...}``."""
    data = await read_json_body(request)
    return _accepted(await run_in_threadpool(studies.submit_trade, data), "trade")


@router.post("/api/designs", status_code=202, responses=ERRORS_422, summary="Submit an inverse design")
async def submit_design(request: Request, studies: StudyService = Depends(get_studies)):
    """``{"kind": "design", "base": control spec, "requirements": {...}, "variables": {...}}``."""
    data = await read_json_body(request)
    return _accepted(await run_in_threadpool(studies.submit_design, data), "design")


@router.get("/api/design-space/presets", summary="Ready trade maps and inverse designs (data/presets/design-space)")
def study_presets():
    from orbitdeck.execution.study_presets import list_study_presets

    return list_study_presets()


def _study(studies: StudyService, sid: str, kind: str) -> dict:
    study = studies.get(sid)
    if study["kind"] != kind:
        raise JobNotFound(sid)
    return study


for _kind in ("trade", "design"):
    def _routes(kind: str) -> None:
        @router.get(f"/api/{kind}s/{{sid}}", responses=ERRORS_404, summary=f"{kind} status, cells and outcome")
        def status(sid: str, studies: StudyService = Depends(get_studies)):
            return _study(studies, sid, kind)

        @router.post(f"/api/{kind}s/{{sid}}/cancel", responses=ERRORS_404, summary=f"Cancel a {kind} and its children")
        def cancel(sid: str, studies: StudyService = Depends(get_studies)):
            _study(studies, sid, kind)
            return studies.cancel(sid)

        @router.get(f"/api/{kind}s/{{sid}}/export/{{fmt}}", responses=ERRORS_404, summary=f"{kind} as CSV or JSON")
        def export(sid: str, fmt: str, studies: StudyService = Depends(get_studies)):
            study = _study(studies, sid, kind)
            if fmt == "json":
                return Response(json.dumps(study, indent=1), media_type="application/json",
                                headers={"Content-Disposition": f'attachment; filename="{kind}-{sid[:12]}.json"'})
            if fmt != "csv":
                return JSONResponse({"detail": [{"loc": "fmt", "value": fmt, "msg": "allowed 'csv' or 'json'"}]},
                                    status_code=422)
            return Response(table_csv(study), media_type="text/csv",
                            headers={"Content-Disposition": f'attachment; filename="{kind}-{sid[:12]}.csv"'})

    _routes(_kind)


def _flat(prefix: str, value, out: dict) -> None:
    if isinstance(value, dict):
        for k, v in value.items():
            _flat(f"{prefix}.{k}" if prefix else k, v, out)
    elif isinstance(value, list):
        out[prefix] = "; ".join(str(v) for v in value)
    else:
        out[prefix] = value


def table_csv(study: dict) -> str:
    """One row per cell or trial (parameters, job id, status, outcome); analytic maps one row per grid cell."""
    rows: list[dict] = []
    if study.get("map") == "altitude-inclination":
        for r, h in enumerate(study["altitudes_km"]):
            for c, i in enumerate(study["inclinations_deg"]):
                rows.append({"altitude_km": h, "inclination_deg": i,
                             "thrust_floor_N": study["thrust_floor_N"][r][c],
                             "dv_floor_per_year_ms": study["dv_floor_per_year_ms"][r][c]})
    else:
        for item in study.get("cells") or study.get("trials") or []:
            row: dict = {}
            _flat("", {k: item.get(k) for k in ("label", "parameters", "values", "stage", "job_id", "status",
                                                 "cached", "error", "outcome") if k in item}, row)
            rows.append(row)
    keys: list[str] = []
    for row in rows:
        keys.extend(k for k in row if k not in keys)
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=keys)
    writer.writeheader()
    writer.writerows(rows)
    return buf.getvalue()
