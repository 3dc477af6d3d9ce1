"""Long polling of a job's status: ``GET /api/jobs/{id}?wait_s=…`` answers when the job finishes
(woken by the store's finish notification, or by its re-read for jobs another replica finishes),
or when the wait is over with the job still queued or running."""

from __future__ import annotations

import asyncio
import threading
import time

from orbitdeck.execution.finish_watch import FinishWatch
from tests.api.conftest import submit, wait_for
from tests.api.test_live import _spec, long_job_spec


def test_a_long_poll_answers_with_the_finished_status_and_a_short_one_with_the_running_job(client):
    job = submit(client, _spec(0.5), cache=False)
    first = client.get(f"/api/jobs/{job}", params={"wait_s": 30})
    assert first.status_code == 200 and first.json()["status"] == "succeeded", first.text
    assert first.json()["finished_at"] is not None

    long = submit(client, long_job_spec(), cache=False)
    t0 = time.monotonic()
    waiting = client.get(f"/api/jobs/{long}", params={"wait_s": 0.5}).json()
    assert waiting["status"] in ("queued", "running") and time.monotonic() - t0 >= 0.5
    cancelled = client.post(f"/api/jobs/{long}/cancel").json()
    assert cancelled["status"] == "cancelled"
    assert client.get(f"/api/jobs/{long}", params={"wait_s": 30}).json()["status"] == "cancelled"

    bad = client.get(f"/api/jobs/{job}", params={"wait_s": 61})
    assert bad.status_code == 422 and bad.json()["detail"][0]["loc"] == "query.wait_s", bad.text
    assert client.get("/api/jobs/nope", params={"wait_s": 1}).status_code == 404
    wait_for(client, job)


def _status_after(delay_s: float, notify: bool, recheck_s: float, timeout_s: float) -> tuple[dict, float, int]:
    """A job that finishes ``delay_s`` after the wait starts, announced (this replica) or not (another)."""
    watch = FinishWatch(recheck_s=recheck_s)
    state = {"status": "running"}

    def finish():
        time.sleep(delay_s)
        state["status"] = "succeeded"
        if notify:
            watch.notify("j1")

    async def read():
        return dict(state)

    async def main():
        threading.Thread(target=finish, daemon=True).start()
        t0 = time.monotonic()
        job = await watch.wait("j1", timeout_s, read, lambda j: j["status"] == "succeeded")
        return job, time.monotonic() - t0, watch.waiting()

    return asyncio.run(main())


def test_the_watch_wakes_on_a_notification_and_sees_other_replicas_finishes_on_its_re_read():
    # no re-read within the 5 s wait: only the notification can end it before its timeout
    job, elapsed, left = _status_after(0.1, notify=True, recheck_s=60.0, timeout_s=5.0)
    assert job["status"] == "succeeded" and elapsed < 4.0 and left == 0
    # finished by another replica (no notification here): found by the re-read every 0.05 s
    job, elapsed, left = _status_after(0.1, notify=False, recheck_s=0.05, timeout_s=5.0)
    assert job["status"] == "succeeded" and elapsed < 4.0 and left == 0
    # neither: the wait ends at its timeout with the job still running
    job, elapsed, left = _status_after(60.0, notify=False, recheck_s=0.05, timeout_s=0.3)
    assert job["status"] == "running" and elapsed >= 0.3 and left == 0


def test_a_progress_streams_pause_ends_when_the_job_finishes():
    watch = FinishWatch()

    async def main():
        threading.Timer(0.1, watch.notify, args=("j3",)).start()
        t0 = time.monotonic()
        await watch.pause("j3", 5.0)             # woken by the finish
        woken = time.monotonic() - t0
        t0 = time.monotonic()
        await watch.pause("j4", 0.2)             # nothing finishes: the whole pause
        return woken, time.monotonic() - t0, watch.waiting()

    woken, full, left = asyncio.run(main())
    assert woken < 4.0 and full >= 0.2 and left == 0
