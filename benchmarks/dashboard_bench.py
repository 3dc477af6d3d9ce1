"""Page-load speed of the dashboard (issue 6): time from a result being available to its first plot.

Starts the service on a free loopback port, runs the thesis' 105-day preset shortened to 50 days
sampled every 600 s (7201 samples) and, in Debian's Chromium, opens the finished job's result
page and its shared page REPEATS times each (a fresh page each time). Printed medians:

- fetch:      GET .../result?max_points=5000 until parsed JSON (the service's part);
- first plot: parsed JSON -> first figure (six element histories, 6 x 5000 points) drawn
              (the page's part; target <= 1 s);
- all plots:  parsed JSON -> every figure drawn;
- scene:      GET .../scene.viser (first request builds and caches the recording; median of the rest).

The same page timings are then taken for a control result: the in-plane hold preset (scheduled
A-node / B arcs) over 10 days, sampled every 600 s (1441 samples, ~490 arcs and mode switches:
eight figures with mode bands, costates and per-arc convergence).

Run: ``python3 benchmarks/dashboard_bench.py`` (about a minute). Needs /usr/bin/chromium and
the playwright package (the test extra).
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
from pathlib import Path

import httpx

REPO = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(REPO / "backend"))
CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
                 "--disable-component-update", "--disable-sync"]
REPEATS = 7


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def start_service(root: Path) -> tuple[subprocess.Popen, str]:
    port = free_port()
    env = {**os.environ, "PYTHONPATH": str(REPO / "backend"), "DATABASE_URL": f"sqlite:///{root / 'db.sqlite3'}",
           "ORBITDECK_RESULTS_DIR": str(root / "results"), "ORBITDECK_WORKERS": "1"}
    proc = subprocess.Popen([sys.executable, "-m", "uvicorn", "orbitdeck.api.app:create_app", "--factory",
                             "--host", "127.0.0.1", "--port", str(port)], cwd=REPO, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    url = f"http://127.0.0.1:{port}"
    for _ in range(300):
        try:
            if httpx.get(f"{url}/api/health", timeout=1).status_code == 200:
                return proc, url
        except httpx.HTTPError:
            time.sleep(0.2)
    raise RuntimeError("service did not start")


def run_job(url: str, preset: str = "thesis-fig-3.10-105d", **changes) -> str:
    from orbitdeck.jobs.presets import load_preset

    spec = load_preset(preset)
    spec.update(changes or {"duration_days": 50, "output_step_s": 600})
    job = httpx.post(f"{url}/api/jobs", json=spec, timeout=30).json()
    while True:
        status = httpx.get(f"{url}/api/jobs/{job['id']}", timeout=10).json()
        if status["status"] not in ("queued", "running"):
            assert status["status"] == "succeeded", status
            return job["id"]
        time.sleep(0.5)


def page_timings(browser, page_url: str) -> dict:
    page = browser.new_page(viewport={"width": 1280, "height": 800})
    page.goto(page_url)
    page.wait_for_selector("#result-body[data-rendered=true]", state="attached", timeout=60_000)
    t = page.evaluate("Object.fromEntries(window.orbitdeck.timings.map(t => [t.name, t.ms]))")
    t["allPlotsMs"] = page.evaluate("window.orbitdeck.allPlotsMs || null")
    page.close()
    return t


def main() -> None:
    from playwright.sync_api import sync_playwright

    with tempfile.TemporaryDirectory() as tmp:
        proc, url = start_service(Path(tmp))
        try:
            job_id = run_job(url)
            control_id = run_job(url, "control-inplane-periapsis-hold", duration_days=10, output_step_s=600)
            token = httpx.post(f"{url}/api/jobs/{job_id}/share", timeout=10).json()["token"]
            scene = []
            for _ in range(REPEATS):
                t0 = time.perf_counter()
                size = len(httpx.get(f"{url}/api/jobs/{job_id}/scene.viser", timeout=60).content)
                scene.append(time.perf_counter() - t0)
            with sync_playwright() as p:
                browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=CHROMIUM_ARGS)
                page_timings(browser, f"{url}/#job={job_id}")  # warm the service's downsampling cache
                page_timings(browser, f"{url}/#job={control_id}")
                for label, page_url in (("editor /#job=ID", f"{url}/#job={job_id}"), ("shared /s/TOKEN", f"{url}/s/{token}"),
                                        ("control /#job=ID", f"{url}/#job={control_id}")):
                    runs = [page_timings(browser, page_url) for _ in range(REPEATS)]
                    med = {k: statistics.median(r[k] for r in runs) for k in ("resultFetchMs", "firstPlotMs", "allPlotsMs")}
                    print(f"{label:18s} fetch {med['resultFetchMs']:7.1f} ms   first plot {med['firstPlotMs']:7.1f} ms   "
                          f"all plots {med['allPlotsMs']:7.1f} ms   (median of {REPEATS}; "
                          + ("10-day control result, 1441 points)" if label.startswith("control") else "50-day result, 5000 points)"))
                browser.close()
            print(f"scene.viser        first {1000 * scene[0]:7.1f} ms (builds it)   cached {1000 * statistics.median(scene[1:]):7.1f} ms   "
                  f"{size / 1e3:.0f} kB")
        finally:
            os.killpg(proc.pid, signal.SIGTERM)
            proc.wait(timeout=20)


if __name__ == "__main__":
    main()
