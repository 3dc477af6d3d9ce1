"""Measure how long every preset takes to run, for the preset picker's "expected run time".

Each preset runs once in this process after a warm-up job (compiled kernels loaded, as in a warm
worker), so the figure is the compute time a designer waits for on this machine, not counting the
queue. ``--write`` stores the figures in ``data/preset_run_times.json`` with the machine, date
and code version they were measured with; the API serves them beside each preset.

    .venv/bin/python benchmarks/preset_run_times.py [--only SUBSTRING] [--write]
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import os
import platform
import statistics
import time

from orbitdeck import __version__
from orbitdeck.jobs.presets import list_presets, load_preset, run_times_path
from orbitdeck.jobs.runner import run_job


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--only", default="", help="run only presets whose name contains this")
    ap.add_argument("--write", action="store_true", help="store the figures in data/preset_run_times.json")
    args = ap.parse_args()

    warm = load_preset("thesis-table-3.1-20d-25x25")
    warm.update(duration_days=0.01, name=None)
    run_job(warm)

    seconds: dict[str, float] = {}
    for p in list_presets():
        if args.only not in p["name"]:
            continue
        t0 = time.perf_counter()
        result = run_job(load_preset(p["name"]))
        wall = time.perf_counter() - t0
        seconds[p["name"]] = round(wall, 2)
        print(f"{p['name']:48s} {wall:8.2f} s  {result.get('status', '')}", flush=True)
    if seconds:
        print(f"{len(seconds)} presets: median {statistics.median(seconds.values()):.2f} s, "
              f"total {sum(seconds.values()):.1f} s, longest {max(seconds.values()):.1f} s")
    if args.write:
        path = run_times_path()
        old = json.loads(path.read_text()) if path.is_file() else {}
        record = {
            "measured_on": f"{os.cpu_count()} cores, {platform.machine()}, {platform.python_implementation()} {platform.python_version()}",
            "date": dt.date.today().isoformat(),
            "code_version": __version__,
            "load_average": round(os.getloadavg()[0], 2),
            "seconds": {**old.get("seconds", {}), **seconds},
        }
        path.write_text(json.dumps(record, indent=1, sort_keys=True) + "\n")
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
