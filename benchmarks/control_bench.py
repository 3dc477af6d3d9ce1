"""Benchmark of the controllers: per-arc solve time (both solvers) and the 50-day scheduled run.

Prints medians. Target (issue 3): the 50-day run of thesis §5.4 in <= 60 s wall on 2 cores.
Usage: python3 benchmarks/control_bench.py [--days 50] [--repeat 3]
"""

from __future__ import annotations

import argparse
import statistics
import time

from orbitdeck.jobs.presets import load_preset
from orbitdeck.jobs.runner import run_job


def _timed(spec) -> tuple[float, dict]:
    t0 = time.perf_counter()
    res = run_job(spec)
    return time.perf_counter() - t0, res


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--days", type=float, default=50.0)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    run_job(load_preset("thesis-fig-5.18-combined"))  # compile / load caches
    for solver in ("stm", "transition-matrix"):
        spec = load_preset("thesis-table-5.1-node-only")
        spec["controller"]["solver"] = solver
        walls = []
        for _ in range(args.repeat):
            _w, res = _timed(spec)
            walls.append(res["arcs"][0]["wall_s"])
        a = res["arcs"][0]
        print(f"per-arc solve, Table 5.1 node-only 0.03 d, {solver:>17}: median {statistics.median(walls) * 1e3:.1f} ms "
              f"({a['iterations']} iterations, {a['integrations']} integrations, {a['steps']} steps)")
    for name in ("thesis-fig-5.22-50-day-controllable-B", "thesis-fig-5.22-50-day", "control-50-day-well-posed"):
        spec = load_preset(name)
        spec["duration_days"] = args.days
        wall, res = _timed(spec)
        arcs = res["arcs"]
        per_arc = statistics.median(a["wall_s"] for a in arcs) * 1e3
        print(f"{name} ({args.days:g} d): {wall:.1f} s wall, {len(arcs)} arcs, median arc {per_arc:.1f} ms, "
              f"status {res['status'][:50]}, node +{res['summary']['node_change_deg']:.2f} deg, "
              f"incl err max {res['summary']['inclination_error_max_deg']:.3f} deg, thrust max {res['thrust_max_N']:.2f} N, "
              f"dv {res['dv_ms']:.1f} m/s, periapsis {res['periapsis_alt_km'][0]:.1f} -> {res['periapsis_alt_km'][-1]:.1f} km")


if __name__ == "__main__":
    main()
