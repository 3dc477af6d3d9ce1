"""Jobs on a pool of local worker processes.

:class:`LocalProcessPool` takes job ids from the store (which holds the spec), keeps ``workers``
long-lived processes (``multiprocessing``, spawn context), one job at a time each, so compiled
kernels stay warm between jobs. One supervising thread per process forwards progress, enforces
the time limit, and on cancel asks the job to stop (``JobCancelled`` from its progress callback)
and kills the process if it does not within a second. A process that dies mid-job fails that job
with the reason (exit code or signal) and is replaced; the service keeps serving. The worker
writes the result files itself, then reports, and only then is the job marked succeeded.

The queue is the database: each slot claims the oldest queued job itself (:meth:`JobStore.claim_next`,
leased to this replica; a job's success and the slot's next claim are one transaction), polling
every ``poll_s`` and woken at once by a submission to this replica,
so jobs submitted through any replica run on whichever replica has a free worker. A
:class:`~orbitdeck.execution.leases.LeaseKeeper` renews the leases; every finish is conditional on
holding the lease. Jobs of a replica that died (its lease expired) are re-queued and run again,
under the same id.
"""

from __future__ import annotations

import ctypes
import json
import logging
import multiprocessing
import os
import signal
import threading
import time
from typing import Any, Iterable

from orbitdeck.execution.leases import LeasedStore, LeaseKeeper, replica_id
from orbitdeck.execution.store import JobStore
from orbitdeck.execution.worker_common import (
    CANCEL_GRACE_S,
    LIVE_HISTORY_HOLD_S,
    PROGRESS_SEND_INTERVAL_S,
    PROGRESS_STORE_INTERVAL_S,
    TimeLimitExceeded,
    describe_exit,
    import_plugins,
    integrator_failure,
    job_error_reply,
    stall_failure,
)
from orbitdeck.jobs.partials import PartialRecorder
from orbitdeck.jobs.results import ResultFiles

log = logging.getLogger("orbitdeck.executors")


def _exit_with_parent() -> None:
    """Linux: have the kernel SIGKILL this worker when the API process dies (even by kill -9)."""
    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        PR_SET_PDEATHSIG = 1
        libc.prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    except OSError:  # not Linux: the progress callback notices the closed pipe instead
        pass


class _PipeProgress:
    """The ``progress`` callback inside a worker: forwards progress, raises on cancel."""

    def __init__(self, conn, job_id: str):
        from orbitdeck.jobs.runner import JobCancelled

        self._cancelled = JobCancelled
        self.conn = conn
        self.job_id = job_id
        self.last_sent = 0.0

    def __call__(self, fraction: float, message: str = "") -> None:
        now = time.monotonic()
        if now - self.last_sent < PROGRESS_SEND_INTERVAL_S:
            return
        self.last_sent = now
        try:
            while self.conn.poll():
                msg = self.conn.recv()
                if msg[0] == "cancel" and msg[1] == self.job_id:
                    raise self._cancelled(f"job {self.job_id} cancelled")
            self.conn.send(("progress", float(fraction), str(message)[:300]))
        except (EOFError, OSError, BrokenPipeError):
            os._exit(3)  # the supervisor is gone: nobody wants this result


def _worker_main(conn, results_dir: str, plugins: list[str]) -> None:
    """Entry point of a local worker process: run jobs sent over ``conn`` until told to stop."""
    _exit_with_parent()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C goes to the API, which stops us
    import_plugins(plugins)
    from orbitdeck.jobs.runner import JobCancelled, run_job
    from orbitdeck.jobs.specs import SpecError
    from orbitdeck.execution.sweeps import summarize_result

    files = ResultFiles(results_dir)
    try:
        conn.send(("ready",))  # imports done: the supervisor starts a job's clocks only now
    except (EOFError, OSError):
        os._exit(0)
    while True:
        try:
            msg = conn.recv()
        except (EOFError, OSError):
            os._exit(0)
        if msg[0] == "stop":
            return
        if msg[0] != "run":
            continue  # a late cancel for a job that already ended
        _, job_id, spec = msg
        live = PartialRecorder(_PipeProgress(conn, job_id), results_dir, job_id,  # live histories for the page
                               hold_s=LIVE_HISTORY_HOLD_S)
        try:
            live.phase("loading kernels")
            live(0.0, "loading kernels")
            result = run_job(spec, live)
            failure = integrator_failure(result)
            if failure is not None:
                reply = ("error", *failure)
            else:
                summary = summarize_result(result)
                live.phase("writing result")
                files.write(job_id, result)
                reply = ("done", str(result.get("status", "")), summary)
        except JobCancelled:
            reply = ("cancelled",)
        except SpecError as exc:
            reply = ("error", f"invalid spec: {exc}", "")
        except Exception as exc:  # the job's own failure: reported, the worker lives on
            reply = job_error_reply(job_id, exc)
        live.close()
        try:
            conn.send(reply)
        except (EOFError, OSError):
            os._exit(0)


_UNSET = threading.Event()
WORKER_START_TIMEOUT_S = 120.0  # a fresh worker process has this long to import orbitdeck and the plugins


# ---------------------------------------------------------------------------------------------
# Local pool
# ---------------------------------------------------------------------------------------------
class _Slot(threading.Thread):
    """Supervises one worker process and the job it runs."""

    def __init__(self, pool: "LocalProcessPool", index: int):
        super().__init__(name=f"orbitdeck-worker-{index}", daemon=True)
        self.pool = pool
        self.proc = None
        self.conn = None
        self.ready = False
        self.job_id: str | None = None

    # -- process management
    def spawn(self) -> None:
        ctx = multiprocessing.get_context("spawn")
        parent, child = ctx.Pipe(duplex=True)
        proc = ctx.Process(
            target=_worker_main,
            args=(child, str(self.pool.results.root), self.pool.plugins),
            name=f"orbitdeck-worker-{self.name[-1]}",
            daemon=True,
        )
        proc.start()
        child.close()
        self.proc, self.conn = proc, parent
        self.ready = False

    def await_ready(self) -> bool:
        """Wait for a fresh process to finish its imports (its ``ready`` message), so that start-up
        time on a loaded machine never counts against a job's stall watchdog or time limit."""
        end = time.monotonic() + WORKER_START_TIMEOUT_S
        try:
            while not self.ready:
                if self.pool.stopping.is_set() or not self.proc.is_alive() or time.monotonic() > end:
                    return False
                if self.conn.poll(0.05) and self.conn.recv()[0] == "ready":
                    self.ready = True
        except (EOFError, OSError):
            return False
        return True

    def kill(self) -> None:
        if self.proc is not None:
            if self.proc.is_alive():
                self.proc.kill()
            self.proc.join(timeout=5)
        if self.conn is not None:
            self.conn.close()
        self.proc = self.conn = None

    def pid(self) -> int | None:
        return self.proc.pid if self.proc is not None else None

    # -- main loop
    def run(self) -> None:
        store, pool = self.pool.store, self.pool
        claimed = None  # the next job, when the last one's finish claimed it (one transaction)
        while not pool.stopping.is_set():
            if claimed is None:
                try:
                    claimed = store.claim_next(pool.owner)
                except Exception:  # database briefly unreachable: poll again
                    log.exception("claiming a job")
            if claimed is None:
                pool.wake.wait(pool.poll_s)
                pool.wake.clear()
                continue
            job_id, spec = claimed
            claimed = None
            self.job_id = job_id
            try:
                claimed = self._run_one(job_id, spec)
            except Exception as exc:  # supervisor bug: never leave a job "running" silently
                log.exception("supervising job %s", job_id)
                pool.leased.finish_failed(job_id, f"internal error supervising the job: {exc}",
                                          f"see the server log for job {job_id}")
                self.kill()
            finally:
                self.job_id = None
                pool.cancel_events.pop(job_id, None)
                pool.lost_events.pop(job_id, None)
        if self.conn is not None and self.proc is not None and self.proc.is_alive():
            try:
                self.conn.send(("stop",))
                self.proc.join(timeout=2)
            except OSError:
                pass
        self.kill()

    def _run_one(self, job_id: str, spec: dict) -> tuple[str, dict] | None:
        """Run one job to its end; returns the next job when its finish claimed one."""
        store, pool = self.pool.leased, self.pool
        cancel = pool.cancel_events.setdefault(job_id, threading.Event())
        if self.proc is None or not self.proc.is_alive():
            self.kill()
            self.spawn()
        if not self.await_ready():
            if pool.stopping.is_set():
                self.kill()  # the job stays "running" in the store and is re-run on restart
            elif self.proc.is_alive():
                self.kill()
                self.spawn()
                store.finish_failed(job_id, f"the worker process did not start within {WORKER_START_TIMEOUT_S:g} s",
                                    "the machine is overloaded or the plugin imports hang; see the server log")
            else:
                self._crashed(job_id)
            return
        try:
            self.conn.send(("run", job_id, spec))
        except OSError:
            self._crashed(job_id)
            return
        deadline = time.monotonic() + pool.time_limit_s
        last_store = 0.0
        pending: tuple[float, str] | None = None
        last_seen: tuple[float, str] = (0.0, "")
        last_advance = time.monotonic()
        while True:
            if pool.stopping.is_set():
                self.kill()  # the job stays "running" in the store and is re-run on restart
                return
            if pool.lost_events.get(job_id, _UNSET).is_set():
                self.kill()  # reclaimed by another replica (our lease lapsed): it runs there now
                self.spawn()
                return
            try:
                ready = self.conn.poll(0.05)
                msg = self.conn.recv() if ready else None
            except (EOFError, OSError):
                self._crashed(job_id)
                return
            if msg is not None:
                kind = msg[0]
                if kind == "progress":
                    pending = (msg[1], msg[2])
                    if pending != last_seen:
                        last_seen, last_advance = pending, time.monotonic()
                elif kind == "done":
                    _, claimed = store.finish_succeeded_and_claim_next(job_id, job_id, msg[1], msg[2])
                    return claimed
                elif kind == "error":
                    store.finish_failed(job_id, msg[1], msg[2])
                    return
                elif kind == "cancelled":
                    store.finish_cancelled(job_id, "cancelled by request")
                    return
            elif not self.proc.is_alive():
                self._crashed(job_id)
                return
            now = time.monotonic()
            if now - last_store >= PROGRESS_STORE_INTERVAL_S:
                if pending is not None:
                    flagged = store.set_progress(job_id, pending[0], pending[1])
                    pending = None
                else:
                    row = store.row(job_id)
                    flagged = bool(row and row.cancel_requested)
                last_store = now
                if flagged:
                    cancel.set()
            if cancel.is_set():
                self._stop_for_cancel(job_id)
                return
            if pool.stall_s and now - last_advance > pool.stall_s:
                self.kill()
                self.spawn()
                store.finish_failed(job_id, *stall_failure(pool.stall_s, spec, last_seen[0]))
                return
            if now > deadline:
                self.kill()
                self.spawn()
                store.finish_failed(
                    job_id,
                    f"time limit of {pool.time_limit_s:g} s exceeded; the worker process was stopped",
                    "the service's per-job limit is ORBITDECK_JOB_TIME_LIMIT_S; shorten duration_days "
                    "or raise output_step_s",
                )
                return

    def _stop_for_cancel(self, job_id: str) -> None:
        store = self.pool.leased
        try:
            self.conn.send(("cancel", job_id))
            end = time.monotonic() + CANCEL_GRACE_S
            while time.monotonic() < end:
                if self.conn.poll(0.05):
                    msg = self.conn.recv()
                    if msg[0] == "cancelled":
                        store.finish_cancelled(job_id, "cancelled by request; the job stopped")
                        return
                    if msg[0] == "done":
                        store.finish_succeeded(job_id, job_id, msg[1], msg[2])
                        return
                    if msg[0] == "error":
                        store.finish_failed(job_id, msg[1], msg[2])
                        return
        except (EOFError, OSError):
            pass
        self.kill()
        self.spawn()
        store.finish_cancelled(job_id, "cancelled by request; the worker process was killed")

    def _crashed(self, job_id: str) -> None:
        proc = self.proc
        if proc is not None:
            proc.join(timeout=2)
        reason = describe_exit(proc.exitcode if proc is not None else None)
        self.kill()
        self.pool.leased.finish_failed(
            job_id,
            f"the worker process died while running the job ({reason})",
            "the process running this job ended abruptly (killed, out of memory, or a crash in "
            "compiled code); the service replaced it and keeps serving. Re-submit to retry.",
        )
        if not self.pool.stopping.is_set():
            self.spawn()


class LocalProcessPool:
    """``workers`` separate processes on this machine (spawn context), claiming jobs from the store."""

    def __init__(
        self,
        store: JobStore,
        results: ResultFiles,
        workers: int = 2,
        time_limit_s: float = 3600.0,
        plugins: Iterable[str] = (),
        stall_s: float = 0.0,
        owner: str | None = None,
        poll_s: float = 0.25,
    ):
        self.store = store
        self.results = results
        self.time_limit_s = time_limit_s
        self.stall_s = stall_s  # watchdog: fail a job without progress for this long (0 = off)
        self.plugins = list(plugins)
        self.owner = owner or replica_id()
        self.leased = LeasedStore(store, self.owner)
        self.poll_s = poll_s
        self.wake = threading.Event()
        self.cancel_events: dict[str, threading.Event] = {}
        self.lost_events: dict[str, threading.Event] = {}
        self.stopping = threading.Event()
        self.slots = [_Slot(self, i) for i in range(workers)]
        self.keeper = LeaseKeeper(
            store,
            self.owner,
            running=lambda: [s.job_id for s in self.slots if s.job_id is not None],
            on_cancel=self.cancel,
            on_lost=lambda job_id: self.lost_events.setdefault(job_id, threading.Event()).set(),
            on_requeued=self.wake.set,
        )

    def start(self, queued_ids: Iterable[str] = ()) -> None:
        """Start the workers; they claim the queued jobs (``queued_ids`` are in the store already)."""
        for slot in self.slots:
            slot.spawn()
        for slot in self.slots:
            slot.start()
        self.keeper.start()

    def submit(self, job_id: str) -> None:
        self.wake.set()  # the job is in the store: an idle slot of this replica claims it now

    def cancel(self, job_id: str) -> None:
        self.cancel_events.setdefault(job_id, threading.Event()).set()

    def stop(self) -> None:
        self.stopping.set()
        self.keeper.stop()
        self.wake.set()
        for slot in self.slots:
            if slot.is_alive():
                slot.join(timeout=10)
            slot.kill()

    def describe(self) -> dict:
        return {
            "executor": "local",
            "replica": self.owner,
            "workers": len(self.slots),
            "worker_pids": [s.pid() for s in self.slots],
            "busy": sum(1 for s in self.slots if s.job_id is not None),
        }
