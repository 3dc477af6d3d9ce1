"""This replica's side of the job leases: its id, and the heartbeat thread that keeps its claims.

Every ``lease_s / 3`` the :class:`LeaseKeeper` renews the leases of the jobs this replica runs
(one ``UPDATE``), passes on cancels requested through any replica (the ``cancel_requested``
flag in the row), and tells the executor about jobs it no longer holds (reclaimed after a stall
longer than the lease) so it stops them. Every ``lease_s / 2`` it re-queues the jobs of replicas
whose leases expired (they died) and wakes the executor's claimers.
"""

from __future__ import annotations

import logging
import os
import socket
import threading
import uuid
from typing import Callable, Iterable

from orbitdeck.execution.store import JobStore

log = logging.getLogger("orbitdeck.executors")


def replica_id(configured: str | None = None) -> str:
    """``ORBITDECK_REPLICA_ID`` when set (stable across restarts of one replica: its own leases
    from before a restart are reclaimed at once), else unique per process (host, pid, random)."""
    if configured:
        return configured
    return f"{socket.gethostname()}-{os.getpid()}-{uuid.uuid4().hex[:6]}"


class LeaseKeeper(threading.Thread):
    def __init__(
        self,
        store: JobStore,
        owner: str,
        *,
        running: Callable[[], Iterable[str]],
        on_cancel: Callable[[str], None],
        on_lost: Callable[[str], None],
        on_requeued: Callable[[], None],
    ):
        super().__init__(name="orbitdeck-lease-keeper", daemon=True)
        self.store = store
        self.owner = owner
        self.running = running
        self.on_cancel = on_cancel
        self.on_lost = on_lost
        self.on_requeued = on_requeued
        self.stopping = threading.Event()
        self.renew_s = store.lease_s / 3.0
        self.reclaim_s = store.lease_s / 2.0

    def run(self) -> None:
        next_reclaim = 0.0
        elapsed = 0.0
        while not self.stopping.wait(min(self.renew_s, 1.0)):
            elapsed += min(self.renew_s, 1.0)
            try:
                self.beat()
                if elapsed >= next_reclaim:
                    next_reclaim = elapsed + self.reclaim_s
                    if self.store.reclaim_expired():
                        self.on_requeued()
            except Exception:  # database briefly unreachable: try again next beat
                log.exception("lease heartbeat of %s", self.owner)

    def beat(self) -> None:
        local = set(self.running())
        held, cancels = self.store.renew(self.owner)
        for job_id in cancels & local:
            self.on_cancel(job_id)
        for job_id in local - held:
            row = self.store.row(job_id)
            if row is None or row.status == "queued" or (row.status == "running" and row.lease_owner != self.owner):
                log.warning("job %s: lease lost by %s (reclaimed meanwhile); stopping it here", job_id, self.owner)
                self.on_lost(job_id)

    def stop(self) -> None:
        self.stopping.set()


class LeasedStore:
    """The store as one lease owner uses it: its finishes only apply while it holds the job's lease."""

    def __init__(self, store: JobStore, owner: str):
        self.store = store
        self.owner = owner

    def __getattr__(self, name):
        return getattr(self.store, name)

    def finish_succeeded(self, job_id: str, result_key: str, result_status: str, summary: dict) -> bool:
        return self.store.finish_succeeded(job_id, result_key, result_status, summary, owner=self.owner)

    def finish_succeeded_and_claim_next(self, job_id: str, result_key: str, result_status: str, summary: dict):
        return self.store.finish_succeeded_and_claim_next(job_id, result_key, result_status, summary, owner=self.owner)

    def finish_failed(self, job_id: str, msg: str, diagnostic: str = "") -> bool:
        return self.store.finish_failed(job_id, msg, diagnostic, owner=self.owner)

    def finish_cancelled(self, job_id: str, message: str = "cancelled") -> bool:
        return self.store.finish_cancelled(job_id, message, owner=self.owner)
