"""Formation-flying cost: median wall time of a one-year static job and of its nonlinear verification.

Run: python benchmarks/formation_bench.py [--repeats 5]
"""

import argparse
import math
import statistics
import time

import numpy as np

from orbitdeck.formation.bodies import target_orbit
from orbitdeck.formation.budgets import dv_per_axis
from orbitdeck.formation.laws.static import design_static
from orbitdeck.formation.laws.sun_tracking import design_sun_tracking
from orbitdeck.formation.verify import compare
from orbitdeck.jobs.presets import load_preset
from orbitdeck.jobs.runner import run_job

YEAR = 365.25 * 86400.0


def median_s(fn, repeats: int) -> tuple[float, object]:
    times, out = [], None
    for _ in range(repeats):
        t0 = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times), out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeats", type=int, default=5)
    args = ap.parse_args()
    geo = target_orbit("earth", 42164.0)
    n = geo.n
    t = np.linspace(0.0, YEAR, 1462)
    static = design_static(n, [1000.0, 0.0, 0.0], YEAR)
    sun = design_sun_tracking(n, 100.0, 43.3, 0.99727, 365.25, YEAR)

    cases = [
        ("static x 1 km, 1 year: job (preset, verify none)",
         lambda: run_job(load_preset("paper-static-x-1km") | {"verify": "none"})),
        ("static x 1 km, 1 year: job (preset, verify cw)",
         lambda: run_job(load_preset("paper-static-x-1km") | {"verify": "cw"})),
        ("static x 1 km, 1 year: nonlinear verification only", lambda: compare(static, t, "nonlinear", radius_m=geo.radius_m)),
        ("sun tracking, 1 year: exact per-axis Δv only", lambda: dv_per_axis(sun)),
        ("sun tracking, 1 year: CW verification only", lambda: compare(sun, np.linspace(0, YEAR, 8767), "cw")),
    ]
    print(f"formation benchmarks, median of {args.repeats} (GEO, n = {n:.6e} rad/s, T = {2 * math.pi / n:.1f} s)")
    for label, fn in cases:
        med, out = median_s(fn, args.repeats)
        extra = ""
        if isinstance(out, tuple) and isinstance(out[0], dict):
            extra = f"  ({out[0]['rhs_evaluations']} RHS evaluations)"
        print(f"  {label:<58} {med * 1e3:9.1f} ms{extra}")


if __name__ == "__main__":
    main()
