"""The durable job store: SQLAlchemy 2 tables for jobs, share links and sweeps, on SQLite or PostgreSQL.

The database is the queue. A status change is committed before anyone can read it, and a job is
only marked ``succeeded`` after its result files are on disk (see :mod:`orbitdeck.jobs.results`),
so a crash at any moment leaves either the old state or the new one.

Claiming is safe with many claimers (threads, processes, API replicas): :meth:`JobStore.claim_next`
picks the oldest queued row with ``SELECT … FOR UPDATE SKIP LOCKED`` on PostgreSQL (under SQLite's
single write lock there) and moves it to ``running`` with a conditional ``UPDATE … WHERE status =
'queued'``, writing a lease: the claiming replica (``lease_owner``) and an expiry that the replica's
heartbeat (:meth:`renew`) pushes forward. Every finish is conditional on the lease owner, so a replica
that lost its lease cannot overwrite the job. :meth:`reclaim_expired` re-queues only jobs whose lease
has expired (their replica died), never a live replica's jobs. Lease expiries are compared on the
replicas' UTC clocks: keep them synchronized (NTP) well within the lease length.

Durability: a write a client was told about (a submitted job or sweep, a cancel request, a share
link) is flushed to disk before the call returns (SQLite ``synchronous=FULL`` for that commit;
PostgreSQL's default ``synchronous_commit``). The executors' bookkeeping (claim, lease renewal,
progress, a job's finish, re-queueing) commits without waiting for the disk (SQLite
``synchronous=NORMAL`` in WAL mode, PostgreSQL ``synchronous_commit = off`` for that transaction):
it is visible to every reader at once and survives the service being killed (the commit is in the
operating system's cache), and neither database can be corrupted by it; only a crash of the whole
machine within a moment of such a commit can undo it, which returns the job to its previous state
(queued, or running under a lease that expires), so it is claimed and run again under the same id
and its result files (written and fsynced before the finish) are replaced atomically. The next
durable commit flushes the earlier ones with it (the WAL is written in order).

Job ids are ``uuid4`` hex (122 random bits, not sequential); share tokens are
``secrets.token_urlsafe(24)`` (192 bits) and only their SHA-256 is stored. The schema is made and
upgraded by the Alembic migrations in :mod:`orbitdeck.execution.migrations`.
"""

from __future__ import annotations

import collections
import contextlib
import hashlib
import json
import secrets
import threading
import uuid
from datetime import datetime, timedelta, timezone
from pathlib import Path
from typing import Any, Callable, Iterable

from sqlalchemy import (
    Boolean,
    DateTime,
    Float,
    Integer,
    String,
    Text,
    create_engine,
    event,
    func,
    select,
    text,
    update,
)
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, sessionmaker

from orbitdeck.jobs.results import public_message

ACTIVE = ("queued", "running")
FINISHED = ("succeeded", "failed", "cancelled")
STATUSES = ACTIVE + FINISHED
MAX_ATTEMPTS = 3  # a job whose run was interrupted by a service stop this often is given up
DEFAULT_LEASE_S = 30.0  # a claim not renewed for this long is taken to belong to a dead replica


def _now() -> datetime:
    return datetime.now(timezone.utc).replace(tzinfo=None)


def _iso(dt: datetime | None) -> str | None:
    return None if dt is None else dt.isoformat(timespec="milliseconds") + "Z"


class Base(DeclarativeBase):
    pass


class JobRow(Base):
    __tablename__ = "jobs"

    id: Mapped[str] = mapped_column(String(32), primary_key=True)
    kind: Mapped[str] = mapped_column(String(32))
    name: Mapped[str | None] = mapped_column(String(200), nullable=True)
    spec_json: Mapped[str] = mapped_column(Text)
    spec_hash: Mapped[str] = mapped_column(String(64), index=True)
    status: Mapped[str] = mapped_column(String(16), index=True)
    progress: Mapped[float] = mapped_column(Float, default=0.0)
    message: Mapped[str] = mapped_column(Text, default="")
    created_at: Mapped[datetime] = mapped_column(DateTime, index=True)
    started_at: Mapped[datetime | None] = mapped_column(DateTime, nullable=True)
    finished_at: Mapped[datetime | None] = mapped_column(DateTime, nullable=True)
    error_msg: Mapped[str | None] = mapped_column(Text, nullable=True)
    error_diagnostic: Mapped[str | None] = mapped_column(Text, nullable=True)
    result_key: Mapped[str | None] = mapped_column(String(32), nullable=True)
    result_status: Mapped[str | None] = mapped_column(Text, nullable=True)
    summary_json: Mapped[str | None] = mapped_column(Text, nullable=True)
    attempts: Mapped[int] = mapped_column(Integer, default=0)
    cancel_requested: Mapped[bool] = mapped_column(Boolean, default=False)
    cached_from: Mapped[str | None] = mapped_column(String(32), nullable=True)
    sweep_id: Mapped[str | None] = mapped_column(String(32), nullable=True, index=True)
    lease_owner: Mapped[str | None] = mapped_column(String(120), nullable=True, index=True)
    lease_expires_at: Mapped[datetime | None] = mapped_column(DateTime, nullable=True)


class ShareRow(Base):
    __tablename__ = "shares"

    token_sha256: Mapped[str] = mapped_column(String(64), primary_key=True)
    job_id: Mapped[str] = mapped_column(String(32), index=True)
    created_at: Mapped[datetime] = mapped_column(DateTime)


class SweepRow(Base):
    __tablename__ = "sweeps"

    id: Mapped[str] = mapped_column(String(32), primary_key=True)
    created_at: Mapped[datetime] = mapped_column(DateTime)
    definition_json: Mapped[str] = mapped_column(Text)
    parameters_json: Mapped[str] = mapped_column(Text)
    job_ids_json: Mapped[str] = mapped_column(Text)


class _WriteTurns:
    """Turns at the write lock in arrival order (``threading.Lock`` is not fair: a busy thread
    re-taking it can keep others waiting for seconds), the executors' short bookkeeping writes
    (``urgent``: a claim or finish a worker waits for) before queued submissions, each of which
    holds the lock through its disk flush (many clients submitting at once would otherwise idle
    the workers behind a queue of flushes)."""

    def __init__(self):
        self._cond = threading.Condition()
        self._waiting: dict[bool, collections.deque] = {True: collections.deque(), False: collections.deque()}
        self._busy = False

    def _next(self):
        return (self._waiting[True] or self._waiting[False])[0]

    @contextlib.contextmanager
    def turn(self, urgent: bool = False):
        ticket = object()
        with self._cond:
            self._waiting[urgent].append(ticket)
            self._cond.wait_for(lambda: not self._busy and self._next() is ticket)
            self._waiting[urgent].popleft()
            self._busy = True
        try:
            yield
        finally:
            with self._cond:
                self._busy = False
                self._cond.notify_all()


class QueueFull(RuntimeError):
    """Queuing more jobs would exceed the queue limit (counted and inserted in one transaction)."""


def new_job_id() -> str:
    return uuid.uuid4().hex


def _queued_row(spec: dict, spec_hash: str, now, sweep_id) -> "JobRow":
    """A new job row in the queued state (a single job or a sweep's child)."""
    return JobRow(
        id=new_job_id(),
        kind=spec["kind"],
        name=spec.get("name"),
        spec_json=json.dumps(spec, sort_keys=True),
        spec_hash=spec_hash,
        status="queued",
        progress=0.0,
        message="queued",
        created_at=now,
        attempts=0,
        cancel_requested=False,
        sweep_id=sweep_id,
    )


def _oldest_queued():
    """SELECT the id of the job queued longest (the next one to claim)."""
    return select(JobRow.id).where(JobRow.status == "queued").order_by(JobRow.created_at, JobRow.id).limit(1)


def _token_digest(token: str) -> str:
    return hashlib.sha256(token.encode()).hexdigest()


def job_view(row: JobRow) -> dict[str, Any]:
    """The public status of a job (the contract's ``GET /api/jobs/{id}`` body)."""
    error = None
    if row.error_msg is not None:
        error = {"msg": row.error_msg, "diagnostic": row.error_diagnostic or ""}
    return {
        "id": row.id,
        "kind": row.kind,
        "name": row.name,
        "status": row.status,
        "progress": row.progress,
        "message": row.message,
        "created_at": _iso(row.created_at),
        "started_at": _iso(row.started_at),
        "finished_at": _iso(row.finished_at),
        "error": error,
        "spec": json.loads(row.spec_json),
        "result_status": row.result_status,
        "attempts": row.attempts,
        "cached": row.cached_from is not None,
    }


class JobStore:
    """All database access of the service. Thread-safe: each call opens its own session."""

    def __init__(self, database_url: str, lease_s: float = DEFAULT_LEASE_S, migrate: bool = True):
        database_url = engine_url(database_url)
        self.lease_s = float(lease_s)
        if database_url.startswith("sqlite:///"):
            Path(database_url.removeprefix("sqlite:///")).expanduser().parent.mkdir(parents=True, exist_ok=True)
            self.engine = create_engine(database_url, connect_args={"timeout": 30, "check_same_thread": False})
            event.listen(self.engine, "connect", _sqlite_pragmas)
        else:
            self.engine = create_engine(database_url, pool_pre_ping=True, pool_size=10, max_overflow=20)
        if migrate:
            from orbitdeck.execution.migrations import upgrade

            upgrade(self.engine)
        self._session = sessionmaker(self.engine, expire_on_commit=False)
        # SQLite has one write lock per file and its busy handler retries by sleeping in growing steps,
        # so threads of one process contending for it starve each other (p99 of seconds); they take
        # turns on this lock instead and only other processes ever wait in SQLite's handler.
        self._write_lock = _WriteTurns() if self.dialect == "sqlite" else None
        self._finish_listeners: list[Callable[[str], None]] = []

    def add_finish_listener(self, listener: Callable[[str], None]) -> None:
        """``listener(job_id)`` is called after a transition of this store to a final status commits
        (in the thread that made it; a job finished through another process's store is not seen)."""
        self._finish_listeners.append(listener)

    @contextlib.contextmanager
    def _write(self, durable: bool = True):
        """A write transaction (committed at the end, rolled back on an exception). ``durable``:
        the commit waits until it is on disk; otherwise only until it is visible (bookkeeping the
        lease recovery redoes after a machine crash; see the module docstring)."""
        if self._write_lock is None:
            with self._session.begin() as s:
                if not durable and self.dialect == "postgresql":
                    s.execute(text("SET LOCAL synchronous_commit = off"))
                yield s
            return
        with self._write_lock.turn(urgent=not durable), self._session.begin() as s:
            # outside the transaction (pysqlite begins it at the first write statement); applies to its commit
            s.execute(text("PRAGMA synchronous=FULL" if durable else "PRAGMA synchronous=NORMAL"))
            yield s

    @property
    def dialect(self) -> str:
        return self.engine.dialect.name

    def close(self) -> None:
        self.engine.dispose()

    # ---- jobs -------------------------------------------------------------------------------
    def _lock_queue(self, s) -> None:
        """Serialize queue admissions: take the database's write lock (SQLite) or a transaction-scoped
        advisory lock (PostgreSQL) before counting, so count-and-insert is atomic across threads,
        processes and API replicas."""
        dialect = self.engine.dialect.name
        if dialect == "sqlite":
            # any write statement takes SQLite's single write lock (waiting up to busy_timeout)
            s.execute(text("UPDATE jobs SET status = status WHERE 1 = 0"))
        elif dialect == "postgresql":
            s.execute(text("SELECT pg_advisory_xact_lock(7240019)"))
        else:  # pragma: no cover - other databases: lock the active rows
            s.execute(select(JobRow.id).where(JobRow.status.in_(ACTIVE)).with_for_update())

    def _admit(self, s, n: int, queue_limit: int | None) -> None:
        """Called after the ``n`` new rows are flushed (so the lock is held only for count and commit):
        the active count includes them. Over the limit raises :class:`QueueFull` (rolled back)."""
        if queue_limit is None:
            return
        s.flush()
        self._lock_queue(s)
        active = s.scalar(select(func.count()).select_from(JobRow).where(JobRow.status.in_(ACTIVE))) or 0
        if active > queue_limit:
            raise QueueFull(
                f"the queue is full: {active - n} jobs queued or running, {n} more would exceed the limit of "
                f"{queue_limit}; retry later"
            )

    def create_job(
        self,
        spec: dict,
        spec_hash: str,
        *,
        sweep_id: str | None = None,
        cached: JobRow | None = None,
        queue_limit: int | None = None,
    ) -> dict:
        """Insert a queued job, or (``cached`` given) a succeeded one sharing that job's result.
        With ``queue_limit``, a queued job is only inserted if the active jobs stay within it
        (else :class:`QueueFull`), checked in the same transaction."""
        now = _now()
        row = _queued_row(spec, spec_hash, now, sweep_id)
        if cached is not None:
            row.status = "succeeded"
            row.progress = 1.0
            row.message = f"served from the cache (identical spec and code version as an earlier job)"
            row.started_at = row.finished_at = now
            row.result_key = cached.result_key
            row.result_status = cached.result_status
            row.summary_json = cached.summary_json
            row.cached_from = cached.id
        with self._write() as s:
            s.add(row)
            if cached is None:
                self._admit(s, 1, queue_limit)
        return job_view(row)

    def find_cached(self, spec_hash: str) -> JobRow | None:
        with self._session() as s:
            return s.scalars(
                select(JobRow)
                .where(JobRow.spec_hash == spec_hash, JobRow.status == "succeeded", JobRow.result_key.is_not(None))
                .order_by(JobRow.finished_at.desc())
                .limit(1)
            ).first()

    def row(self, job_id: str) -> JobRow | None:
        if not isinstance(job_id, str) or len(job_id) > 64:
            return None
        with self._session() as s:
            return s.get(JobRow, job_id)

    def get(self, job_id: str) -> dict | None:
        row = self.row(job_id)
        return None if row is None else job_view(row)

    def get_many(self, job_ids: Iterable[str]) -> list[dict]:
        ids = [i for i in job_ids if isinstance(i, str) and len(i) <= 64]
        with self._session() as s:
            rows = {r.id: r for r in s.scalars(select(JobRow).where(JobRow.id.in_(ids)))}
        return [job_view(rows[i]) for i in ids if i in rows]

    def list_all(self, limit: int = 1000) -> list[dict]:
        with self._session() as s:
            rows = s.scalars(select(JobRow).order_by(JobRow.created_at.desc()).limit(limit)).all()
        return [job_view(r) for r in rows]

    def count_active(self) -> int:
        with self._session() as s:
            return s.scalar(select(func.count()).select_from(JobRow).where(JobRow.status.in_(ACTIVE))) or 0

    def _transition(self, job_id: str, from_status: tuple[str, ...], owner: str | None = None,
                    durable: bool | None = None, **values) -> bool:
        """Conditional update: only from ``from_status``, and (``owner`` given) only while that
        replica holds the job's lease. An executor's update (``owner`` given) is bookkeeping the
        lease recovery redoes; any other (a user's cancel, a finish outside a lease) is durable."""
        with self._write(durable=owner is None if durable is None else durable) as s:
            changed = self._update_if(s, job_id, from_status, owner, values)
        if changed and values.get("status") in FINISHED:
            self._announce_finish(job_id)
        return changed

    @staticmethod
    def _update_if(s, job_id: str, from_status: tuple[str, ...], owner: str | None, values: dict) -> bool:
        where = [JobRow.id == job_id, JobRow.status.in_(from_status)]
        if owner is not None:
            where.append(JobRow.lease_owner == owner)
        return s.execute(update(JobRow).where(*where).values(**values)).rowcount == 1

    def _announce_finish(self, job_id: str) -> None:
        for listener in self._finish_listeners:
            listener(job_id)

    def _lease_values(self, owner: str | None) -> dict:
        if owner is None:
            return {}
        return {"lease_owner": owner, "lease_expires_at": _now() + timedelta(seconds=self.lease_s)}

    def claim(self, job_id: str, owner: str | None = None) -> dict | None:
        """queued -> running (leased to ``owner`` if given); returns the spec, or None if the job is
        not queued any more."""
        ok = self._transition(
            job_id,
            ("queued",),
            durable=False,
            status="running",
            started_at=_now(),
            progress=0.0,
            message="started",
            attempts=JobRow.attempts + 1,
            **self._lease_values(owner),
        )
        if not ok:
            return None
        row = self.row(job_id)
        return json.loads(row.spec_json) if row else None

    def claim_next(self, owner: str) -> tuple[str, dict] | None:
        """Take the oldest queued job for ``owner``: (job id, spec), or None when none is queued.

        One conditional ``UPDATE … WHERE id = (oldest queued) AND status = 'queued' RETURNING``: on
        PostgreSQL the oldest is picked ``FOR UPDATE SKIP LOCKED`` so concurrent claimers take
        different rows without waiting; on SQLite the statement runs under its single write lock.
        Either way a row is claimed by exactly one caller."""
        oldest = _oldest_queued()
        with self._session() as s:  # cheap read first: idle polling takes no lock
            if s.scalar(oldest) is None:
                return None
        for _ in range(8):
            with self._write(durable=False) as s:
                claimed = self._claim_oldest(s, owner)
            if claimed is not None:
                return claimed
            with self._session() as s:  # taken by another claimer meanwhile, or none left
                if s.scalar(oldest) is None:
                    return None
        return None

    def _claim_oldest(self, s, owner: str) -> tuple[str, dict] | None:
        oldest = _oldest_queued()
        claimed = s.execute(
            update(JobRow)
            .where(JobRow.id == oldest.with_for_update(skip_locked=True).scalar_subquery(), JobRow.status == "queued")
            .values(
                status="running",
                started_at=_now(),
                progress=0.0,
                message="started",
                attempts=JobRow.attempts + 1,
                **self._lease_values(owner),
            )
            .returning(JobRow.id, JobRow.spec_json)
            .execution_options(synchronize_session=False)
        ).first()
        return None if claimed is None else (claimed.id, json.loads(claimed.spec_json))

    def renew(self, owner: str) -> tuple[set[str], set[str]]:
        """The heartbeat: extend every lease ``owner`` holds; returns (ids it holds, those of them
        whose cancel was requested, from any replica)."""
        with self._write(durable=False) as s:
            s.execute(
                update(JobRow)
                .where(JobRow.lease_owner == owner, JobRow.status == "running")
                .values(lease_expires_at=_now() + timedelta(seconds=self.lease_s))
            )
            rows = s.execute(
                select(JobRow.id, JobRow.cancel_requested).where(JobRow.lease_owner == owner, JobRow.status == "running")
            ).all()
        return {r.id for r in rows}, {r.id for r in rows if r.cancel_requested}

    def reclaim_expired(self, previous_owner: str | None = None) -> list[str]:
        """Jobs ``running`` under an expired lease (their replica stopped renewing it), or under
        ``previous_owner`` (this replica's own id from before a restart), go back to the queue;
        cancelled if a cancel was requested, failed after ``MAX_ATTEMPTS`` interrupted runs.
        A live replica's jobs are never touched. Returns the re-queued ids."""
        now = _now()
        dead = (JobRow.lease_expires_at.is_(None)) | (JobRow.lease_expires_at < now)
        if previous_owner is not None:
            dead = dead | (JobRow.lease_owner == previous_owner)
        running_dead = (JobRow.status == "running") & dead
        with self._write(durable=False) as s:
            s.execute(
                update(JobRow)
                .where(running_dead, JobRow.cancel_requested.is_(True))
                .values(status="cancelled", message="cancelled (the replica running it stopped)", finished_at=now,
                        lease_expires_at=None)
            )
            s.execute(
                update(JobRow)
                .where(running_dead, JobRow.attempts >= MAX_ATTEMPTS)
                .values(
                    status="failed",
                    message="failed",
                    finished_at=now,
                    lease_expires_at=None,
                    error_msg=f"the service stopped during each of {MAX_ATTEMPTS} runs of this job; given up",
                    error_diagnostic="interrupted by service restarts",
                )
            )
            ids = list(s.scalars(select(JobRow.id).where(running_dead).with_for_update(skip_locked=True)))
            if ids:
                s.execute(
                    update(JobRow)
                    .where(JobRow.id.in_(ids), running_dead)
                    .values(status="queued", progress=0.0, message="re-queued: the replica running it stopped",
                            lease_owner=None, lease_expires_at=None)
                )
        return ids

    def set_progress(self, job_id: str, fraction: float, message: str) -> bool:
        """Record progress; returns True if a cancel was requested meanwhile."""
        fraction = min(max(float(fraction), 0.0), 1.0)
        with self._write(durable=False) as s:
            s.execute(
                update(JobRow)
                .where(JobRow.id == job_id, JobRow.status == "running")
                .values(progress=fraction, message=public_message(message, 500))
            )
            return bool(s.scalar(select(JobRow.cancel_requested).where(JobRow.id == job_id)))

    @staticmethod
    def _succeeded_values(result_key: str, result_status: str, summary: dict) -> dict:
        return dict(lease_expires_at=None, status="succeeded", progress=1.0, message="done", finished_at=_now(),
                    result_key=result_key, result_status=str(result_status)[:500], summary_json=json.dumps(summary))

    def finish_succeeded(
        self, job_id: str, result_key: str, result_status: str, summary: dict, owner: str | None = None
    ) -> bool:
        return self._transition(job_id, ("running",), owner, **self._succeeded_values(result_key, result_status, summary))

    def finish_succeeded_and_claim_next(
        self, job_id: str, result_key: str, result_status: str, summary: dict, owner: str
    ) -> tuple[bool, tuple[str, dict] | None]:
        """:meth:`finish_succeeded` and :meth:`claim_next` in one transaction (one commit, one turn
        at the write lock), so a worker goes from one job to the next without a second round trip:
        (finished, the next job or None)."""
        with self._write(durable=False) as s:
            finished = self._update_if(s, job_id, ("running",), owner,
                                       self._succeeded_values(result_key, result_status, summary))
            claimed = self._claim_oldest(s, owner)
        if finished:
            self._announce_finish(job_id)
        return finished, claimed

    def finish_failed(self, job_id: str, msg: str, diagnostic: str = "", owner: str | None = None) -> bool:
        """Fail a job. Both texts are shown to users (also on shared pages), so they are cut to
        plain one-line messages without tracebacks or server paths; details belong in the log."""
        return self._transition(
            job_id,
            ("running",) if owner is not None else ACTIVE,
            owner,
            lease_expires_at=None,
            status="failed",
            message="failed",
            finished_at=_now(),
            error_msg=public_message(msg, 2000),
            error_diagnostic=public_message(diagnostic, 4000),
        )

    def finish_cancelled(self, job_id: str, message: str = "cancelled", owner: str | None = None) -> bool:
        return self._transition(
            job_id, ("running",) if owner is not None else ACTIVE, owner,
            lease_expires_at=None, status="cancelled", message=message, finished_at=_now(),
        )

    def request_cancel(self, job_id: str) -> str | None:
        """Cancel a queued job at once; flag a running one for its executor. Returns the new status."""
        if self._transition(
            job_id, ("queued",), status="cancelled", message="cancelled before it started", finished_at=_now()
        ):
            return "cancelled"
        self._transition(job_id, ("running",), cancel_requested=True, message="cancelling")
        row = self.row(job_id)
        return None if row is None else row.status

    def recover(self, owner: str | None = None) -> list[str]:
        """At start-up: re-queue the jobs of dead replicas (expired leases, or ``owner``'s own from
        before a restart; see :meth:`reclaim_expired`); returns every queued id, oldest first.
        Jobs a live replica is running keep running there."""
        self.reclaim_expired(previous_owner=owner)
        with self._session() as s:
            return list(
                s.scalars(select(JobRow.id).where(JobRow.status == "queued").order_by(JobRow.created_at, JobRow.id))
            )

    # ---- share links -------------------------------------------------------------------------
    def create_share(self, job_id: str) -> str:
        token = secrets.token_urlsafe(24)
        with self._write() as s:
            s.add(ShareRow(token_sha256=_token_digest(token), job_id=job_id, created_at=_now()))
        return token

    def job_for_share(self, token: str) -> str | None:
        if not isinstance(token, str) or not 16 <= len(token) <= 128:
            return None
        with self._session() as s:
            row = s.get(ShareRow, _token_digest(token))
            return None if row is None else row.job_id

    # ---- sweeps ------------------------------------------------------------------------------
    def create_sweep(
        self,
        definition: dict,
        parameters: list[dict],
        child_specs: list[tuple[dict, str]],
        queue_limit: int | None = None,
    ) -> dict:
        """Insert the sweep and its queued children in one transaction (all within ``queue_limit``, or none)."""
        sweep_id = new_job_id()
        now = _now()
        ids = []
        with self._write() as s:
            for spec, spec_hash in child_specs:
                row = _queued_row(spec, spec_hash, now, sweep_id)
                ids.append(row.id)
                s.add(row)
            s.add(
                SweepRow(
                    id=sweep_id,
                    created_at=now,
                    definition_json=json.dumps(definition),
                    parameters_json=json.dumps(parameters),
                    job_ids_json=json.dumps(ids),
                )
            )
            self._admit(s, len(child_specs), queue_limit)
        return {"id": sweep_id, "job_ids": ids}

    def get_sweep(self, sweep_id: str) -> dict | None:
        if not isinstance(sweep_id, str) or len(sweep_id) > 64:
            return None
        with self._session() as s:
            row = s.get(SweepRow, sweep_id)
            if row is None:
                return None
            ids = json.loads(row.job_ids_json)
            jobs = {r.id: r for r in s.scalars(select(JobRow).where(JobRow.id.in_(ids)))}
        return {
            "id": row.id,
            "created_at": _iso(row.created_at),
            "definition": json.loads(row.definition_json),
            "parameters": json.loads(row.parameters_json),
            "job_ids": ids,
            "jobs": [jobs[i] for i in ids if i in jobs],
        }


def engine_url(database_url: str) -> str:
    """A PostgreSQL URL without a driver (``postgresql://``, ``postgres://``) means psycopg 3, the
    pinned driver (SQLAlchemy's default would be psycopg2, which is not installed)."""
    for prefix in ("postgresql://", "postgres://"):
        if database_url.startswith(prefix):
            return "postgresql+psycopg://" + database_url.removeprefix(prefix)
    return database_url


def _sqlite_pragmas(dbapi_connection, _record) -> None:
    cur = dbapi_connection.cursor()
    cur.execute("PRAGMA journal_mode=WAL")
    cur.execute("PRAGMA synchronous=FULL")
    cur.execute("PRAGMA busy_timeout=30000")
    cur.close()
