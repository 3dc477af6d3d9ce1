"""Over real HTTP: an Idempotency-Key makes a doubled or retried submission one job, and a running
job's partial histories (GET /api/jobs/{id}/partial?since=k) grow while it runs and are the
final result's own samples."""

from __future__ import annotations

import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

from orbitdeck.jobs.presets import load_preset
from tests.api.conftest import wait_for

ADMIN = {"X-Admin-Token": "test-admin-token-0123456789"}


def _spec(days: float) -> dict:
    spec = load_preset("thesis-table-3.1-20d-2x0")
    spec.update({"duration_days": days, "name": None, "output_step_s": 30})
    return spec


def test_same_idempotency_key_returns_the_first_job(client):
    spec = _spec(0.011)
    before = len(client.get("/api/jobs", headers=ADMIN).json())
    key = {"Idempotency-Key": "9b2e4c1e-double-click"}
    with ThreadPoolExecutor(4) as pool:
        answers = list(pool.map(lambda _: client.post("/api/jobs", json=spec, headers=key, params={"cache": False}), range(4)))
    ids = {r.json()["id"] for r in answers}
    assert len(ids) == 1, ids
    assert sorted(r.status_code for r in answers) == [200, 200, 200, 202]
    assert len(client.get("/api/jobs", headers=ADMIN).json()) == before + 1
    other = client.post("/api/jobs", json=_spec(0.012), headers=key)
    assert other.status_code == 422 and other.json()["detail"][0]["loc"] == "Idempotency-Key"
    refused = {"Idempotency-Key": "refused-first"}   # a refused spec does not use up its key
    bad = {**spec, "duration_days": -1}
    assert client.post("/api/jobs", json=bad, headers=refused).status_code == 422
    assert client.post("/api/jobs", json=spec, headers=refused, params={"cache": False}).status_code == 202
    wait_for(client, ids.pop())


def long_job_spec() -> dict:
    spec = _spec(10.0)     # ≈ 4 s of computing on one core: long enough to watch
    spec["gravity"] = {"model": "LP165P", "degree": 80, "order": 80}
    return spec


def follow_partials(client, job: str, timeout: float = 120.0) -> tuple[list[int], set, dict]:
    """Poll the job's partial histories until it ends: (chunk counters seen, phases, samples)."""
    since, seen, phases, samples = 0, [], set(), {"t_s": [], "a_km": []}
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        live = client.get(f"/api/jobs/{job}/partial", params={"since": since}).json()
        if live["status"] not in ("queued", "running"):
            break
        phases.add(live["phase"])
        if live["histories"]:
            seen.append(live["next"])
            samples["t_s"] += live["histories"]["t_s"]
            samples["a_km"] += live["histories"]["elements"]["a_km"]
            assert live["next"] > since
            if live["eta_s"] is not None:
                assert live["eta_s"] >= 0 and "computing" in live["text"]
        since = live["next"]
        time.sleep(0.3)
    return seen, phases, samples


def assert_partials_are_the_results_samples(client, job: str, samples: dict) -> None:
    full = client.get(f"/api/jobs/{job}/result").json()
    t = np.asarray(full["t_s"])
    idx = np.searchsorted(t, samples["t_s"])
    assert np.array_equal(t[idx], samples["t_s"]) and np.all(np.diff(samples["t_s"]) > 0)
    np.testing.assert_allclose(samples["a_km"], np.asarray(full["elements"]["a_km"])[idx], rtol=1e-12)
    done = client.get(f"/api/jobs/{job}/partial").json()
    assert done["status"] == "succeeded" and done["histories"] is None


def test_partial_histories_grow_while_the_job_runs(client):
    job = client.post("/api/jobs", json=long_job_spec(), params={"cache": False}).json()["id"]
    seen, phases, samples = follow_partials(client, job)
    assert wait_for(client, job)["status"] == "succeeded"
    assert len(seen) >= 3, seen             # at least three growing updates before the end
    assert "computing" in phases
    assert_partials_are_the_results_samples(client, job, samples)
    assert client.get("/api/jobs/nope/partial").status_code == 404
