"""Real HTTP: each fixture starts ``python -m orbitdeck serve`` (uvicorn) on a free loopback port
in a subprocess with its own database and results folder, and stops it afterwards.

The shared ``server`` (and so every test using ``client``) runs once on SQLite and once on
PostgreSQL: a throwaway server started for the session (:mod:`tests.pg_server`), a fresh database
per service. Tests that start their own service take ``database_url``, parametrized the same way."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
from pathlib import Path

import httpx
import pytest

from tests.pg_server import ALLOW_MISSING_ENV, PostgresServer, find_bindir, missing_message

REPO = Path(__file__).resolve().parents[2]
FINISHED = ("succeeded", "failed", "cancelled")
PLUGIN = "tests.api.selftest_kind"


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Server:
    """One service process; ``kill9`` and ``start`` again reuse the same database and results."""

    def __init__(self, root: Path, database_url: str | None = None, **env):
        self.root = root
        self.root.mkdir(parents=True, exist_ok=True)
        self.env = {
            **os.environ,
            "PYTHONPATH": os.pathsep.join([str(REPO), str(REPO / "backend"), os.environ.get("PYTHONPATH", "")]),
            "DATABASE_URL": database_url or f"sqlite:///{root / 'orbitdeck.sqlite3'}",
            "ORBITDECK_REPLICA_ID": f"test-{root.name}",  # a restart is the same replica: it re-queues its own jobs
            "ORBITDECK_LEASE_S": "5",
            "ORBITDECK_RESULTS_DIR": str(root / "results"),
            "ORBITDECK_PLUGINS": PLUGIN,
            "ORBITDECK_WORKERS": "2",
            "ORBITDECK_ADMIN_TOKEN": "test-admin-token-0123456789",
            **{k: str(v) for k, v in env.items()},
        }
        self.proc: subprocess.Popen | None = None
        self.url = ""
        self.starts = 0

    def start(self, timeout: float = 60.0) -> "Server":
        port = free_port()
        self.url = f"http://127.0.0.1:{port}"
        self.starts += 1
        log = open(self.root / f"server-{self.starts}.log", "wb")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "orbitdeck", "serve", "--host", "127.0.0.1", "--port", str(port)],
            cwd=REPO,
            env=self.env,
            stdout=log,
            stderr=subprocess.STDOUT,
            start_new_session=True,
        )
        end = time.monotonic() + timeout
        while time.monotonic() < end:
            if self.proc.poll() is not None:
                raise RuntimeError(f"server exited early; see {log.name}:\n{self.log_tail()}")
            try:
                if httpx.get(self.url + "/api/health", timeout=1.0).status_code == 200:
                    return self
            except httpx.HTTPError:
                pass
            time.sleep(0.1)
        raise RuntimeError(f"server did not answer within {timeout} s:\n{self.log_tail()}")

    def log_tail(self, n: int = 4000) -> str:
        logs = sorted(self.root.glob("server-*.log"))
        return logs[-1].read_text(errors="replace")[-n:] if logs else ""

    def client(self, timeout: float = 30.0) -> httpx.Client:
        return httpx.Client(base_url=self.url, timeout=timeout)

    def kill9(self) -> None:
        """SIGKILL the API process only (its workers die with it: PR_SET_PDEATHSIG)."""
        assert self.proc is not None
        os.kill(self.proc.pid, signal.SIGKILL)
        self.proc.wait(timeout=10)

    def stop(self) -> None:
        if self.proc is None or self.proc.poll() is not None:
            return
        self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(self.proc.pid, signal.SIGKILL)
            self.proc.wait(timeout=10)


def wait_for(client: httpx.Client, job_id: str, timeout: float = 60.0, statuses=FINISHED) -> dict:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        r = client.get(f"/api/jobs/{job_id}")
        assert r.status_code == 200, r.text
        job = r.json()
        if job["status"] in statuses:
            return job
        time.sleep(0.05)
    raise AssertionError(f"job {job_id} still {job['status']} after {timeout} s: {job}")


def wait_running(client: httpx.Client, job_id: str, timeout: float = 30.0) -> dict:
    """Until the job runs and has reported progress at least once."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        job = client.get(f"/api/jobs/{job_id}").json()
        if job["status"] == "running" and job["progress"] > 0:
            return job
        assert job["status"] in ("queued", "running"), job
        time.sleep(0.05)
    raise AssertionError(f"job {job_id} never reported progress: {job}")


def submit(client: httpx.Client, spec: dict, **params) -> str:
    r = client.post("/api/jobs", json=spec, params=params)
    assert r.status_code == 202, r.text
    return r.json()["id"]


@pytest.fixture(scope="session")
def postgres():
    """The session's throwaway PostgreSQL server (fails when absent, unless ORBITDECK_ALLOW_NO_POSTGRES=1)."""
    bindir = find_bindir()
    if bindir is None:
        if os.environ.get(ALLOW_MISSING_ENV) == "1":
            pytest.skip(missing_message())
        pytest.fail(missing_message(), pytrace=False)
    pg = PostgresServer(bindir).start()
    yield pg
    pg.stop()


DATABASES = ["sqlite", "postgresql"]


def database_for(request, kind: str) -> str | None:
    """None (the service's own SQLite file) or a fresh database on the session's PostgreSQL."""
    if kind == "sqlite":
        return None
    return request.getfixturevalue("postgres").create_database()


@pytest.fixture(params=DATABASES)
def database_url(request):
    return database_for(request, request.param)


@pytest.fixture(scope="session", params=DATABASES)
def server(request, tmp_path_factory):
    """The shared service: 2 local workers, default limits; on SQLite, then on PostgreSQL."""
    srv = Server(tmp_path_factory.mktemp(f"service-{request.param}"), database_for(request, request.param)).start()
    yield srv
    srv.stop()


@pytest.fixture
def client(server):
    with server.client() as c:
        yield c
