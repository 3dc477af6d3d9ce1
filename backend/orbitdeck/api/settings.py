"""Typed service settings, read once from environment variables (pydantic-settings).

Every knob of the service lives here; nothing else reads ``os.environ``. The defaults give a
self-contained service: SQLite and result files under ``./var/``, two local worker processes.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from pydantic import AliasChoices, Field, SecretStr
from pydantic_settings import BaseSettings, SettingsConfigDict


class Settings(BaseSettings):
    model_config = SettingsConfigDict(env_prefix="ORBITDECK_", extra="ignore")

    database_url: str = Field(
        "sqlite:///var/orbitdeck.sqlite3",
        validation_alias=AliasChoices("DATABASE_URL", "ORBITDECK_DATABASE_URL"),
        description="SQLAlchemy URL: sqlite:///path (default) or postgresql://user:password@host:port/db "
        "(psycopg 3); several API replicas need PostgreSQL and one shared results_dir",
    )
    replica_id: str | None = Field(
        None,
        max_length=120,
        description="this API replica's stable name (e.g. api-1); its jobs left running by a previous run of "
        "the same replica are re-queued at start. Unset: a unique id per process. Never give two live "
        "replicas the same id",
    )
    lease_s: float = Field(
        30.0, ge=1.0, le=3600.0,
        description="a replica's claim on a running job, renewed by its heartbeat; a job whose lease expired "
        "(its replica died) is re-queued for any replica [s]",
    )
    claim_poll_s: float = Field(0.25, gt=0.0, le=60.0, description="how often idle workers look for queued jobs [s]")
    dask_in_flight: int = Field(
        0, ge=0, le=100_000, description="most jobs this replica keeps on the Dask cluster at once (0: its worker threads)"
    )
    results_dir: Path = Field(Path("var/results"), description="where result files are written")
    dask_scheduler: str | None = Field(
        None, description="address of a dask.distributed scheduler; unset = local worker processes"
    )
    admin_token: SecretStr | None = Field(None, description="enables listing all jobs with the X-Admin-Token header")
    api_token: SecretStr | None = Field(
        None, description="when set, /api/* requests (but health and share links) need 'Authorization: Bearer <token>'"
    )
    max_body_bytes: int = Field(1_000_000, ge=1024, le=100_000_000, description="largest request body [bytes]")
    workers: int = Field(2, ge=0, le=256, description="local worker processes")
    job_time_limit_s: float = Field(3600.0, gt=0.0, description="a job running longer is stopped and failed [s]")
    job_stall_s: float = Field(
        300.0, ge=0.0, description="watchdog: a running job without progress for this long is failed [s] (0 = off)"
    )
    queue_limit: int = Field(1000, ge=1, description="most jobs queued or running at once")
    cost_budget: float = Field(
        1_000_000.0, gt=0.0, description="largest duration_days x gravity.degree^2 accepted [day*degree^2]"
    )
    max_sweep_children: int = Field(500, ge=1, description="most child jobs one sweep may create")
    plugins: str = Field(
        "", description="comma-separated modules imported by the API and every worker (extra job kinds)"
    )

    def plugin_modules(self) -> list[str]:
        return [m.strip() for m in self.plugins.split(",") if m.strip()]


@lru_cache
def get_settings() -> Settings:
    return Settings()
