"""Liveness: the service answers, with its code version, executor (and this replica's id) and database."""

from __future__ import annotations

from fastapi import APIRouter, Depends

from orbitdeck.api.deps import get_service
from orbitdeck.api.schemas import Health
from orbitdeck.execution.service import JobService

router = APIRouter(prefix="/api", tags=["health"])


@router.get("/health", response_model=Health, summary="Service health")
def health(service: JobService = Depends(get_service)):
    return {
        "status": "ok",
        "version": service.code_version,
        "executor": service.executor.describe(),
        "active_jobs": service.store.count_active(),
        "database": service.store.dialect,
    }
