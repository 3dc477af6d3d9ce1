"""kill -9 the service with jobs queued and running; after a restart every job ends succeeded,
once, under its own id, and share links keep working."""

from __future__ import annotations

import time

import psutil

from tests.api.conftest import Server, submit, wait_for, wait_running
from tests.api.selftest_kind import expected_x


def test_kill9_with_queued_and_running_jobs_then_restart(tmp_path, database_url):
    srv = Server(tmp_path / "svc", database_url).start()
    try:
        with srv.client() as c:
            done_before = submit(c, {"kind": "selftest", "steps": 40, "step_s": 0.0, "value": 0.0}, cache=False)
            wait_for(c, done_before, timeout=30)
            ids = [done_before] + [
                submit(c, {"kind": "selftest", "steps": 40, "step_s": 0.05, "value": float(v)}, cache=False)
                for v in range(1, 6)
            ]
            # wait until two jobs run (the rest queued)
            running = [wait_running(c, i) for i in ids[1:3]]
            pids = [int(j["message"].rsplit("pid ", 1)[1]) for j in running]
            statuses = [c.get(f"/api/jobs/{i}").json()["status"] for i in ids]
            assert statuses[0] == "succeeded" and statuses.count("running") == 2 and statuses.count("queued") == 3
            token = c.post(f"/api/jobs/{done_before}/share").json()["token"]
        srv.kill9()
        # the workers died with the API process (no orphan keeps computing)
        end = time.monotonic() + 5
        while time.monotonic() < end and any(
            psutil.pid_exists(p) and psutil.Process(p).status() != psutil.STATUS_ZOMBIE for p in pids
        ):
            time.sleep(0.05)
        assert not any(psutil.pid_exists(p) and psutil.Process(p).status() != psutil.STATUS_ZOMBIE for p in pids)

        srv.start()
        with srv.client() as c:
            jobs = [wait_for(c, i, timeout=60) for i in ids]
            assert [j["status"] for j in jobs] == ["succeeded"] * 6
            assert [j["attempts"] for j in jobs][1:3] == [2, 2]  # the two interrupted runs were re-run
            assert [j["attempts"] for j in jobs][3:] == [1, 1, 1]
            for v, job_id in enumerate(ids):
                assert c.get(f"/api/jobs/{job_id}/result").json()["x"] == expected_x(float(v), 40)
            everything = c.get("/api/jobs", headers={"X-Admin-Token": srv.env["ORBITDECK_ADMIN_TOKEN"]}).json()
            assert sorted(j["id"] for j in everything) == sorted(ids)  # none lost, none duplicated
            assert c.get(f"/api/share/{token}").json()["status"] == "succeeded"  # links survive restarts
        result_dirs = [p for p in (srv.root / "results").glob("*/*") if p.is_dir()]
        assert sorted(p.name for p in result_dirs) == sorted(ids)  # one result per job, no partial writes
    finally:
        srv.stop()
