"""Several API replicas on one database (issue 15), over real HTTP on loopback.

For SQLite and PostgreSQL (a throwaway server, as in the tests), with 1 replica x 2 local workers and
with 2 replicas x 1 worker each (the same 2 workers in total, so the replicas are what changes):
8 concurrent clients submit 300 short jobs (the test-only ``selftest`` kind, 1 step, no sleep: the
queue machinery itself — admission, claim under a lease, run, commit — is what is timed),
round-robin over the replicas. Printed: submit latency p50 / p99 [ms], submissions per second,
and completed jobs per second from the first submission to the last job finished.

Each case runs ``--repeats`` times (default 3), the cases interleaved, and the medians are printed:
on a shared machine one run of a case can be off by a factor of two.

Run: ``python3 benchmarks/replica_bench.py [--jobs 300] [--repeats 3]`` (about four minutes; 2 cores).
Bounded: every wait has a timeout; everything listens on 127.0.0.1 and is stopped at the end.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import httpx

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "backend"))

from tests.api.conftest import Server  # noqa: E402  (the tests' service process: serve on a free loopback port)
from tests.pg_server import PostgresServer, find_bindir, missing_message  # noqa: E402

FINISHED = ("succeeded", "failed", "cancelled")
CLIENTS = 8


def wait_all(client: httpx.Client, ids: list[str], timeout: float = 300.0) -> None:
    end = time.monotonic() + timeout
    pending = list(ids)
    while pending:
        if time.monotonic() > end:
            raise RuntimeError(f"{len(pending)} jobs not finished after {timeout} s")
        still = []
        for k in range(0, len(pending), 150):
            batch = pending[k:k + 150]
            done = {j["id"] for j in client.get("/api/jobs", params={"ids": ",".join(batch)}).json()
                    if j["status"] in FINISHED}
            still += [i for i in batch if i not in done]
        pending = still
        time.sleep(0.05)


def run_case(root: Path, label: str, database_url: str, replicas: int, n_jobs: int) -> dict:
    nodes = [
        Server(root / f"api-{k + 1}", database_url, ORBITDECK_RESULTS_DIR=root / "results", ORBITDECK_WORKERS=2 // replicas,
               ORBITDECK_REPLICA_ID=f"api-{k + 1}", ORBITDECK_QUEUE_LIMIT=100_000)
        for k in range(replicas)
    ]
    try:
        for node in nodes:
            node.start(timeout=90)
        clients = [node.client(timeout=60) for node in nodes]
        # warm-up: one job through every replica (worker processes spawned, imports done)
        warm = [c.post("/api/jobs", json={"kind": "selftest", "steps": 1, "step_s": 0.0, "value": -1.0 - k},
                       params={"cache": "false"}).json()["id"] for k, c in enumerate(clients)]
        wait_all(clients[0], warm)

        def post(i: int) -> tuple[float, str]:
            c = clients[i % replicas]
            t0 = time.perf_counter()
            r = c.post("/api/jobs", json={"kind": "selftest", "steps": 1, "step_s": 0.0, "value": float(i)},
                       params={"cache": "false"})
            dt = time.perf_counter() - t0
            assert r.status_code == 202, r.text
            return dt, r.json()["id"]

        t0 = time.perf_counter()
        with ThreadPoolExecutor(CLIENTS) as pool:
            out = list(pool.map(post, range(n_jobs)))
        t_submit = time.perf_counter() - t0
        ids = [i for _, i in out]
        wait_all(clients[0], ids)
        t_done = time.perf_counter() - t0
        jobs = []
        for k in range(0, n_jobs, 150):
            jobs += clients[0].get("/api/jobs", params={"ids": ",".join(ids[k:k + 150])}).json()
        assert len(jobs) == n_jobs and all(j["status"] == "succeeded" for j in jobs), "a job did not succeed"
        for c in clients:
            c.close()
    finally:
        for node in nodes:
            node.stop()
    lat = sorted(dt for dt, _ in out)
    row = {
        "case": label,
        "p50_ms": statistics.median(lat) * 1e3,
        "p99_ms": lat[max(0, int(0.99 * len(lat)) - 1)] * 1e3,
        "submit_per_s": n_jobs / t_submit,
        "jobs_per_s": n_jobs / t_done,
    }
    print(f"{label:<20} submit p50 {row['p50_ms']:6.1f} ms  p99 {row['p99_ms']:6.1f} ms  "
          f"{row['submit_per_s']:6.1f} submissions/s  {row['jobs_per_s']:6.1f} jobs/s completed", flush=True)
    return row


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--jobs", type=int, default=300)
    parser.add_argument("--repeats", type=int, default=3, help="rounds over the four cases (medians printed)")
    args = parser.parse_args()
    bindir = find_bindir()
    if bindir is None:
        sys.exit(missing_message())
    print(f"{args.jobs} selftest jobs, {CLIENTS} concurrent clients, 2 local workers in total, loopback; "
          f"{args.repeats} rounds, cases interleaved", flush=True)
    rows: dict[str, list[dict]] = {}
    with tempfile.TemporaryDirectory(prefix="orbitdeck-replica-bench-") as tmp:
        pg = PostgresServer(bindir).start()
        try:
            for rep in range(args.repeats):
                for replicas in (1, 2):
                    for db in ("SQLite", "PostgreSQL"):
                        root = Path(tmp) / f"{db}{replicas}-{rep}"
                        url = f"sqlite:///{root / 'db.sqlite3'}" if db == "SQLite" else pg.create_database("bench")
                        label = f"{db}, {replicas} x {2 // replicas}"
                        rows.setdefault(label, []).append(run_case(root, label, url, replicas, args.jobs))
        finally:
            pg.stop()
    print(f"\nmedians of {args.repeats} rounds (replicas x workers each):")
    print("| database, replicas x workers | submit p50 [ms] | submit p99 [ms] | submissions/s | jobs completed/s |")
    print("|---|---|---|---|---|")
    for label, runs in rows.items():
        med = {k: statistics.median(r[k] for r in runs) for k in ("p50_ms", "p99_ms", "submit_per_s", "jobs_per_s")}
        print(f"| {label} | {med['p50_ms']:.1f} | {med['p99_ms']:.0f} | {med['submit_per_s']:.0f} | {med['jobs_per_s']:.1f} |")


if __name__ == "__main__":
    main()
