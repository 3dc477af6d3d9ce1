"""docker-compose.yml, run without Docker: its scheduler, worker and two api commands with the api's
environment (the PostgreSQL service replaced by the tests' throwaway server, paths moved to a
temporary folder, hosts to loopback) make a working service: a job submitted through each replica
completes on the Dask workers, each replica serves the other's job and result, and a cancel through
one replica stops a task the other put on the cluster."""

from __future__ import annotations

import os
import subprocess
import sys
import time
from urllib.parse import urlsplit

import yaml

from orbitdeck.jobs.presets import load_preset
from tests.api.conftest import REPO, Server, free_port, submit, wait_for, wait_running

APIS = ("api-1", "api-2")


def _local(cmd: list[str], scheduler: str, port: int) -> list[str]:
    """The compose command as run here: `python` is this interpreter (the venv's), never one found on PATH."""
    assert cmd[:2] == ["python", "-m"], f"compose commands run `python -m …`, not a tool found on PATH: {cmd}"
    out = [sys.executable]
    for arg in cmd[1:]:
        arg = arg.replace("tcp://dask-scheduler:8786", scheduler)
        out.append({"0.0.0.0": "127.0.0.1", "8786": str(port), ":8787": "127.0.0.1:0"}.get(arg, arg))
    return out


def test_compose_services_run_as_written(tmp_path, postgres):
    compose = yaml.safe_load((REPO / "docker-compose.yml").read_text())
    services = compose["services"]
    assert set(services) == {"postgres", *APIS, "dask-scheduler", "dask-worker-1", "dask-worker-2"}
    assert {"orbitdeck-results", "orbitdeck-postgres"} <= set(compose["volumes"])
    pg_env = services["postgres"]["environment"]
    port = free_port()
    scheduler = f"tcp://127.0.0.1:{port}"
    # PATH without the venv's bin/: nothing here may depend on a tool found there (or anywhere on PATH)
    env = {**os.environ, "PATH": "/usr/bin:/bin", "PYTHONPATH": os.pathsep.join([str(REPO), os.environ.get("PYTHONPATH", "")])}
    database = urlsplit(postgres.create_database("compose"))
    procs = []
    replicas: list[Server] = []
    try:
        procs.append(subprocess.Popen(_local(services["dask-scheduler"]["command"], scheduler, port), env=env,
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True))
        for name in ("dask-worker-1", "dask-worker-2"):
            procs.append(subprocess.Popen(_local(services[name]["command"], scheduler, port), env=env,
                                          stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True))
        for name in APIS:
            service = services[name]
            assert "orbitdeck-results:/results" in service["volumes"]  # one results volume for all replicas
            api_env = dict(service["environment"])
            assert api_env["ORBITDECK_REPLICA_ID"] == name
            assert api_env["ORBITDECK_DASK_SCHEDULER"] == "tcp://dask-scheduler:8786"
            api_env["ORBITDECK_DASK_SCHEDULER"] = scheduler
            url = urlsplit(api_env["DATABASE_URL"])
            assert (url.scheme, url.hostname, url.port, url.username, url.password, url.path) == (
                "postgresql", "postgres", 5432, pg_env["POSTGRES_USER"], pg_env["POSTGRES_PASSWORD"],
                "/" + pg_env["POSTGRES_DB"])
            api_env["DATABASE_URL"] = url._replace(netloc=f"{url.username}:{url.password}@127.0.0.1:{database.port}",
                                                   path=database.path).geturl()
            api_env["ORBITDECK_RESULTS_DIR"] = api_env["ORBITDECK_RESULTS_DIR"].replace("/results", f"{tmp_path}/results")
            replicas.append(Server(tmp_path / name, api_env.pop("DATABASE_URL"), **api_env).start(timeout=90))
        clients = [r.client() for r in replicas]
        end = time.monotonic() + 60
        for c in clients:
            health = c.get("/api/health").json()
            assert health["database"] == "postgresql"
            while c.get("/api/health").json()["executor"].get("workers") != 2:
                assert time.monotonic() < end, "the two compose workers never joined"
                time.sleep(0.2)
        spec = load_preset("thesis-table-3.1-20d-25x25")
        ids = []
        for k, c in enumerate(clients):
            spec.update(duration_days=0.05 + 0.01 * k, name=None)
            ids.append(submit(c, spec, cache=False))
        for k, c in enumerate(clients):
            other = ids[1 - k]  # each replica serves the job submitted through the other
            job = wait_for(c, other, timeout=120)
            assert job["status"] == "succeeded", job
            assert c.get(f"/api/jobs/{other}/result", params={"max_points": 10}).status_code == 200
        # a cancel through api-2 stops a task api-1 put on the shared cluster
        long_id = submit(clients[0], {"kind": "selftest", "steps": 3000, "step_s": 0.01}, cache=False)
        wait_running(clients[0], long_id)
        clients[1].post(f"/api/jobs/{long_id}/cancel")
        assert wait_for(clients[1], long_id, timeout=15)["status"] == "cancelled"
        for c in clients:
            c.close()
        assert len([p for p in (tmp_path / "results").glob("*/*") if p.is_dir()]) == 2
    finally:
        for r in replicas:
            r.stop()
        for p in procs:
            p.terminate()
        for p in procs:
            try:
                p.wait(timeout=15)
            except subprocess.TimeoutExpired:
                p.kill()
