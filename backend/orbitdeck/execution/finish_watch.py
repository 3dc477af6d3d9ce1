"""Waiting for a job to finish without polling: ``GET /api/jobs/{id}?wait_s=…`` answers the moment
the job ends instead of at the client's next poll, and a progress stream (SSE) sends its ``done``
event then rather than at its next 0.25 s poll.

The store calls :meth:`FinishWatch.notify` after it commits a job's final status (see
:meth:`orbitdeck.execution.store.JobStore.add_finish_listener`), from whichever thread did it (a
local pool's supervisor, the Dask executor's follower, a cancel request). A waiter registers
before it reads the status, so a finish between the read and the wait still wakes it. A job that
another API replica runs finishes in that replica's process: the waiter reads the store again
every ``recheck_s`` so it learns of that too, just later.
"""

from __future__ import annotations

import asyncio
import threading
from typing import Awaitable, Callable

RECHECK_S = 0.25  # re-read the store this often while waiting (jobs finished by another replica)


class FinishWatch:
    def __init__(self, recheck_s: float = RECHECK_S):
        self.recheck_s = recheck_s
        self._lock = threading.Lock()
        self._waiters: dict[str, list[tuple[asyncio.AbstractEventLoop, asyncio.Event]]] = {}

    def notify(self, job_id: str) -> None:
        """The job has finished (called after the commit, from any thread)."""
        with self._lock:
            waiters = self._waiters.pop(job_id, ())
        for loop, event in waiters:
            try:
                loop.call_soon_threadsafe(event.set)
            except RuntimeError:  # that event loop has closed meanwhile: nobody is waiting there
                pass

    def _register(self, job_id: str) -> asyncio.Event:
        event = asyncio.Event()
        with self._lock:
            self._waiters.setdefault(job_id, []).append((asyncio.get_running_loop(), event))
        return event

    def _unregister(self, job_id: str, event: asyncio.Event) -> None:
        with self._lock:
            left = [w for w in self._waiters.get(job_id, ()) if w[1] is not event]
            if left:
                self._waiters[job_id] = left
            else:
                self._waiters.pop(job_id, None)

    def waiting(self) -> int:
        with self._lock:
            return sum(len(w) for w in self._waiters.values())

    async def wait(self, job_id: str, timeout_s: float, read: Callable[[], Awaitable[dict]],
                   finished: Callable[[dict], bool]) -> dict:
        """``read()`` (the job's status) once it is ``finished``, or when ``timeout_s`` is over."""
        loop = asyncio.get_running_loop()
        end = loop.time() + timeout_s
        while True:
            event = self._register(job_id)
            try:
                job = await read()
                remaining = end - loop.time()
                if finished(job) or remaining <= 0:
                    return job
                await _notified(event, min(remaining, self.recheck_s))
            finally:
                self._unregister(job_id, event)

    async def pause(self, job_id: str, seconds: float) -> None:
        """Sleep ``seconds``, or less if the job finishes meanwhile (a progress stream's poll)."""
        event = self._register(job_id)
        try:
            await _notified(event, seconds)
        finally:
            self._unregister(job_id, event)


async def _notified(event: asyncio.Event, timeout_s: float) -> None:
    try:
        await asyncio.wait_for(event.wait(), timeout_s)
    except asyncio.TimeoutError:
        pass
