"""Speed of the mission design service, measured over real HTTP (issue 5).

1. submit latency: POST /api/jobs round trip, p50 / p99 over 200 submissions;
2. throughput: 100 small propagation jobs (0.1 day, 25x25) on 2 local worker processes;
3. sweep speed-up: a 5-case sweep (20-day propagations) on 2 Dask workers vs 1
   (target >= 1.8x; note that 5 equal cases on 2 workers take 3 rounds, so 5/3 = 1.67x is
   the ideal for equal-length cases);
4. result fetch: a 50-day run sampled every 60 s (72,001 samples, ~70 MB of JSON) fetched
   with ?max_points=5000 (target <= 200 ms), first fetch and median of 20.

5. round trip: a 0.1-day job submitted, waited for and its result fetched, one at a time with warm
   workers (issue 13: p50 <= 100 ms), split into queue wait, run (the job's own timestamps) and
   the rest (HTTP, waiting, storing and reading the result); waited for with one long poll
   (``GET /api/jobs/{id}?wait_s=30``, answered when the job ends) and, for comparison, by polling
   the status every 5 ms; and the 100-job throughput as a fraction of the ideal (2 workers /
   median run time; issue 13: >= 80 %).

A client waits for many jobs with one long poll at a time (the first unfinished job's, answered
when it ends), not a status request per job every 20 ms, so the measured throughput is the
service's, not that of a client flooding it with status requests.

Run: ``python3 benchmarks/service_bench.py`` (about two minutes; uses both cores);
``--quick`` runs 1, 2 and 5 only.
"""

from __future__ import annotations

import os
import signal
import socket
import statistics
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "backend"))

from orbitdeck.jobs.presets import load_preset  # noqa: E402

FINISHED = ("succeeded", "failed", "cancelled")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class Service:
    def __init__(self, root: Path, **env):
        root.mkdir(parents=True, exist_ok=True)
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}"
        self.log = open(root / "server.log", "wb")
        full_env = {
            **os.environ,
            "DATABASE_URL": f"sqlite:///{root / 'db.sqlite3'}",
            "ORBITDECK_RESULTS_DIR": str(root / "results"),
            **{k: str(v) for k, v in env.items()},
        }
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "orbitdeck", "serve", "--host", "127.0.0.1", "--port", str(self.port)],
            cwd=REPO, env=full_env, stdout=self.log, stderr=subprocess.STDOUT, start_new_session=True,
        )
        end = time.monotonic() + 60
        while True:
            try:
                if httpx.get(self.url + "/api/health", timeout=1).status_code == 200:
                    break
            except httpx.HTTPError:
                pass
            if time.monotonic() > end or self.proc.poll() is not None:
                raise RuntimeError("service did not start; see " + self.log.name)
            time.sleep(0.1)
        self.client = httpx.Client(base_url=self.url, timeout=120)

    def wait(self, ids: list[str], timeout: float = 600.0) -> list[dict]:
        """Statuses of ``ids`` once all have finished: long polls, one job after the other."""
        end = time.monotonic() + timeout
        out = []
        for job_id in ids:
            while True:
                job = self.client.get(f"/api/jobs/{job_id}", params={"wait_s": 10}).json()
                if job["status"] in FINISHED:
                    out.append(job)
                    break
                if time.monotonic() > end:
                    raise RuntimeError("jobs did not finish")
        return out

    def close(self) -> None:
        self.client.close()
        self.proc.send_signal(signal.SIGTERM)
        try:
            self.proc.wait(timeout=20)
        except subprocess.TimeoutExpired:
            os.killpg(self.proc.pid, signal.SIGKILL)


def small_spec(i: int, days: float = 0.1) -> dict:
    spec = load_preset("thesis-table-3.1-20d-25x25")
    spec.update(duration_days=days, name=f"bench {i}")
    return spec


def warm_up(svc: Service) -> None:
    """One job per worker first, so kernel compilation is not counted."""
    ids = [svc.client.post("/api/jobs", json=small_spec(-k - 1, 0.01), params={"cache": "false"}).json()["id"] for k in range(2)]
    svc.wait(ids)


def _finished_by_long_poll(svc: Service, job_id: str) -> dict:
    while True:
        job = svc.client.get(f"/api/jobs/{job_id}", params={"wait_s": 30}).json()
        if job["status"] in FINISHED:
            return job


def _finished_by_polling(svc: Service, job_id: str) -> dict:
    while True:
        job = svc.client.get(f"/api/jobs/{job_id}").json()
        if job["status"] in FINISHED:
            return job
        time.sleep(0.005)


def bench_round_trip(svc: Service, n: int = 41) -> None:
    """0.1-day jobs one at a time: POST, wait (long poll, or polling every 5 ms), GET the result;
    where the time goes."""
    for label, finished in (("long poll", _finished_by_long_poll), ("polling every 5 ms", _finished_by_polling)):
        totals, queued, running = [], [], []
        for i in range(n):
            t0 = time.perf_counter()
            job_id = svc.client.post("/api/jobs", json=small_spec(2000 + i, 0.1), params={"cache": "false"}).json()["id"]
            job = finished(svc, job_id)
            r = svc.client.get(f"/api/jobs/{job_id}/result")
            r.json()
            totals.append(time.perf_counter() - t0)
            queued.append(time_of(job["started_at"]) - time_of(job["created_at"]))
            running.append(time_of(job["finished_at"]) - time_of(job["started_at"]))
        p50, q50, r50 = (statistics.median(x[1:]) * 1e3 for x in (totals, queued, running))
        p99 = sorted(totals[1:])[int(0.99 * (n - 1)) - 1] * 1e3
        print(f"round trip ({label}): 0.1-day job submit -> result, one at a time, warm workers: p50 {p50:.0f} ms, "
              f"p99 {p99:.0f} ms (target p50 <= 100 ms) = queue wait {q50:.0f} ms + run {r50:.0f} ms + "
              f"HTTP/wait/store/fetch {p50 - q50 - r50:.0f} ms (medians of {n - 1})")


def bench_submit_and_throughput(root: Path, quick: bool = False) -> None:
    svc = Service(root / "local", ORBITDECK_WORKERS=2)
    try:
        warm_up(svc)
        latencies = []
        ids = []
        for i in range(200):
            t0 = time.perf_counter()
            r = svc.client.post("/api/jobs", json=small_spec(i, 0.01), params={"cache": "false"})
            latencies.append(time.perf_counter() - t0)
            assert r.status_code == 202, r.text
            ids.append(r.json()["id"])
        svc.wait(ids)
        latencies.sort()
        p50 = statistics.median(latencies) * 1e3
        p99 = latencies[int(0.99 * len(latencies)) - 1] * 1e3
        print(f"submit latency (200 POST /api/jobs, 2 workers busy): p50 {p50:.1f} ms, p99 {p99:.1f} ms")

        specs = [small_spec(1000 + i, 0.1) for i in range(100)]
        t0 = time.perf_counter()
        with ThreadPoolExecutor(8) as pool:
            ids = list(pool.map(lambda s: svc.client.post("/api/jobs", json=s, params={"cache": "false"}).json()["id"], specs))
        jobs = svc.wait(ids)
        wall = time.perf_counter() - t0
        assert all(j["status"] == "succeeded" for j in jobs)
        run_s = [
            (time_of(j["finished_at"]) - time_of(j["started_at"])) for j in jobs
        ]
        ideal = 2 / statistics.median(run_s)
        print(
            f"throughput: 100 jobs (0.1 day, 25x25) on 2 workers in {wall:.2f} s = {100 / wall:.1f} jobs/s "
            f"(median job run time {statistics.median(run_s) * 1e3:.0f} ms, "
            f"so the ideal for 2 workers is {ideal:.1f} jobs/s): {100 * (100 / wall) / ideal:.0f} % of ideal"
        )
        bench_round_trip(svc)
        if not quick:
            bench_fetch(svc)
    finally:
        svc.close()


def time_of(iso: str) -> float:
    from datetime import datetime

    return datetime.fromisoformat(iso.replace("Z", "+00:00")).timestamp()


def _fetch_timings(svc: Service, spec: dict, label: str) -> None:
    job_id = svc.client.post("/api/jobs", json=spec, params={"cache": "false"}).json()["id"]
    job = svc.wait([job_id])[0]
    assert job["status"] == "succeeded", job
    full = svc.client.get(f"/api/jobs/{job_id}/result")
    n = len(full.json()["t_s"])
    times = []
    for _ in range(21):
        t0 = time.perf_counter()
        r = svc.client.get(f"/api/jobs/{job_id}/result", params={"max_points": 5000})
        r.json()
        times.append(time.perf_counter() - t0)
    print(
        f"result fetch: {label}, {n} samples ({len(full.content) / 1e6:.0f} MB JSON) -> max_points=5000 "
        f"({len(r.content) / 1e6:.1f} MB): first {times[0] * 1e3:.0f} ms, median of 20 {statistics.median(times[1:]) * 1e3:.0f} ms "
        f"(target <= 200 ms)"
    )


def bench_fetch(svc: Service) -> None:
    spec = load_preset("thesis-table-3.1-20d-25x25")
    spec.update(duration_days=50.0, output_step_s=60.0, name="bench large result")
    _fetch_timings(svc, spec, "50-day propagation at 60 s")
    _fetch_timings(svc, load_preset("thesis-fig-5.22-50-day"), "50-day controlled run (thesis §5.4 preset)")


def bench_sweep(root: Path) -> None:
    from distributed import LocalCluster

    base = load_preset("thesis-table-3.1-20d-25x25")
    base.update(duration_days=20.0, name=None)
    walls = {}
    for workers in (1, 2):
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None)
        svc = Service(root / f"dask{workers}", ORBITDECK_DASK_SCHEDULER=cluster.scheduler_address)
        try:
            # warm-up: compile on every worker
            warm = svc.client.post("/api/sweeps", json={"base": dict(base, duration_days=0.01), "path": "initial.elements.i_deg",
                                                       "values": [89.0 + 0.01 * k for k in range(2 * workers)]}).json()
            svc.wait(warm["job_ids"])
            body = {"base": base, "path": "initial.elements.i_deg", "values": [86.0, 87.0, 88.0, 89.0, 90.0]}
            t0 = time.perf_counter()
            sweep = svc.client.post("/api/sweeps", json=body).json()
            jobs = svc.wait(sweep["job_ids"])
            walls[workers] = time.perf_counter() - t0
            assert all(j["status"] == "succeeded" for j in jobs), jobs
            runs = [time_of(j["finished_at"]) - time_of(j["started_at"]) for j in jobs]
        finally:
            svc.close()
            cluster.close()
        print(f"sweep: 5 x 20-day propagations on {workers} Dask worker(s): {walls[workers]:.2f} s "
              f"(job run times {', '.join(f'{r:.2f}' for r in runs)} s)")
    print(f"sweep speed-up 2 workers vs 1: {walls[1] / walls[2]:.2f}x (target >= 1.8x; 5 equal cases allow 1.67x)")


def main() -> None:
    quick = "--quick" in sys.argv
    with tempfile.TemporaryDirectory(prefix="orbitdeck-bench-") as tmp:
        root = Path(tmp)
        bench_submit_and_throughput(root, quick)
        if not quick:
            bench_sweep(root)


if __name__ == "__main__":
    main()
