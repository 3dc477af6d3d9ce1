"""Benchmark of the controllers: per-arc solve time (both solvers) and the 50-day scheduled runs.

Prints medians of wall and CPU time. Targets (issue 13): the 50-day thesis run (thesis-fig-5.22-50-day) ≤ 8 s on
2 cores. ``--save``/``--compare`` (``control_timing``) keep and compare the figures of two builds: run it first
with ``PYTHONPATH=<other build>/backend`` and ``--save before.json``, then here with ``--compare before.json``.
Usage: python3 benchmarks/control_bench.py [--days 50] [--repeat 3] [--only SUBSTRING] [--save F] [--compare F]
"""

from __future__ import annotations

import argparse
import statistics

import control_timing as T
from orbitdeck.jobs.presets import load_preset
from orbitdeck.jobs.runner import run_job

PRESETS = {"thesis-fig-5.22-50-day": 8.0, "thesis-fig-5.22-50-day-controllable-B": None,
           "control-50-day-well-posed": None, "control-bang-bang-scheduled": None}


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--days", type=float, default=None, help="override the presets' duration")
    ap.add_argument("--only", default="", help="time only presets whose name contains this")
    ap.add_argument("--skip-arc", action="store_true", help="skip the per-arc solve figures")
    T.add_arguments(ap)
    args = ap.parse_args()
    T.warm_up("thesis-fig-5.22-50-day")
    if not args.skip_arc:
        for solver in ("stm", "transition-matrix"):
            spec = load_preset("thesis-table-5.1-node-only")
            spec["controller"]["solver"] = solver
            walls = []
            for _ in range(args.repeat):
                res = run_job(spec)
                walls.append(res["arcs"][0]["wall_s"])
            a = res["arcs"][0]
            print(f"per-arc solve, Table 5.1 node-only 0.03 d, {solver:>17}: median {statistics.median(walls) * 1e3:.1f} ms "
                  f"({a['iterations']} iterations, {a['integrations']} integrations, {a['steps']} steps)", flush=True)
    before = T.load(args.compare)
    records = []
    for name, target in PRESETS.items():
        if args.only not in name:
            continue
        rec, _res = T.time_preset(name, args.repeat, args.days)
        records.append(rec)
        print(T.report(rec, before, target), flush=True)
    T.save(args.save, records)


if __name__ == "__main__":
    main()
