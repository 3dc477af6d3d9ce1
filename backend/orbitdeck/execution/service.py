"""The job service: what the REST API does with a spec, in plain Python.

Validate (``parse_spec``), refuse absurd cost, serve identical specs from the cache, refuse
when the queue is full, commit the job, hand its id to the executor. The API layer only
translates HTTP to these calls and these exceptions to status codes.
"""

from __future__ import annotations

import asyncio
import json
import time
from pathlib import Path
from typing import Any

from orbitdeck.execution.cache import code_version, spec_hash
from orbitdeck.execution.finish_watch import FinishWatch
from orbitdeck.execution.costguard import check_cost
from orbitdeck.jobs.results import ResultFiles
from orbitdeck.jobs.specs import SpecError, parse_spec
from orbitdeck.jobs.specs.common import computation_error
from orbitdeck.execution.store import FINISHED, JobStore, QueueFull
from orbitdeck.execution import sweeps

__all__ = ["JobNotFound", "JobService", "QueueFull", "ResultGone", "ResultNotReady"]


class JobNotFound(LookupError):
    pass


class ResultNotReady(RuntimeError):
    pass


class ResultGone(LookupError):
    """A succeeded job whose result files are no longer on disk (deleted, or another machine's disk)."""


PARTIAL_WRITE_AGE_S = 600.0  # a result write takes seconds; an older temporary folder is a dead writer's

GONE_MESSAGE = (
    "the result of this job is no longer on the server (its result files were deleted); the job's spec "
    "is still available (export/spec): submit it again to recompute the result"
)


class JobService:
    def __init__(
        self,
        store: JobStore,
        results: ResultFiles,
        executor,
        *,
        cost_budget: float,
        queue_limit: int,
        max_sweep_children: int = 500,
    ):
        self.store = store
        self.results = results
        self.executor = executor
        self.cost_budget = cost_budget
        self.queue_limit = queue_limit
        self.max_sweep_children = max_sweep_children
        self.code_version = code_version()
        self.finishes = FinishWatch()
        store.add_finish_listener(self.finishes.notify)

    def start(self) -> None:
        """Re-queue the jobs of dead replicas (expired leases; this replica's own from before a
        restart), remove partial result writes no live replica can own, and start the executor,
        which claims queued jobs from the store."""
        queued = self.store.recover(getattr(self.executor, "owner", None))
        self.results.remove_partial_writes(self._still_writing)
        self.executor.start(queued)

    def _still_writing(self, job_id: str, age_s: float) -> bool:
        """A partial write may still be in progress only for a job running (under another
        replica's live lease) and only for a while: a write takes seconds."""
        row = self.store.row(job_id)
        return row is not None and row.status == "running" and age_s < PARTIAL_WRITE_AGE_S

    def stop(self) -> None:
        self.executor.stop()

    # ---- submission ------------------------------------------------------------------------
    def validate(self, data: Any):
        if isinstance(data, dict) and not isinstance(data.get("kind"), (str, type(None))):
            raise SpecError.single("kind", data.get("kind"), "must be a string naming the job kind")
        try:
            model = parse_spec(data)
            check_cost(model, self.cost_budget)
        except (ArithmeticError, TypeError) as exc:
            raise computation_error(exc, data) from None
        return model

    def _hash(self, spec: dict) -> str:
        try:
            return spec_hash(spec, self.code_version)
        except (TypeError, ValueError) as exc:  # e.g. a non-finite number a spec model let through
            raise SpecError.single("(spec)", None, f"the spec cannot be stored as JSON ({exc}); "
                                   "allowed: finite numbers, strings, booleans, lists and objects") from None

    def submit(self, data: Any, use_cache: bool = True) -> dict:
        model = self.validate(data)
        spec = model.model_dump(mode="json")
        key = self._hash(spec)
        if use_cache:
            cached = self.store.find_cached(key)
            if cached is not None and self.results.exists(cached.result_key):
                return self.store.create_job(spec, key, cached=cached)
        job = self.store.create_job(spec, key, queue_limit=self.queue_limit)
        self.executor.submit(job["id"])
        return job

    def submit_sweep(self, data: Any) -> dict:
        try:
            request = sweeps.parse_sweep(data)
        except (ArithmeticError, TypeError) as exc:
            raise computation_error(exc, data) from None
        n_cases = len(request.values or []) if request.values is not None else None
        if request.grid is not None:
            n_cases = 1
            for v in request.grid.values():
                n_cases *= len(v)
        if request.random is not None:
            n_cases = request.samples
        if n_cases > self.max_sweep_children:
            raise SpecError.single(
                "(sweep)", n_cases, f"a sweep may have at most {self.max_sweep_children} cases; got {n_cases}"
            )
        try:
            cases = sweeps.expand(request)
        except (ArithmeticError, TypeError) as exc:
            raise computation_error(exc, data) from None
        children = []
        for i, (params, model) in enumerate(cases):
            try:
                check_cost(model, self.cost_budget)
            except (ArithmeticError, TypeError) as exc:
                raise computation_error(exc, model.model_dump(mode="json")) from None
            except SpecError as exc:
                raise SpecError([{**e, "msg": f"sweep case {i}: {e['msg']}"} for e in exc.errors]) from None
            spec = model.model_dump(mode="json")
            children.append((spec, self._hash(spec)))
        definition = request.model_dump(mode="json")
        sweep = self.store.create_sweep(definition, [p for p, _ in cases], children, queue_limit=self.queue_limit)
        for job_id in sweep["job_ids"]:
            self.executor.submit(job_id)
        return sweep

    # ---- reading ---------------------------------------------------------------------------
    def status(self, job_id: str) -> dict:
        job = self.store.get(job_id)
        if job is None:
            raise JobNotFound(job_id)
        return job

    async def wait_finished(self, job_id: str, timeout_s: float) -> dict:
        """The job's status once it has finished, or after ``timeout_s`` (long polling)."""
        return await self.finishes.wait(job_id, timeout_s, lambda: asyncio.to_thread(self.status, job_id),
                                        lambda job: job["status"] in FINISHED)

    def result_key(self, job_id: str) -> str:
        row = self.store.row(job_id)
        if row is None:
            raise JobNotFound(job_id)
        if row.status != "succeeded" or not row.result_key:
            detail = f"this job is {row.status}; its result is available once it has succeeded"
            if row.error_msg:
                detail += f" (error: {row.error_msg})"
            raise ResultNotReady(detail)
        if not self.results.exists(row.result_key):
            raise ResultGone(GONE_MESSAGE)
        return row.result_key

    def result_file(self, job_id: str) -> Path:
        return self.results.full_path(self.result_key(job_id))

    def result_json(self, job_id: str, max_points: int | None) -> bytes | Path:
        """Bytes of the downsampled result, or the full result file's path."""
        key = self.result_key(job_id)
        try:
            if max_points is None or max_points >= self.results.sample_count(key):
                return self.results.full_path(key)  # nothing to cut: streamed from disk as it is
            return self.results.downsampled_json(key, max_points)
        except FileNotFoundError:  # deleted meanwhile
            raise ResultGone(GONE_MESSAGE) from None

    def result_source(self, job_id: str):
        """The result as an :class:`orbitdeck.jobs.exports.ResultSource` over its files (memory-mapped)."""
        from orbitdeck.jobs.exports import ResultSource

        try:
            return ResultSource.from_folder(self.results.folder(self.result_key(job_id)))
        except FileNotFoundError:
            raise ResultGone(GONE_MESSAGE) from None

    def load_result(self, job_id: str) -> dict:
        try:
            return self.results.load(self.result_key(job_id))
        except FileNotFoundError:
            raise ResultGone(GONE_MESSAGE) from None

    # ---- control ---------------------------------------------------------------------------
    def cancel(self, job_id: str, wait_s: float = 3.0) -> dict:
        status = self.store.request_cancel(job_id)
        if status is None:
            raise JobNotFound(job_id)
        if status == "running":
            self.executor.cancel(job_id)
            end = time.monotonic() + wait_s
            while time.monotonic() < end:
                job = self.store.get(job_id)
                if job["status"] in FINISHED:
                    return job
                time.sleep(0.05)
        return self.status(job_id)

    # ---- share links -----------------------------------------------------------------------
    def share(self, job_id: str) -> str:
        if self.store.row(job_id) is None:
            raise JobNotFound(job_id)
        return self.store.create_share(job_id)

    def shared_job_id(self, token: str) -> str:
        job_id = self.store.job_for_share(token)
        if job_id is None:
            raise JobNotFound("share link")
        return job_id

    # ---- sweeps ----------------------------------------------------------------------------
    def sweep(self, sweep_id: str) -> dict:
        data = self.store.get_sweep(sweep_id)
        if data is None:
            raise JobNotFound(sweep_id)
        children = []
        for row in data["jobs"]:
            children.append(
                {
                    "id": row.id,
                    "status": row.status,
                    "progress": row.progress,
                    "summary": json.loads(row.summary_json) if row.summary_json else None,
                }
            )
        statuses = [c["status"] for c in children]
        progress = sum(1.0 if c["status"] in FINISHED else c["progress"] for c in children) / max(len(children), 1)
        return {
            "id": data["id"],
            "status": sweeps.sweep_status(statuses),
            "progress": progress,
            "created_at": data["created_at"],
            "job_ids": data["job_ids"],
            "parameters": data["parameters"],
            "aggregate": sweeps.aggregate(data["parameters"], children),
        }
