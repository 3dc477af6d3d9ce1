"""Jobs as tasks on a ``dask.distributed`` scheduler (workers may be on other machines).

Progress and the live histories' records travel as worker events (``log_event``) to the client
(which appends the records to the job's partial file on the results volume), cancellation as a
``distributed.Event`` the job's progress callback checks; results come back to the API process,
which writes the files (on the results volume every replica reads).

The queue is the database: a dispatcher thread claims queued jobs (:meth:`JobStore.claim_next`,
leased to this replica) while fewer than ``in_flight`` of its tasks are on the cluster (default:
the cluster's worker threads), so several replicas share one Dask cluster without any of them
holding the whole queue. A :class:`~orbitdeck.execution.leases.LeaseKeeper` renews the leases and
passes on cancels requested through any replica.
"""

from __future__ import annotations

import json
import logging
import threading
import time
import uuid
from concurrent.futures import ThreadPoolExecutor
from typing import Any, Iterable

from orbitdeck.execution.leases import LeasedStore, LeaseKeeper, replica_id
from orbitdeck.execution.store import JobStore
from orbitdeck.execution.worker_common import (
    DASK_CANCEL_CHECK_S,
    LIVE_HISTORY_HOLD_S,
    PROGRESS_STORE_INTERVAL_S,
    TimeLimitExceeded,
    import_plugins,
    integrator_failure,
    job_error_reply,
    stall_failure,
)
from orbitdeck.jobs.partials import PartialSender, append_partial, remove_partial
from orbitdeck.jobs.results import ResultFiles

log = logging.getLogger("orbitdeck.executors")

_PROGRESS_TOPIC = "orbitdeck-progress"


def _cancel_event_name(job_id: str) -> str:
    return f"orbitdeck-cancel-{job_id}"


def dask_run_job(job_id: str, spec: dict, plugins: list[str], time_limit_s: float):
    """The Dask task: run one job on a Dask worker; returns (result_status, summary, result)."""
    from distributed import Event, get_worker

    import_plugins(plugins)
    from orbitdeck.jobs.runner import JobCancelled, run_job
    from orbitdeck.execution.sweeps import summarize_result

    worker = get_worker()
    worker.log_event(_PROGRESS_TOPIC, {"job_id": job_id, "event": "started", "worker": worker.address})
    cancel = Event(_cancel_event_name(job_id))
    deadline = time.monotonic() + time_limit_s
    state = {"sent": 0.0, "checked": 0.0}

    def progress(fraction: float, message: str = "") -> None:
        now = time.monotonic()
        if now > deadline:
            raise TimeLimitExceeded(f"time limit of {time_limit_s:g} s exceeded")
        if now - state["checked"] >= DASK_CANCEL_CHECK_S:
            state["checked"] = now
            if cancel.is_set():
                raise JobCancelled(f"job {job_id} cancelled")
        if now - state["sent"] >= PROGRESS_STORE_INTERVAL_S:
            state["sent"] = now
            worker.log_event(
                _PROGRESS_TOPIC,
                {"job_id": job_id, "event": "progress", "fraction": float(fraction), "message": str(message)[:300]},
            )

    live = PartialSender(progress, lambda record: worker.log_event(
        _PROGRESS_TOPIC, {"job_id": job_id, "event": "partial", "record": record}),
        hold_s=LIVE_HISTORY_HOLD_S)  # live histories for the page
    try:
        live.phase("loading kernels")
        result = run_job(spec, live)
    except JobCancelled:
        return ("__cancelled__", None, None)
    return (str(result.get("status", "")), summarize_result(result), result)


class DaskExecutor:
    """Jobs as tasks on a ``dask.distributed`` scheduler at ``address``."""

    def __init__(
        self,
        store: JobStore,
        results: ResultFiles,
        address: str,
        time_limit_s: float = 3600.0,
        plugins: Iterable[str] = (),
        stall_s: float = 0.0,
        owner: str | None = None,
        poll_s: float = 0.25,
        in_flight: int = 0,
    ):
        self.owner = owner or replica_id()
        self.store = LeasedStore(store, self.owner)
        self.results = results
        self.address = address
        self.poll_s = poll_s
        self.in_flight = in_flight  # most tasks of this replica on the cluster at once (0: its worker threads)
        self.wake = threading.Event()
        self.time_limit_s = time_limit_s
        self.stall_s = stall_s
        self.advanced: dict[str, tuple[float, float, str]] = {}  # job -> (time, fraction, message)
        self.plugins = list(plugins)
        self.client = None
        self.futures: dict[str, Any] = {}
        self.started: dict[str, float] = {}
        self.workers_of: dict[str, str] = {}
        self.progress: dict[str, tuple[float, str]] = {}
        self.lock = threading.Lock()
        self.stopping = threading.Event()
        self.finishers = ThreadPoolExecutor(max_workers=4, thread_name_prefix="orbitdeck-dask-finish")
        self.watchdog = threading.Thread(target=self._watch, name="orbitdeck-dask-watchdog", daemon=True)
        self.dispatcher = threading.Thread(target=self._dispatch, name="orbitdeck-dask-dispatch", daemon=True)
        self.keeper = LeaseKeeper(
            store,
            self.owner,
            running=self._running_ids,
            on_cancel=self.cancel,
            on_lost=self._lost,
            on_requeued=self.wake.set,
        )

    def start(self, queued_ids: Iterable[str] = ()) -> None:
        """Connect, then claim queued jobs (``queued_ids`` are in the store already) as the cluster has room."""
        from distributed import Client

        self.client = Client(self.address, timeout=30, set_as_default=False)
        self.client.subscribe_topic(_PROGRESS_TOPIC, self._on_event)
        self.watchdog.start()
        self.dispatcher.start()
        self.keeper.start()

    def submit(self, job_id: str) -> None:
        self.wake.set()  # the job is in the store: the dispatcher claims it when the cluster has room

    def _capacity(self) -> int:
        if self.in_flight:
            return self.in_flight
        try:
            workers = self.client.scheduler_info(n_workers=-1).get("workers", {})
            return max(1, sum(int(w.get("nthreads", 1)) for w in workers.values()))
        except Exception:
            return 1

    def _dispatch(self) -> None:
        capacity, checked = 1, 0.0
        while not self.stopping.is_set():
            now = time.monotonic()
            if now - checked > 5.0:
                capacity, checked = self._capacity(), now
            claimed = None
            if len(self.futures) < capacity:
                try:
                    claimed = self.store.claim_next(self.owner)
                except Exception:
                    log.exception("claiming a job")
            if claimed is None:
                self.wake.wait(self.poll_s)
                self.wake.clear()
                continue
            job_id, spec = claimed
            try:
                self._submit_task(job_id, spec)
            except Exception as exc:  # scheduler unreachable: the job fails with the reason, not silently
                log.exception("submitting job %s to Dask", job_id)
                self.store.finish_failed(job_id, f"could not submit the job to the Dask scheduler: {exc}",
                                         f"scheduler {self.address}")

    def _submit_task(self, job_id: str, spec: dict) -> None:
        fut = self.client.submit(
            dask_run_job,
            job_id,
            spec,
            self.plugins,
            self.time_limit_s,
            key=f"orbitdeck-{job_id}-{uuid.uuid4().hex[:8]}",
            pure=False,
        )
        with self.lock:
            self.futures[job_id] = fut
        fut.add_done_callback(lambda f, jid=job_id: self.finishers.submit(self._finish, jid, f))

    def _running_ids(self) -> list[str]:
        with self.lock:
            return list(self.futures)

    def _lost(self, job_id: str) -> None:
        """Another replica reclaimed the job (our lease lapsed): stop our task, commit nothing."""
        with self.lock:
            fut = self.futures.pop(job_id, None)
        self._signal_cancel(job_id)
        if fut is not None:
            fut.cancel()

    def _on_event(self, event) -> None:
        _, msg = event
        job_id = msg.get("job_id")
        with self.lock:
            if job_id not in self.futures:
                return
            if msg.get("event") == "partial":
                record = msg.get("record")
            elif msg.get("event") == "started":
                self.workers_of[job_id] = msg.get("worker", "")
                first = job_id not in self.started
                self.started[job_id] = time.monotonic()
                self.advanced[job_id] = (time.monotonic(), 0.0, "")
            else:
                seen = (msg.get("fraction", 0.0), msg.get("message", ""))
                self.progress[job_id] = seen
                if self.advanced.get(job_id, (0.0, None, None))[1:] != seen:
                    self.advanced[job_id] = (time.monotonic(), *seen)
                return
        if msg.get("event") == "partial":  # the first record of a run ("loading kernels") starts the file afresh
            if isinstance(record, dict):
                append_partial(self.results.root, job_id, record, truncate=record.get("phase") == "loading kernels")
            return
        if first:
            self.finishers.submit(self._mark_started, job_id)

    def _mark_started(self, job_id: str) -> None:
        row = self.store.row(job_id)
        if row is None or row.status != "running" or row.cancel_requested:  # cancelled while in Dask's queue
            self._signal_cancel(job_id)

    def _signal_cancel(self, job_id: str) -> None:
        from distributed import Event

        try:
            Event(_cancel_event_name(job_id), client=self.client).set()
        except Exception:  # scheduler gone: the future's cancel below still applies
            log.exception("setting the cancel event of %s", job_id)
        fut = self.futures.get(job_id)
        if fut is not None:
            fut.cancel()

    def _finish(self, job_id: str, fut) -> None:
        try:
            self._record_outcome(job_id, fut)
        finally:  # the live histories end with the job, however it ended
            remove_partial(self.results.root, job_id)

    def _record_outcome(self, job_id: str, fut) -> None:
        with self.lock:
            if self.futures.get(job_id) is not fut:
                return
            self.futures.pop(job_id, None)
            self.started.pop(job_id, None)
            self.progress.pop(job_id, None)
            self.workers_of.pop(job_id, None)
            self.advanced.pop(job_id, None)
        row = self.store.row(job_id)
        if row is None or row.status != "running" or row.lease_owner != self.owner:
            return
        if fut.cancelled():
            self.store.finish_cancelled(job_id, "cancelled by request")
            return
        try:
            status, summary, result = fut.result()
        except TimeLimitExceeded as exc:
            self.store.finish_failed(job_id, str(exc), "the service's per-job limit is ORBITDECK_JOB_TIME_LIMIT_S")
            return
        except Exception as exc:
            _, msg, diagnostic = job_error_reply(job_id, exc)
            self.store.finish_failed(job_id, msg, diagnostic)
            return
        if status == "__cancelled__":
            self.store.finish_cancelled(job_id, "cancelled by request; the job stopped")
            return
        failure = integrator_failure(result)
        if failure is not None:
            self.store.finish_failed(job_id, *failure)
            return
        try:
            append_partial(self.results.root, job_id, {"phase": "writing result", "wall": time.time()})
            self.results.write(job_id, result)
        except Exception as exc:
            log.exception("writing the result of job %s", job_id)
            self.store.finish_failed(job_id, f"could not write the result: {exc}", f"see the server log for job {job_id}")
            return
        self.store.finish_succeeded(job_id, job_id, status, summary)

    def cancel(self, job_id: str) -> None:
        self.finishers.submit(self._signal_cancel, job_id)

    def _watch(self) -> None:
        """Flush progress to the store, pass on cancel flags, enforce the time limit."""
        while not self.stopping.wait(PROGRESS_STORE_INTERVAL_S):
            with self.lock:
                progress = dict(self.progress)
                self.progress.clear()
                started = dict(self.started)
                advanced = dict(self.advanced)
            for job_id, (fraction, message) in progress.items():
                if self.store.set_progress(job_id, fraction, message):
                    self._signal_cancel(job_id)
            now = time.monotonic()
            for job_id, (t_adv, fraction, _) in advanced.items():
                if self.stall_s and now - t_adv > self.stall_s and job_id in started:
                    self._signal_cancel(job_id)
                    row = self.store.row(job_id)
                    spec = json.loads(row.spec_json) if row is not None else {}
                    self.store.finish_failed(job_id, *stall_failure(self.stall_s, spec, fraction))
                    with self.lock:
                        self.started.pop(job_id, None)
                        self.advanced.pop(job_id, None)
                    started.pop(job_id, None)
            for job_id, t0 in started.items():
                if now - t0 > self.time_limit_s + 30.0:  # the task ignored its own deadline
                    self._signal_cancel(job_id)
                    worker = self.workers_of.get(job_id)
                    self.store.finish_failed(
                        job_id,
                        f"time limit of {self.time_limit_s:g} s exceeded; the Dask task was cancelled",
                        f"worker {worker}",
                    )
                    with self.lock:
                        self.started.pop(job_id, None)

    def stop(self) -> None:
        self.stopping.set()
        self.keeper.stop()
        self.wake.set()
        if self.client is not None:
            try:
                self.client.close(timeout=5)
            except Exception:
                pass
        self.finishers.shutdown(wait=False, cancel_futures=True)

    def describe(self) -> dict:
        info: dict[str, Any] = {"executor": "dask", "scheduler": self.address, "replica": self.owner,
                                "in_flight": len(self.futures)}
        try:
            info["workers"] = len(self.client.scheduler_info(n_workers=-1).get("workers", {}))
        except Exception:
            info["workers"] = None
        return info
