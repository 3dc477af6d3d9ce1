"""Sweeps: expansion, validation, aggregate; the same sweep on a real dask.distributed
LocalCluster gives the same numbers as on the local worker pool."""

from __future__ import annotations

import os
import time

import pytest

from orbitdeck.jobs.presets import load_preset
from tests.api.conftest import REPO, Server, submit, wait_for
from tests.api.test_live import assert_partials_are_the_results_samples, follow_partials, long_job_spec
from tests.api.selftest_kind import expected_x

FINISHED = ("succeeded", "failed", "cancelled")


def wait_sweep(client, sweep_id: str, timeout: float = 120.0) -> dict:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        sweep = client.get(f"/api/sweeps/{sweep_id}").json()
        if sweep["status"] in FINISHED:
            return sweep
        time.sleep(0.1)
    raise AssertionError(f"sweep {sweep_id} not finished: {sweep}")


def propagate_sweep() -> dict:
    base = load_preset("thesis-table-3.1-20d-25x25")
    base.update(duration_days=0.1, name=None)
    return {"base": base, "path": "initial.elements.i_deg", "values": [80.0, 85.0, 90.0]}


@pytest.fixture(scope="module")
def dask_server(tmp_path_factory):
    from distributed import LocalCluster

    old = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = os.pathsep.join([str(REPO), old or ""])  # workers import the test kind
    cluster = LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, host="127.0.0.1"
    )
    srv = Server(tmp_path_factory.mktemp("dask-service"), ORBITDECK_DASK_SCHEDULER=cluster.scheduler_address)
    try:
        srv.start()
        yield srv
    finally:
        srv.stop()
        cluster.close()
        if old is None:
            os.environ.pop("PYTHONPATH", None)
        else:
            os.environ["PYTHONPATH"] = old


def test_sweep_values_grid_random_expand_and_aggregate(client):
    base = {"kind": "selftest", "steps": 5, "step_s": 0.0}
    r = client.post("/api/sweeps", json={"base": base, "path": "value", "values": [1.0, -2.0, 3.5]})
    assert r.status_code == 202
    sweep = wait_sweep(client, r.json()["id"])
    assert sweep["status"] == "succeeded" and sweep["progress"] == 1.0
    assert sweep["parameters"] == [{"value": 1.0}, {"value": -2.0}, {"value": 3.5}]
    cols = sweep["aggregate"]["columns"]
    assert cols["value"] == [1.0, -2.0, 3.5]
    assert cols["total"] == [5.0, -10.0, 17.5]
    assert cols["x.final"] == [expected_x(v, 5)[-1] for v in (1.0, -2.0, 3.5)]
    grid = client.post("/api/sweeps", json={"base": base, "grid": {"value": [1.0, 2.0], "steps": [3, 4, 5]}}).json()
    assert len(grid["job_ids"]) == 6
    g = wait_sweep(client, grid["id"])
    assert g["aggregate"]["columns"]["total"] == [v * s for v in (1.0, 2.0) for s in (3, 4, 5)]
    body = {"base": base, "random": {"value": {"low": -1.0, "high": 1.0}}, "samples": 4, "seed": 42}
    a = wait_sweep(client, client.post("/api/sweeps", json=body).json()["id"])
    b = wait_sweep(client, client.post("/api/sweeps", json=body).json()["id"])
    values = [p["value"] for p in a["parameters"]]
    assert values == [p["value"] for p in b["parameters"]] and all(-1.0 <= v <= 1.0 for v in values)
    assert len(set(values)) == 4


def test_sweep_validation_names_case_and_field(client):
    base = {"kind": "selftest", "steps": 5, "step_s": 0.0}
    r = client.post("/api/sweeps", json={"base": base, "path": "steps", "values": [3, -1]})
    assert r.status_code == 422
    err = r.json()["detail"][0]
    assert err["loc"] == "steps" and err["value"] == -1 and "sweep case 1" in err["msg"]
    r = client.post("/api/sweeps", json={"base": base, "path": "steps"})
    assert r.status_code == 422 and "exactly one of" in r.json()["detail"][0]["msg"]
    r = client.post("/api/sweeps", json={"base": {"kind": "selftest", "steps": 0}, "path": "value", "values": [1]})
    assert r.status_code == 422 and r.json()["detail"][0]["loc"] == "base.steps"
    r = client.post("/api/sweeps", json={"base": base, "path": "no_such.field", "values": [1]})
    assert r.status_code == 422 and "unknown field" in r.json()["detail"][0]["msg"]


def test_sweep_on_dask_gives_the_same_numbers_as_local(server, dask_server):
    body = propagate_sweep()
    with server.client() as local, dask_server.client() as remote:
        assert remote.get("/api/health").json()["executor"]["executor"] == "dask"
        a = local.post("/api/sweeps", json=body)
        b = remote.post("/api/sweeps", json=body)
        assert a.status_code == b.status_code == 202
        sa = wait_sweep(local, a.json()["id"], timeout=180)
        sb = wait_sweep(remote, b.json()["id"], timeout=180)
        assert sa["status"] == sb["status"] == "succeeded", (sa, sb)
        assert sa["aggregate"]["columns"] == sb["aggregate"]["columns"]
        assert "summary.periapsis_alt_min_km" in sb["aggregate"]["columns"]
        ra = local.get(f"/api/jobs/{sa['job_ids'][2]}/result").json()
        rb = remote.get(f"/api/jobs/{sb['job_ids'][2]}/result").json()
        assert ra["r_inertial_km"] == rb["r_inertial_km"]


def test_dask_progress_cancel_and_failure(dask_server):
    with dask_server.client() as c:
        job_id = submit(c, {"kind": "selftest", "steps": 3000, "step_s": 0.01}, cache=False)
        end = time.monotonic() + 30
        while time.monotonic() < end:
            job = c.get(f"/api/jobs/{job_id}").json()
            if job["status"] == "running" and job["progress"] > 0:
                break
            time.sleep(0.1)
        assert job["progress"] > 0, job
        r = c.post(f"/api/jobs/{job_id}/cancel").json()
        job = wait_for(c, job_id, timeout=15)
        assert job["status"] == "cancelled", (r, job)
        bad = submit(c, {"kind": "selftest", "steps": 2, "step_s": 0.0, "fail": True}, cache=False)
        failed = wait_for(c, bad, timeout=30)
        assert failed["status"] == "failed" and "selftest asked to fail" in failed["error"]["msg"]


def test_dask_job_streams_its_live_histories(dask_server):
    """A Dask worker sends its partial records as worker events; the API appends them to the
    job's partial file, so the page's live plots grow as with the local pool."""
    with dask_server.client() as c:
        job = c.post("/api/jobs", json=long_job_spec(), params={"cache": False}).json()["id"]
        seen, phases, samples = follow_partials(c, job)
        assert wait_for(c, job)["status"] == "succeeded"
        assert len(seen) >= 3, seen
        assert "computing" in phases
        assert_partials_are_the_results_samples(c, job, samples)
