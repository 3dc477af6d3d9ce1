"""The job store on SQLite and on a real PostgreSQL server: migrations keep an old database's rows,
many concurrent claimers take every job exactly once, leases protect live replicas' jobs."""

from __future__ import annotations

import hashlib
import json
import sqlite3
import threading
import time
from datetime import datetime
from pathlib import Path

import pytest
from sqlalchemy import inspect, text

from orbitdeck.execution.migrations import current_revision, upgrade
from orbitdeck.execution.store import JobStore
from tests.api.conftest import DATABASES

LEGACY_SCHEMA = Path(__file__).with_name("data") / "store_schema_before_migrations.sql"
HEAD = "0003"


@pytest.fixture(params=DATABASES)
def store_url(request, tmp_path):
    if request.param == "sqlite":
        return f"sqlite:///{tmp_path / 'store.sqlite3'}"
    return request.getfixturevalue("postgres").create_database("store")


def _legacy_rows(execute) -> dict:
    """Rows as the pre-migration code wrote them: done, running, queued jobs, a share, a sweep."""
    now = datetime(2026, 12, 1, 12, 0, 0).isoformat(sep=" ")
    cols = ("id, kind, name, spec_json, spec_hash, status, progress, message, created_at, started_at, finished_at, "
            "error_msg, error_diagnostic, result_key, result_status, summary_json, attempts, cancel_requested, "
            "cached_from, sweep_id")
    jobs = {
        "a" * 32: ("succeeded", 1.0, now, "a" * 32, json.dumps({"total": 5.0}), 1),
        "b" * 32: ("running", 0.4, None, None, None, 1),
        "c" * 32: ("queued", 0.0, None, None, None, 0),
    }
    for job_id, (status, progress, finished, key, summary, attempts) in jobs.items():
        execute(
            f"INSERT INTO jobs ({cols}) VALUES (:id, 'selftest', NULL, :spec, :hash, :status, :progress, 'm', :now, "
            ":started, :finished, NULL, NULL, :key, :rs, :summary, :attempts, :cancel, NULL, :sweep)",
            dict(id=job_id, spec=json.dumps({"kind": "selftest", "value": 1.0}), hash=job_id * 2, status=status,
                 progress=progress, now=now, started=now if status != "queued" else None, finished=finished,
                 key=key, rs="succeeded" if key else None, summary=summary, attempts=attempts, cancel=False,
                 sweep="d" * 32),
        )
    token = "legacy-share-token-0123456789abcdef"
    execute("INSERT INTO shares (token_sha256, job_id, created_at) VALUES (:t, :j, :now)",
            dict(t=hashlib.sha256(token.encode()).hexdigest(), j="a" * 32, now=now))
    execute("INSERT INTO sweeps (id, created_at, definition_json, parameters_json, job_ids_json) "
            "VALUES (:id, :now, '{}', '[{\"value\": 1.0}]', :ids)", dict(id="d" * 32, now=now, ids=json.dumps(list(jobs))))
    return {"jobs": jobs, "token": token}


def _check_kept(store: JobStore, legacy: dict) -> None:
    done = store.get("a" * 32)
    assert done["status"] == "succeeded" and done["spec"] == {"kind": "selftest", "value": 1.0}
    assert json.loads(store.row("a" * 32).summary_json) == {"total": 5.0}
    assert store.job_for_share(legacy["token"]) == "a" * 32
    sweep = store.get_sweep("d" * 32)
    assert sweep["job_ids"] == list(legacy["jobs"]) and len(sweep["jobs"]) == 3
    # the job left running by the old code has no lease: a new replica re-queues it, keeping its attempts
    assert store.recover() == ["b" * 32, "c" * 32]
    assert store.get("b" * 32)["attempts"] == 1
    assert store.claim_next("replica-x")[0] == "b" * 32
    assert store.row("b" * 32).lease_owner == "replica-x" and store.get("b" * 32)["attempts"] == 2


def test_sqlite_database_made_before_migrations_is_upgraded_keeping_its_rows(tmp_path):
    path = tmp_path / "old.sqlite3"
    con = sqlite3.connect(path)
    con.executescript(LEGACY_SCHEMA.read_text())
    legacy = _legacy_rows(lambda sql, params: con.execute(sql, params))
    con.commit()
    con.close()
    store = JobStore(f"sqlite:///{path}")
    try:
        assert current_revision(store.engine) == HEAD
        columns = {c["name"] for c in inspect(store.engine).get_columns("jobs")}
        assert {"lease_owner", "lease_expires_at"} <= columns
        _check_kept(store, legacy)
    finally:
        store.close()


def test_migrations_upgrade_a_populated_database_on_both_databases(store_url):
    store = JobStore(store_url, migrate=False)
    try:
        upgrade(store.engine, "0001")
        assert current_revision(store.engine) == "0001"
        with store.engine.begin() as conn:
            legacy = _legacy_rows(lambda sql, params: conn.execute(text(sql), params))
        upgrade(store.engine)
        assert current_revision(store.engine) == HEAD
        _check_kept(store, legacy)
        studies = {c["name"] for c in inspect(store.engine).get_columns("studies")}  # 0003
        assert {"request_json", "state_json", "owner", "lease_until", "cancel_requested"} <= studies
        upgrade(store.engine)  # a second replica starting: nothing to do, nothing lost
        assert store.get("a" * 32)["status"] == "succeeded"
    finally:
        store.close()


def _fill(store: JobStore, n: int) -> list[str]:
    return [store.create_job({"kind": "selftest", "value": float(i)}, f"{i:064x}")["id"] for i in range(n)]


def test_many_claimers_on_two_stores_take_every_job_exactly_once(store_url):
    """Two stores (two replicas' engines), eight threads each, 200 jobs: each claimed once."""
    stores = [JobStore(store_url), JobStore(store_url)]
    try:
        ids = _fill(stores[0], 200)
        claims: list[tuple[str, str]] = []
        lock = threading.Lock()
        errors: list[BaseException] = []

        def claimer(store: JobStore, owner: str) -> None:
            try:
                while (got := store.claim_next(owner)) is not None:
                    with lock:
                        claims.append((got[0], owner))
            except BaseException as exc:  # reported below
                errors.append(exc)

        threads = [threading.Thread(target=claimer, args=(stores[k % 2], f"r{k % 2}-t{k}")) for k in range(16)]
        for t in threads:
            t.start()
        for t in threads:
            t.join(timeout=120)
        assert not errors, errors
        claimed = [c[0] for c in claims]
        assert sorted(claimed) == sorted(ids)  # none lost, none twice
        assert {o.split("-")[0] for _, o in claims} == {"r0", "r1"}  # both replicas took work
        for job_id, owner in claims[:20]:
            row = stores[1].row(job_id)
            assert row.status == "running" and row.lease_owner == owner and row.attempts == 1
    finally:
        for s in stores:
            s.close()


def test_live_leases_are_kept_expired_ones_reclaimed_and_stale_owners_cannot_finish(store_url):
    a = JobStore(store_url, lease_s=1.5)
    b = JobStore(store_url, lease_s=1.5)
    try:
        live, dying = _fill(a, 2)
        assert a.claim_next("A")[0] == live
        assert a.claim_next("DEAD")[0] == dying
        # a second replica starting now re-queues nothing: both leases are live
        assert b.recover("B") == [] and a.row(live).status == "running"
        end = time.monotonic() + 2.5
        while time.monotonic() < end:  # A heartbeats, DEAD does not
            a.renew("A")
            time.sleep(0.3)
        assert b.reclaim_expired() == [dying]
        assert b.row(live).status == "running" and b.row(live).lease_owner == "A"
        assert b.claim_next("B")[0] == dying
        assert not a.finish_succeeded(dying, dying, "ok", {}, owner="DEAD")  # lost its lease: refused
        assert b.finish_succeeded(dying, dying, "ok", {}, owner="B")
        # a cancel asked through any replica reaches the owner's heartbeat
        assert b.request_cancel(live) == "running"
        assert a.renew("A") == ({live}, {live})
        assert a.finish_cancelled(live, "cancelled by request", owner="A")
        # a restarted replica with a stable id re-queues its own jobs at once (its old process is gone)
        (again,) = _fill(a, 1)
        assert a.claim_next("api-1")[0] == again
        assert b.recover() == []  # others still see a live lease
        assert a.recover("api-1") == [again]
    finally:
        a.close()
        b.close()


def test_missing_postgres_fails_unless_explicitly_allowed():
    """Without the server binaries the PostgreSQL tests fail with the install hint (CI never skips
    them silently); ORBITDECK_ALLOW_NO_POSTGRES=1 turns that into a skip."""
    import os
    import subprocess
    import sys

    from tests.api.conftest import REPO

    target = "tests/api/test_store_leases.py::test_migrations_upgrade_a_populated_database_on_both_databases[postgresql]"
    env = {**os.environ, "ORBITDECK_PG_BINDIR": "/nonexistent"}
    env.pop("ORBITDECK_ALLOW_NO_POSTGRES", None)
    run = lambda e: subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", target],
                                   cwd=REPO, env=e, capture_output=True, text=True, timeout=120)
    failed = run(env)
    assert failed.returncode == 1 and "apt-get install -y postgresql" in failed.stdout, failed.stdout[-2000:]
    skipped = run({**env, "ORBITDECK_ALLOW_NO_POSTGRES": "1"})
    assert skipped.returncode == 0 and "1 skipped" in skipped.stdout, skipped.stdout[-2000:]


def test_start_removes_only_partial_writes_no_live_replica_can_own(store_url, tmp_path):
    """On a shared results volume a replica starting must not delete another live replica's
    in-progress write (a job running under a live lease), only dead writers' leftovers."""
    from orbitdeck.execution.service import JobService
    from orbitdeck.jobs.results import ResultFiles

    store = JobStore(store_url)
    try:
        live, dead = _fill(store, 2)
        assert store.claim_next("other-replica")[0] == live
        results = ResultFiles(tmp_path / "results")
        for job_id in (live, dead):
            (results.root / job_id[:2] / f".{job_id}.tmp-0123abcd").mkdir(parents=True)

        class Executor:
            owner = "starting-replica"
            queued = None

            def start(self, queued):
                self.queued = queued

        executor = Executor()
        JobService(store, results, executor, cost_budget=1.0, queue_limit=10).start()
        left = sorted(p.name for p in results.root.glob("*/.*.tmp-*"))
        assert left == [f".{live}.tmp-0123abcd"] and executor.queued == [dead]
    finally:
        store.close()


KILLED_WRITER = """
import os, signal, sys
from orbitdeck.execution.store import JobStore
store = JobStore(sys.argv[1], lease_s=60)
done = store.create_job({"kind": "selftest", "value": 1.0}, "h" * 64)["id"]          # durable commit
queued = store.create_job({"kind": "selftest", "value": 2.0}, "i" * 64)["id"]
assert store.claim_next("replica-k")[0] == done                                       # bookkeeping commits
store.set_progress(done, 0.5, "half")
assert store.finish_succeeded(done, done, "succeeded", {"total": 1.0}, owner="replica-k")
running = store.claim_next("replica-k")[0]
assert running == queued
print(done, running, flush=True)
os.kill(os.getpid(), signal.SIGKILL)                                                  # no clean shutdown
"""


def test_bookkeeping_commits_that_skip_the_disk_flush_survive_the_process_being_killed(store_url, tmp_path):
    """claim, progress and finish commit without waiting for the disk (store docstring): a process
    killed right after them (kill -9) leaves them all in the database, and the job it was running
    is re-queued by the next replica's recovery."""
    import os
    import subprocess
    import sys

    repo = Path(__file__).resolve().parents[2]
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(repo / "backend"), os.environ.get("PYTHONPATH", "")])}
    run = subprocess.run([sys.executable, "-c", KILLED_WRITER, store_url], capture_output=True, text=True, env=env,
                         timeout=120)
    assert run.returncode == -9, run.stderr[-2000:]
    done, running = run.stdout.split()
    store = JobStore(store_url)
    try:
        job = store.get(done)
        assert job["status"] == "succeeded" and job["progress"] == 1.0 and job["result_status"] == "succeeded"
        assert json.loads(store.row(done).summary_json) == {"total": 1.0}
        row = store.row(running)
        assert row.status == "running" and row.lease_owner == "replica-k" and row.attempts == 1
        assert store.recover("replica-k") == [running]   # the dead replica's job goes back to the queue
    finally:
        store.close()


def test_a_finish_claims_the_next_job_in_the_same_transaction_and_only_for_the_lease_holder(store_url):
    store = JobStore(store_url, lease_s=60)
    try:
        first = store.create_job({"kind": "selftest", "value": 1.0}, "1" * 64)["id"]
        assert store.claim_next("replica-a")[0] == first
        assert store.finish_succeeded_and_claim_next(first, first, "succeeded", {}, owner="replica-b") == (False, None)
        assert store.get(first)["status"] == "running"
        second = store.create_job({"kind": "selftest", "value": 2.0}, "2" * 64)["id"]
        done, claimed = store.finish_succeeded_and_claim_next(first, first, "succeeded", {"total": 2.0}, owner="replica-a")
        assert done is True and claimed == (second, {"kind": "selftest", "value": 2.0})
        assert store.get(first)["status"] == "succeeded" and json.loads(store.row(first).summary_json) == {"total": 2.0}
        row = store.row(second)
        assert row.status == "running" and row.lease_owner == "replica-a" and row.attempts == 1
        assert store.finish_succeeded_and_claim_next(second, second, "succeeded", {}, owner="replica-a") == (True, None)
    finally:
        store.close()
