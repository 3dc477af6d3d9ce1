"""Design-space benchmarks (issue 14), each printing medians and ratios:

1. a 5 × 5 mass × thruster map of 1-day runs on the thesis orbit, on a dask.distributed LocalCluster
   with 2 workers vs 1 (wall from submission to the last cell, speed-up);
2. an inverse design on a 1-day case on the local worker pool: trials to converge, wall, and the
   wall of the identical re-run replayed from the result cache;
3. the analytic altitude × inclination map (100 × 100 = 10,000 cells): API time and the render time
   in Chromium (``data-trade-render-ms`` of the Design space tab);
4. the drift of uncontrolled runs at each model's natural Sun-synchronous inclination (1 and 27.3 days):
   the model error of the analytic inclination curves.

Usage: ``.venv/bin/python benchmarks/design_space_bench.py [--repeats 3] [--skip-dask] [--skip-browser]``.
The machine is shared: the load average is printed beside the numbers.
"""

from __future__ import annotations

import argparse
import logging
import os
import statistics
import sys
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO))
sys.path.insert(0, str(REPO / "backend"))

from orbitdeck.jobs.presets import load_preset  # noqa: E402
from tests.api.conftest import Server  # noqa: E402

THRUSTERS = ["NSTAR-Dawn", "NEXT", "BPT-4000", "Busek-dual-mode-high-Isp", "NASA-457M"]
MASSES = [250.0, 500.0, 1000.0, 2000.0, 4000.0]


def thesis_base(days: float, step_s: float = 600.0) -> dict:
    base = load_preset("thruster-nasa-457m")
    base.update(duration_days=days, name=None, output_step_s=step_s)
    return base


def wait(client, kind: str, sid: str, timeout: float = 1800.0) -> dict:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        st = client.get(f"/api/{kind}s/{sid}").json()
        if st["status"] in ("succeeded", "failed", "cancelled"):
            return st
        time.sleep(0.1)
    raise RuntimeError(f"{kind} {sid} did not finish")


def _warm_worker():
    from orbitdeck.jobs.runner import run_job

    spec = thesis_base(0.02)
    run_job(spec)
    return os.getpid()


class DaskService:
    """A LocalCluster of ``workers`` single-threaded workers (kernels warmed) and a service using it."""

    def __init__(self, workers: int, root: Path):
        from distributed import Client, LocalCluster

        self.workers = workers
        self.cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=None,
                                    host="127.0.0.1", silence_logs=logging.WARNING)
        with Client(self.cluster.scheduler_address) as dc:
            dc.run(_warm_worker)       # every worker loads the compiled kernels before timing
        self.srv = Server(root / f"dask-{workers}", ORBITDECK_DASK_SCHEDULER=self.cluster.scheduler_address).start()

    def run_map(self, k: int) -> float:
        with self.srv.client(timeout=60) as c:
            body = {"kind": "trade", "map": "mass-thruster", "base": thesis_base(1.0, 600.0 + k),
                    "masses_kg": MASSES, "thrusters": [{"thruster": t} for t in THRUSTERS]}
            t0 = time.perf_counter()
            st = wait(c, "trade", c.post("/api/trades", json=body).json()["id"])
            wall = time.perf_counter() - t0
        done = sum(x["status"] == "succeeded" for x in st["cells"])
        print(f"  dask {self.workers} worker(s), run {k}: {wall:.1f} s, {done}/25 cells, {st['message']} "
              f"(load {os.getloadavg()[0]:.1f})")
        return wall

    def close(self) -> None:
        self.srv.stop()
        self.cluster.close()


def map_speedup(repeats: int, root: Path) -> None:
    """1 and 2 workers alternately (the shared machine's load drifts; alternation spreads it evenly)."""
    old = os.environ.get("PYTHONPATH")
    os.environ["PYTHONPATH"] = os.pathsep.join([str(REPO), str(REPO / "backend"), old or ""])
    services = []
    try:
        services = [DaskService(1, root), DaskService(2, root)]
        walls = {1: [], 2: []}
        for k in range(repeats):
            for svc in services:
                walls[svc.workers].append(svc.run_map(k))
        m1, m2 = statistics.median(walls[1]), statistics.median(walls[2])
        print(f"5 x 5 mass x thruster map, 1-day cells: 1 Dask worker median {m1:.1f} s, 2 workers {m2:.1f} s, "
              f"speed-up {m1 / m2:.2f}x")
    finally:
        for svc in services:
            svc.close()
        if old is None:
            os.environ.pop("PYTHONPATH", None)
        else:
            os.environ["PYTHONPATH"] = old


def design_bench(root: Path) -> None:
    srv = Server(root / "design").start()
    try:
        with srv.client(timeout=60) as c:
            c.post("/api/jobs", json=thesis_base(0.02))       # warm both workers' kernels
            c.post("/api/jobs", json=thesis_base(0.021))
            time.sleep(5)
            body = {"kind": "design", "base": thesis_base(1.0),
                    "requirements": {"node_error_max_deg": 0.1, "inclination_error_max_deg": 0.05, "duration_days": 1.0},
                    "variables": {"w3": {"low": 0.2, "high": 100.0, "log": True}}, "scan_points": 6, "max_trials": 30}
            t0 = time.perf_counter()
            st = wait(c, "design", c.post("/api/designs", json=body).json()["id"])
            wall = time.perf_counter() - t0
            t0 = time.perf_counter()
            again = wait(c, "design", c.post("/api/designs", json=body).json()["id"])
            replay = time.perf_counter() - t0
        stages = {s: sum(t["stage"] == s for t in st["trials"]) for s in ("scan", "optimizer")}
        print(f"inverse design, 1-day thesis orbit, NASA-457M at 1000 kg, node <= 0.1 deg, inclination <= 0.05 deg:")
        print(f"  {len(st['trials'])} trials ({stages['scan']} scan, {stages['optimizer']} optimizer), wall {wall:.1f} s")
        print(f"  {st['message']}")
        print(f"  identical re-run from the cache: {replay:.2f} s, {sum(t['cached'] for t in again['trials'])} of "
              f"{len(again['trials'])} trials cached, same best: {again['best'] == st['best']}")
    finally:
        srv.stop()


def browser_bench(root: Path, repeats: int) -> None:
    import httpx
    from playwright.sync_api import sync_playwright

    from tests.browser.conftest import CHROMIUM, CHROMIUM_ARGS, VIEWPORT

    srv = Server(root / "browser").start()
    try:
        api = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            r = httpx.post(srv.url + "/api/trades", json={"kind": "trade", "map": "altitude-inclination"}, timeout=60)
            httpx.get(srv.url + r.json()["status_url"], timeout=60).json()
            api.append(time.perf_counter() - t0)
        renders = []
        with sync_playwright() as p:
            b = p.chromium.launch(executable_path=str(CHROMIUM), args=CHROMIUM_ARGS)
            page = b.new_context(viewport=VIEWPORT).new_page()
            page.goto(srv.url + "/")
            page.wait_for_selector("body[data-ready=true]", state="attached", timeout=60_000)
            page.click("#tab-trades")
            page.select_option("#trade-map", "altitude-inclination")
            for _ in range(repeats):
                page.evaluate("document.getElementById('trade-plot').dataset.rendered = ''; "
                              "document.getElementById('trade-status').textContent = ''")
                page.click("#trade-run")
                page.wait_for_function("() => /succeeded/.test(document.querySelector('#trade-status').textContent) && "
                                       "document.querySelector('#trade-plot').dataset.rendered", timeout=60_000)
                renders.append(float(page.get_attribute("body", "data-trade-render-ms")))
            b.close()
        print(f"analytic altitude x inclination map, 10,000 cells: API (compute + JSON) median "
              f"{1000 * statistics.median(api):.0f} ms; browser render median {statistics.median(renders):.0f} ms "
              f"(runs {', '.join(f'{x:.0f}' for x in renders)} ms)")
    finally:
        srv.stop()


def sun_synchronous_drift() -> None:
    """At each model's natural Sun-synchronous inclination, an uncontrolled run with the matching force
    model: the fitted node rate against 0.9856 deg/day (the stated model error of the analytic curves)."""
    import math

    from orbitdeck.control import design_space as ds
    from orbitdeck.execution.trades import _propagate_child, body_for, fitted_node_rate_deg_per_day
    from orbitdeck.jobs.runner import run_job

    ss = math.radians(0.9856) / 86400.0
    print("natural Sun-synchronous inclination, thesis orbit (a = 1837.4 km): drift of an uncontrolled run")
    cases = [(2, 0, False, False, "j2", 1.0), (10, 0, False, False, "zonal", 1.0), (2, 0, True, False, "j2+earth", 1.0),
             (2, 0, True, False, "j2+earth", 27.3), (10, 10, True, True, "zonal+earth+sun", 1.0),
             (10, 10, True, True, "zonal+earth+sun", 27.3)]
    for degree, order, earth, sun, model, days in cases:
        base = thesis_base(days)
        base["gravity"] = {"model": "LP165P", "degree": degree, "order": order}
        base["perturbations"] = dict(base["perturbations"], earth=earth, sun=sun)
        i_ss = ds.natural_sun_synchronous_inclination(body_for("LP165P", degree), 1837.4, 0.0013, model, ss)
        r = run_job(_propagate_child(base, i_ss, days))
        rate = fitted_node_rate_deg_per_day(r["t_s"], r["elements"]["raan_deg"])
        print(f"  {model:16s} i = {i_ss:8.4f} deg, field {degree}x{order}, Earth {earth!s:5}, Sun {sun!s:5}, "
              f"{days:5.1f} d: {rate:.5f} deg/day ({100 * (rate / 0.9856 - 1):+.3f} %)")


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--skip-dask", action="store_true")
    ap.add_argument("--skip-design", action="store_true")
    ap.add_argument("--skip-browser", action="store_true")
    ap.add_argument("--skip-drift", action="store_true")
    args = ap.parse_args()
    import tempfile

    root = Path(tempfile.mkdtemp(prefix="orbitdeck-design-bench-"))
    print(f"load average before: {os.getloadavg()[0]:.2f} (2 cores shared)")
    if not args.skip_dask:
        map_speedup(args.repeats, root)
    if not args.skip_design:
        design_bench(root)
    if not args.skip_browser:
        browser_bench(root, max(args.repeats, 5))
    if not args.skip_drift:
        sun_synchronous_drift()
    print(f"load average after: {os.getloadavg()[0]:.2f}")


if __name__ == "__main__":
    main()
