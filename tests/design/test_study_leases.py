"""Study leases: one service process drives a study; another takes over only when the lease runs out."""

from __future__ import annotations

from datetime import timedelta

from sqlalchemy import update

from orbitdeck.execution.store import JobStore
from orbitdeck.execution.studies import StudyRow, StudyStore, _now


def test_a_study_is_claimed_by_one_owner_until_its_lease_runs_out(tmp_path):
    jobs = JobStore(f"sqlite:///{tmp_path / 'db.sqlite3'}")  # its migrations make the studies table
    store = StudyStore(jobs.engine)
    sid = store.create("trade", None, {}, {"cells": []}, owner="replica-a")
    assert not store.claim(sid, "replica-b")          # held by a
    assert store.claim(sid, "replica-a")              # the holder may renew by claiming
    with store._session.begin() as s:                 # a stops renewing: its lease runs out
        s.execute(update(StudyRow).where(StudyRow.id == sid).values(lease_until=_now() - timedelta(seconds=1)))
    assert store.claim(sid, "replica-b")
    assert not store.claim(sid, "replica-a")
    store.release("replica-b")                        # a graceful stop frees it for anyone at once
    assert store.claim(sid, "replica-a")
    store.save(sid, status="succeeded")
    assert not store.claim(sid, "replica-b")          # finished studies are never claimed
    assert store.unfinished() == []
