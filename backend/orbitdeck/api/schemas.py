"""Response bodies of the REST API, for the OpenAPI document (/docs). The request body of a
job is the job spec itself (``orbitdeck.jobs.specs``), injected into the document by app.py."""

from __future__ import annotations

from typing import Any, Literal

from pydantic import BaseModel, Field

JobStatusName = Literal["queued", "running", "succeeded", "failed", "cancelled"]


class ErrorItem(BaseModel):
    loc: str = Field(description="dotted path of the offending field")
    value: Any = Field(None, description="the value given")
    msg: str = Field(description="what is wrong and the allowed range")


class ValidationErrorBody(BaseModel):
    detail: list[ErrorItem]


class MessageBody(BaseModel):
    detail: str


class JobError(BaseModel):
    msg: str
    diagnostic: str


class JobAccepted(BaseModel):
    id: str
    status: JobStatusName
    status_url: str
    result_url: str
    events_url: str


class JobStatus(BaseModel):
    id: str | None = Field(description="job id (null when read through a share link)")
    kind: str
    name: str | None
    status: JobStatusName
    progress: float = Field(ge=0.0, le=1.0, description="fraction of simulated time done")
    message: str
    created_at: str | None
    started_at: str | None
    finished_at: str | None
    error: JobError | None
    spec: dict[str, Any]
    result_status: str | None = Field(None, description="the result's own status, e.g. 'succeeded' or 'impact at t = ... s'")
    attempts: int = Field(0, description="how often a worker started this job (a restart re-runs it)")
    cached: bool = Field(False, description="served from the result cache")


class ShareLink(BaseModel):
    token: str
    url: str


class SweepAccepted(BaseModel):
    id: str
    job_ids: list[str]
    status_url: str


class SweepStatus(BaseModel):
    id: str
    status: JobStatusName
    progress: float
    created_at: str | None
    job_ids: list[str]
    parameters: list[dict[str, Any]]
    aggregate: dict[str, Any]


class Preset(BaseModel):
    name: str
    kind: str | None
    title: str
    source: str
    spec: dict[str, Any]
    expected_run_s: float | None = Field(None, description="compute time measured for this preset [s] (warm worker, no queue)")
    run_time_note: str = Field("", description="the machine and date expected_run_s was measured on")


class Health(BaseModel):
    status: str
    version: str
    executor: dict[str, Any]
    active_jobs: int
    database: str | None = None  # "sqlite" or "postgresql"


ERRORS_404 = {404: {"model": MessageBody, "description": "no such job (or link)"}}
ERRORS_422 = {422: {"model": ValidationErrorBody, "description": "invalid input: field path, value, allowed range"}}
