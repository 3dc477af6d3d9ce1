"""FastAPI dependencies: the job service and settings of the running app, admin check."""

from __future__ import annotations

import secrets

from fastapi import Header, HTTPException, Request

from orbitdeck.api.settings import Settings
from orbitdeck.execution.service import JobService


def get_service(request: Request) -> JobService:
    return request.app.state.service


def get_settings_dep(request: Request) -> Settings:
    return request.app.state.settings


def is_admin(request: Request, x_admin_token: str | None) -> bool:
    configured = request.app.state.settings.admin_token
    secret = configured.get_secret_value() if configured is not None else ""
    return bool(secret) and x_admin_token is not None and secrets.compare_digest(
        x_admin_token.encode(), secret.encode()
    )


def require_admin(request: Request, x_admin_token: str | None = Header(None)) -> None:
    if not is_admin(request, x_admin_token):
        raise HTTPException(403, "this needs the X-Admin-Token header of an administrator (ORBITDECK_ADMIN_TOKEN)")
