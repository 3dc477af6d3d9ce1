"""Two ``orbitdeck serve`` replicas on one PostgreSQL and one shared results folder: either accepts
work and runs anyone's; a cancel through one stops a job running under the other; 200 jobs
round-robin, one replica killed with SIGKILL mid-run: every job ends once; counting executions in
the job kind itself, every job ran exactly once except the few the dead replica held at its death,
which the survivor ran again exactly once; the survivor serves results and share links."""

from __future__ import annotations

import threading
import time
from collections import defaultdict

import httpx
from sqlalchemy import create_engine, text

from orbitdeck.execution.store import engine_url
from tests.api.conftest import Server, submit, wait_for, wait_running
from tests.api.selftest_kind import expected_x

N_JOBS = 200
STEPS = 4


def _statuses(client: httpx.Client, ids: list[str]) -> list[dict]:
    out = []
    for k in range(0, len(ids), 150):
        r = client.get("/api/jobs", params={"ids": ",".join(ids[k:k + 150])})
        assert r.status_code == 200, r.text
        out += r.json()
    return out


def _executions(path) -> dict[str, list[tuple[str, int]]]:
    runs: dict[str, list[tuple[str, int]]] = defaultdict(list)
    for line in path.read_text().splitlines():
        event, name, pid = line.split()
        runs[name].append((event, int(pid)))
    return runs


def test_two_replicas_share_the_queue_cancel_across_and_survive_a_kill9(postgres, tmp_path):
    url = postgres.create_database("replicas")
    record = tmp_path / "executions.log"
    common = dict(ORBITDECK_RESULTS_DIR=tmp_path / "results", ORBITDECK_LEASE_S=3, ORBITDECK_WORKERS=2,
                  ORBITDECK_CLAIM_POLL_S=0.1)
    a = Server(tmp_path / "a", url, ORBITDECK_REPLICA_ID="api-a", **common)
    b = Server(tmp_path / "b", url, ORBITDECK_REPLICA_ID="api-b", **common)
    db = create_engine(engine_url(url))
    starters = [threading.Thread(target=s.start) for s in (a, b)]
    for t in starters:
        t.start()
    for t in starters:
        t.join()
    try:
        with a.client() as ca, b.client() as cb:
            assert ca.get("/api/health").json()["database"] == "postgresql"
            # --- a cancel through one replica stops a job running under the other
            long_id = submit(ca, {"kind": "selftest", "name": "long", "steps": 3000, "step_s": 0.01,
                                  "record": str(record)}, cache=False)
            wait_running(ca, long_id)
            with db.connect() as conn:
                owner = conn.execute(text("SELECT lease_owner FROM jobs WHERE id = :i"), {"i": long_id}).scalar()
            other = {"api-a": cb, "api-b": ca}[owner]
            other.post(f"/api/jobs/{long_id}/cancel")
            assert wait_for(ca, long_id, timeout=10)["status"] == "cancelled"
            assert _executions(record)["long"] == [("start", _executions(record)["long"][0][1])]  # never ended

            # --- 200 jobs round-robin over both replicas
            a_pids = set(ca.get("/api/health").json()["executor"]["worker_pids"])
            ids = []
            for i in range(N_JOBS):
                spec = {"kind": "selftest", "name": f"j{i}", "steps": STEPS, "step_s": 0.02, "value": float(i),
                        "record": str(record)}
                ids.append(submit((ca, cb)[i % 2], spec, cache=False))
            end = time.monotonic() + 60
            while sum(j["status"] == "succeeded" for j in _statuses(cb, ids)) < N_JOBS // 4:
                assert time.monotonic() < end, "jobs did not progress"
                time.sleep(0.05)
            done_on_a = next(j["id"] for j in _statuses(ca, ids) if j["status"] == "succeeded")
            token = ca.post(f"/api/jobs/{done_on_a}/share").json()["token"]
        a.kill9()
        with db.connect() as conn:  # the jobs replica A held when it died
            in_flight = set(conn.execute(text(
                "SELECT id FROM jobs WHERE status = 'running' AND lease_owner = 'api-a'")).scalars())
        assert in_flight, "replica A was killed while running nothing: the test proves nothing"

        with b.client() as cb:
            jobs = [wait_for(cb, i, timeout=60) for i in ids]
            assert [j["status"] for j in jobs] == ["succeeded"] * N_JOBS
            for i, job_id in enumerate(ids):
                assert cb.get(f"/api/jobs/{job_id}/result").json()["x"] == expected_x(float(i), STEPS)
            assert cb.get(f"/api/share/{token}").json()["status"] == "succeeded"
            shared = cb.get(f"/api/share/{token}/result").json()
            assert shared["x"] == expected_x(float(ids.index(done_on_a)), STEPS)
            events = cb.get(f"/api/jobs/{ids[0]}/events").text
            assert "event: done" in events
            listing = cb.get("/api/jobs", headers={"X-Admin-Token": b.env["ORBITDECK_ADMIN_TOKEN"]}).json()
            assert sorted(j["id"] for j in listing) == sorted(ids + [long_id])  # none lost, none duplicated

        with db.connect() as conn:
            rows = {r.id: r for r in conn.execute(text("SELECT id, attempts, lease_owner FROM jobs"))}
        # any replica runs anyone's submissions: A (dead after the kill) ran jobs submitted to B
        ran_by = [rows[i].lease_owner for i in ids]
        assert any(ran_by[k] == "api-a" for k in range(1, N_JOBS, 2)) and "api-b" in ran_by
        # exactly the jobs A held at its death were run again, once, by the survivor
        rerun = {i for i in ids if rows[i].attempts > 1}
        assert rerun == in_flight and all(rows[i].attempts == 2 and rows[i].lease_owner == "api-b" for i in rerun)
        runs = _executions(record)
        for i, job_id in enumerate(ids):
            by = {"a": defaultdict(int), "b": defaultdict(int)}
            for event, pid in runs[f"j{i}"]:
                by["a" if pid in a_pids else "b"][event] += 1
            if job_id in rerun:  # A's run was cut by the kill (it may have started or even computed it)
                assert by["a"]["start"] <= 1 and by["a"]["end"] <= 1, (i, runs[f"j{i}"])
                assert by["b"]["start"] == by["b"]["end"] == 1, (i, runs[f"j{i}"])  # the survivor ran it once
            else:  # every other job: one execution, which ended, under one claim
                assert by["a"]["start"] + by["b"]["start"] == 1 and by["a"]["end"] + by["b"]["end"] == 1, (
                    i, runs[f"j{i}"])
    finally:
        a.stop()
        b.stop()
        db.dispose()
