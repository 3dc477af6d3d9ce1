"""The year-long Sun-synchronous maintenance run with a catalog thruster in one job (issue 10 §6).

Runs the preset ``campaign-365-day-nasa-457m`` (or ``--days N`` of it) with progress, and prints the wall and
CPU time (medians over ``--repeat``), the propellant, the final mass, the largest node and inclination errors and
the verdict. Target (issue 13): 365 days in ≤ 60 s on a 2-core machine. ``--save``/``--compare`` as in
``control_bench.py`` (``control_timing``).
"""

from __future__ import annotations

import argparse
import sys
import time

import control_timing as T

TARGET_S = 60.0


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--days", type=float, default=365.0)
    ap.add_argument("--preset", default="campaign-365-day-nasa-457m")
    ap.add_argument("--quiet", action="store_true", help="no progress lines")
    T.add_arguments(ap)
    ap.set_defaults(repeat=1)
    args = ap.parse_args()
    last = [0.0]
    t0 = [0.0]

    def progress(f, msg):
        if f < last[0]:
            last[0], t0[0] = 0.0, time.perf_counter()
        if f - last[0] >= 0.05 or f >= 1.0:
            last[0] = f
            print(f"  {100 * f:5.1f} %  {msg}  ({time.perf_counter() - t0[0]:.0f} s)", file=sys.stderr, flush=True)

    T.warm_up(args.preset)
    t0[0] = time.perf_counter()
    rec, res = T.time_preset(args.preset, args.repeat, args.days, None if args.quiet else progress)
    print(T.report(rec, T.load(args.compare), TARGET_S if args.days == 365.0 else None))
    f, s = res["feasibility"], res["summary"]
    print(f"  {s['duration_days']:.2f} d, {rec['wall_median_s'] / s['duration_days']:.2f} s/day wall, status {res['status']}")
    print(f"  propellant {s['propellant_kg']:.3f} kg, final mass {s['mass_end_kg']:.3f} kg, Δv {s['dv_ms']:.1f} m/s "
          f"({f['dv_to_floor']:.3f} × floor {f['dv_floor_ms']:.1f} m/s), peak {s['thrust_max_N']:.4f} N")
    print(f"  node error max {f['node_error_max_deg']:.4f} deg, inclination error max {f['inclination_error_max_deg']:.4f} deg, "
          f"verdict {f['verdict']} {[r['limit'] for r in f['reasons']]}")
    T.save(args.save, [rec])


if __name__ == "__main__":
    main()
