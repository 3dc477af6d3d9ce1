"""Alembic migrations of the job store, run by :func:`upgrade` when a :class:`JobStore` opens.

The same revisions create and upgrade SQLite and PostgreSQL databases. A database made before
migrations existed (tables present, no ``alembic_version``) is stamped at ``0001`` (whose schema
it has) and then upgraded, so its rows are kept. Concurrent starts (several API replicas at once)
are serialized: a session advisory lock on PostgreSQL, a file lock beside a SQLite database.
"""

from __future__ import annotations

import contextlib
import fcntl
from pathlib import Path

from alembic import command
from alembic.config import Config
from sqlalchemy import inspect, text
from sqlalchemy.engine import Engine

HERE = Path(__file__).resolve().parent
BASELINE = "0001"  # the schema of the store before migrations (create_all)
_PG_MIGRATION_LOCK = 7240020


def alembic_config(connection=None) -> Config:
    cfg = Config()
    cfg.set_main_option("script_location", str(HERE))
    cfg.attributes["connection"] = connection
    return cfg


@contextlib.contextmanager
def _migration_lock(engine: Engine):
    if engine.dialect.name == "sqlite" and engine.url.database not in (None, "", ":memory:"):
        lock_path = Path(engine.url.database).with_name(Path(engine.url.database).name + ".migrate.lock")
        with open(lock_path, "a+") as f:
            fcntl.flock(f, fcntl.LOCK_EX)
            try:
                yield None
            finally:
                fcntl.flock(f, fcntl.LOCK_UN)
    elif engine.dialect.name == "postgresql":
        with engine.connect() as conn:
            conn.execute(text("SELECT pg_advisory_lock(:k)"), {"k": _PG_MIGRATION_LOCK})
            conn.commit()
            try:
                yield None
            finally:
                conn.execute(text("SELECT pg_advisory_unlock(:k)"), {"k": _PG_MIGRATION_LOCK})
                conn.commit()
    else:  # pragma: no cover
        yield None


def current_revision(engine: Engine) -> str | None:
    from alembic.runtime.migration import MigrationContext

    with engine.connect() as conn:
        return MigrationContext.configure(conn).get_current_revision()


def upgrade(engine: Engine, revision: str = "head") -> None:
    """Bring the database to ``revision`` (stamping a pre-migration database at the baseline first)."""
    with _migration_lock(engine):
        with engine.begin() as conn:
            tables = set(inspect(conn).get_table_names())
            cfg = alembic_config(conn)
            if "jobs" in tables and "alembic_version" not in tables:
                command.stamp(cfg, BASELINE)
            command.upgrade(cfg, revision)
