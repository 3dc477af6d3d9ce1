"""Studies: trade maps and inverse designs, each a driver that runs many child jobs.

A study is a row in its own table (``studies``, on the job store's database) holding the request,
the driver's state (cells or trials, each with its child job id) and the outcome. A driver runs in
a thread of the API process: it submits children through :class:`JobService.submit` (the same
validation, cost guard, result cache, queue limit and executor — local workers or Dask — as any
job or sweep child), waits for them and records each outcome as it arrives. The state is written
after every change, so after a restart :meth:`StudyService.start` resumes every unfinished study:
children already created are waited for again (the job store re-queued the interrupted ones),
the rest are submitted, and an inverse design replays its deterministic optimizer from the cache.
Cancelling a study cancels all its children.

Several service processes (API replicas on one PostgreSQL) may share the table: a study is driven by
the process holding its lease (``owner``, ``lease_until``, renewed every ``LEASE_S / 5``); a keeper
thread in every process claims the unfinished studies whose lease has run out (a replica that died),
and a graceful stop releases its leases so the next start resumes them at once.
"""

from __future__ import annotations

import json
import logging
import threading
import time
import uuid
from datetime import datetime, timedelta, timezone
from typing import Any, Callable

from sqlalchemy import Boolean, DateTime, Float, String, Text, or_, select, update
from sqlalchemy.orm import DeclarativeBase, Mapped, mapped_column, sessionmaker

from orbitdeck.execution.store import FINISHED, QueueFull, new_job_id

log = logging.getLogger("orbitdeck.studies")
POLL_S = 0.2
LEASE_S = 10.0
ACTIVE = ("queued", "running")


class StudyStopped(Exception):
    """The service is stopping: the driver leaves the study as it is, to resume at the next start."""


class StudyCancelled(Exception):
    pass


class _Base(DeclarativeBase):
    pass


class StudyRow(_Base):
    __tablename__ = "studies"

    id: Mapped[str] = mapped_column(String(32), primary_key=True)
    kind: Mapped[str] = mapped_column(String(16))
    name: Mapped[str | None] = mapped_column(String(200), nullable=True)
    status: Mapped[str] = mapped_column(String(16), index=True)
    progress: Mapped[float] = mapped_column(Float, default=0.0)
    message: Mapped[str] = mapped_column(Text, default="")
    created_at: Mapped[datetime] = mapped_column(DateTime)
    finished_at: Mapped[datetime | None] = mapped_column(DateTime, nullable=True)
    request_json: Mapped[str] = mapped_column(Text)
    state_json: Mapped[str] = mapped_column(Text, default="{}")
    cancel_requested: Mapped[bool] = mapped_column(Boolean, default=False)
    owner: Mapped[str | None] = mapped_column(String(32), nullable=True)
    lease_until: Mapped[datetime | None] = mapped_column(DateTime, nullable=True)


def _now() -> datetime:
    return datetime.now(timezone.utc).replace(tzinfo=None)


class StudyStore:
    def __init__(self, engine):
        """``engine``: the job store's, whose migrations (0003) create the studies table."""
        self._session = sessionmaker(engine, expire_on_commit=False)

    def create(self, kind: str, name: str | None, request: dict, state: dict, status: str = "queued",
               owner: str | None = None) -> str:
        sid = new_job_id()
        row = StudyRow(owner=owner, lease_until=_now() + timedelta(seconds=LEASE_S) if owner else None,id=sid, kind=kind, name=name, status=status, progress=1.0 if status == "succeeded" else 0.0,
                       message=state.get("outcome_text", status), created_at=_now(), finished_at=_now() if status in FINISHED else None,
                       request_json=json.dumps(request), state_json=json.dumps(state), cancel_requested=False)
        with self._session.begin() as s:
            s.add(row)
        return sid

    def row(self, sid: str) -> StudyRow | None:
        if not isinstance(sid, str) or len(sid) > 64:
            return None
        with self._session() as s:
            return s.get(StudyRow, sid)

    def save(self, sid: str, state: dict | None = None, **values) -> None:
        if state is not None:
            values["state_json"] = json.dumps(state)
        if values.get("status") in FINISHED:
            values.setdefault("finished_at", _now())
        with self._session.begin() as s:
            s.execute(update(StudyRow).where(StudyRow.id == sid).values(**values))

    def request_cancel(self, sid: str) -> None:
        with self._session.begin() as s:
            s.execute(update(StudyRow).where(StudyRow.id == sid, StudyRow.status.in_(ACTIVE))
                      .values(cancel_requested=True, message="cancelling"))

    def claim(self, sid: str, owner: str) -> bool:
        """Take the lease of an unfinished study that nobody holds (or whose holder stopped renewing)."""
        now = _now()
        with self._session.begin() as s:
            res = s.execute(update(StudyRow).where(
                StudyRow.id == sid, StudyRow.status.in_(ACTIVE),
                or_(StudyRow.owner.is_(None), StudyRow.owner == owner, StudyRow.lease_until < now),
            ).values(owner=owner, lease_until=now + timedelta(seconds=LEASE_S)))
            return res.rowcount == 1

    def renew(self, owner: str, sids: list[str]) -> None:
        if sids:
            with self._session.begin() as s:
                s.execute(update(StudyRow).where(StudyRow.owner == owner, StudyRow.id.in_(sids))
                          .values(lease_until=_now() + timedelta(seconds=LEASE_S)))

    def release(self, owner: str) -> None:
        with self._session.begin() as s:
            s.execute(update(StudyRow).where(StudyRow.owner == owner).values(owner=None, lease_until=None))

    def unfinished(self) -> list[str]:
        with self._session() as s:
            return list(s.scalars(select(StudyRow.id).where(StudyRow.status.in_(ACTIVE))
                                  .order_by(StudyRow.created_at)))


def study_view(row: StudyRow) -> dict:
    state = json.loads(row.state_json)
    for item in state.get("cells") or []:
        item.pop("spec", None)   # each child job carries its own spec
    return {"id": row.id, "kind": row.kind, "name": row.name, "status": row.status, "progress": row.progress,
            "message": row.message, "created_at": row.created_at.isoformat(timespec="milliseconds") + "Z",
            "finished_at": None if row.finished_at is None else row.finished_at.isoformat(timespec="milliseconds") + "Z",
            "request": json.loads(row.request_json), **state}


class ChildRunner:
    """What a driver may do with child jobs: submit (cache first), wait, read the outcome."""

    def __init__(self, service, studies: StudyStore, sid: str, stopping: threading.Event):
        self.service = service
        self.studies = studies
        self.sid = sid
        self.stopping = stopping

    def check(self) -> None:
        if self.stopping.is_set():
            raise StudyStopped()
        row = self.studies.row(self.sid)
        if row is not None and row.cancel_requested:
            raise StudyCancelled()

    def submit(self, spec: dict) -> dict:
        """Submit one child (served from the cache when identical); waits while the queue is full."""
        while True:
            self.check()
            try:
                return self.service.submit(spec, use_cache=True)
            except QueueFull:
                time.sleep(1.0)

    def status(self, job_id: str) -> dict | None:
        return self.service.store.get(job_id)

    def wait(self, job_ids: list[str], on_poll: Callable[[dict[str, dict]], None] | None = None) -> dict[str, dict]:
        """Until every child has finished; ``on_poll`` sees the statuses after each poll."""
        while True:
            self.check()
            jobs = {j["id"]: j for j in self.service.store.get_many(job_ids)}
            if on_poll is not None:
                on_poll(jobs)
            if all(jobs.get(i, {}).get("status") in FINISHED for i in job_ids):
                return jobs
            time.sleep(POLL_S)

    def result(self, job_id: str) -> dict:
        return self.service.load_result(job_id)

    def cancel_all(self, job_ids: list[str]) -> None:
        for job_id in job_ids:
            try:
                self.service.cancel(job_id, wait_s=0.0)
            except Exception:   # already gone: nothing to cancel
                log.debug("cancel of child %s failed", job_id, exc_info=True)


def failure_reason(job: dict) -> str:
    if job.get("status") == "cancelled":
        return job.get("message") or "cancelled"
    err = job.get("error") or {}
    return err.get("msg") or job.get("message") or job.get("status", "")


class StudyService:
    """Create, drive, read and cancel studies; one driver thread per unfinished study."""

    def __init__(self, service):
        self.service = service
        self.store = StudyStore(service.store.engine)
        self.stopping = threading.Event()
        self.threads: dict[str, threading.Thread] = {}
        self.lock = threading.Lock()
        self.owner = uuid.uuid4().hex   # this process, for the study leases

    # drivers are looked up by kind so the two modules stay independent
    def _driver(self, kind: str):
        if kind == "trade":
            from orbitdeck.execution.trades import drive_trade
            return drive_trade
        from orbitdeck.execution.design_search import drive_design
        return drive_design

    def start(self) -> None:
        self.stopping.clear()
        self._claim_unfinished()
        self.keeper = threading.Thread(target=self._keep, name="study-keeper", daemon=True)
        self.keeper.start()

    def _claim_unfinished(self) -> None:
        for sid in self.store.unfinished():
            running = sid in self.threads and self.threads[sid].is_alive()
            if not running and self.store.claim(sid, self.owner):
                self._launch(sid)

    def _keep(self) -> None:
        """Renew this process's leases; take over studies whose holder stopped renewing."""
        while not self.stopping.wait(LEASE_S / 5):
            try:
                self.store.renew(self.owner, [sid for sid, t in list(self.threads.items()) if t.is_alive()])
                self._claim_unfinished()
            except Exception:   # the database away for a moment: try again at the next beat
                log.warning("study lease renewal failed", exc_info=True)

    def stop(self, timeout_s: float = 5.0) -> None:
        self.stopping.set()
        for t in list(self.threads.values()):
            t.join(timeout_s)
        self.store.release(self.owner)

    def submit_trade(self, data: Any) -> dict:
        """Validate a trade map and its child specs (SpecError: 422), then start it."""
        from orbitdeck.execution.trades import plan
        from orbitdeck.jobs.specs.trade import parse_trade

        request = parse_trade(data)
        state, analytic = plan(request, self.service.validate)
        return self.create("trade", request.spec.name, request.spec.model_dump(mode="json"), state, analytic)

    def submit_design(self, data: Any) -> dict:
        from orbitdeck.execution.design_search import Search, trial_spec
        from orbitdeck.jobs.specs import SpecError
        from orbitdeck.jobs.specs.trade import parse_design

        request = parse_design(data)
        probe = Search(request, None, {}, None)
        for corner in (0.0, 1.0):   # both ends of every bound make valid, affordable children
            try:
                self.service.validate(trial_spec(request, probe.values([corner] * len(probe.names))))
            except SpecError as exc:
                raise SpecError([{**e, "msg": f"a trial at the {'lower' if corner == 0 else 'upper'} bounds: "
                                              f"{e['msg']}"} for e in exc.errors]) from None
        return self.create("design", request.name, request.model_dump(mode="json"), {"trials": []})

    def create(self, kind: str, name: str | None, request: dict, state: dict, analytic: bool = False) -> dict:
        sid = self.store.create(kind, name, request, state, status="succeeded" if analytic else "queued",
                                owner=None if analytic else self.owner)
        if not analytic:
            self._launch(sid)
        return self.get(sid)

    def _launch(self, sid: str) -> None:
        with self.lock:
            if sid in self.threads and self.threads[sid].is_alive():
                return
            t = threading.Thread(target=self._run, args=(sid,), name=f"study-{sid[:8]}", daemon=True)
            self.threads[sid] = t
            t.start()

    def _run(self, sid: str) -> None:
        row = self.store.row(sid)
        if row is None:
            return
        children = ChildRunner(self.service, self.store, sid, self.stopping)
        state = json.loads(row.state_json)
        try:
            self.store.save(sid, status="running", message="running")
            self._driver(row.kind)(children, json.loads(row.request_json), state,
                                   lambda st, progress, message: self.store.save(sid, st, progress=progress,
                                                                                 message=message))
        except StudyStopped:
            self.store.save(sid, state, message="interrupted by a service stop; resumes at the next start")
            return
        except StudyCancelled:
            children.cancel_all(_child_ids(state))
            self.store.save(sid, state, status="cancelled", message="cancelled: every child job was cancelled")
            return
        except Exception as exc:   # a driver bug must not kill the service: the study fails with the reason
            log.exception("study %s failed", sid)
            self.store.save(sid, state, status="failed", message=f"failed: {type(exc).__name__}: {exc}"[:500])
            return
        self.store.save(sid, state, status="succeeded", progress=1.0, message=state.get("outcome_text", "done"))

    def get(self, sid: str) -> dict:
        from orbitdeck.execution.service import JobNotFound

        row = self.store.row(sid)
        if row is None:
            raise JobNotFound(sid)
        return study_view(row)

    def cancel(self, sid: str) -> dict:
        row = self.store.row(sid)
        if row is None:
            from orbitdeck.execution.service import JobNotFound
            raise JobNotFound(sid)
        self.store.request_cancel(sid)
        held = row.lease_until is not None and row.lease_until > _now()
        if row.status in ACTIVE and sid not in self.threads and not held:   # nobody drives it: cancel here
            state = json.loads(row.state_json)
            ChildRunner(self.service, self.store, sid, self.stopping).cancel_all(_child_ids(state))
            self.store.save(sid, status="cancelled", message="cancelled: every child job was cancelled")
        end = time.monotonic() + 3.0
        while time.monotonic() < end and self.store.row(sid).status in ACTIVE:
            time.sleep(0.05)
        return self.get(sid)


def _child_ids(state: dict) -> list[str]:
    items: list[Any] = state.get("cells") or state.get("trials") or []
    return [c["job_id"] for c in items if c.get("job_id")]
