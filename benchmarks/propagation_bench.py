"""Propagation speed and accuracy: the thesis Table 3.1 orbit, 20 days, LP165P 25x25, Moon only.

Prints, for a range of tolerances, steps, rhs evaluations, wall time (median of repeats) and the
final-position error against a reference run at the tightest tolerance; then the 105-day thesis
run (25x25, Earth and Sun). Run: python benchmarks/propagation_bench.py [--quick]
"""

from __future__ import annotations

import statistics
import sys
import time

import numpy as np

t0 = time.perf_counter()
from orbitdeck.physics.dynamics import build_force_model  # noqa: E402
from orbitdeck.physics.elements import elements_to_cartesian  # noqa: E402
from orbitdeck.physics.gravity.models import model_path  # noqa: E402
from orbitdeck.physics.timescales import utc_iso_to_jd_tdb  # noqa: E402
from orbitdeck.propagation.propagate import propagate  # noqa: E402

IMPORT_S = time.perf_counter() - t0
DAY = 86400.0


def table_3_1_state(fm):
    r, v = elements_to_cartesian(1837.4, 0.0013, np.pi / 2, np.radians(45), np.radians(45), 0.0, fm.mu)
    r, v = fm.inertial_to_rotating(0.0, r, v)
    return np.concatenate([r[0], v[0]])


def timed(fm, y0, t_end, rtol, atol, repeats):
    t_out = np.array([0.0, t_end])
    walls, traj = [], None
    for _ in range(repeats):
        w = time.perf_counter()
        traj = propagate(fm, 0.0, y0, t_end, t_out, rtol=rtol, atol_km=atol, chunks=1)
        walls.append(time.perf_counter() - w)
    return traj, statistics.median(walls)


def cold_compile_seconds() -> float:
    """Wall time of a first run with an empty numba cache (what `orbitdeck warmup` pays once)."""
    import os
    import subprocess
    import tempfile

    env = dict(os.environ, NUMBA_CACHE_DIR=tempfile.mkdtemp())
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "orbitdeck", "warmup"], env=env, check=True, capture_output=True)
    return time.perf_counter() - t


def main(quick: bool = False):
    jd = utc_iso_to_jd_tdb("2007-03-01T00:00:00Z")
    fm = build_force_model(str(model_path("LP165P")), 25, 25, jd, 20 * DAY, earth=False, sun=False)
    y0 = table_3_1_state(fm)
    w = time.perf_counter()
    propagate(fm, 0.0, y0, 600.0, np.array([600.0]))  # first call: loads the cached compiled code
    first_call = time.perf_counter() - w
    print(f"import (incl. cached compiled kernels) {IMPORT_S:.2f} s; first short call {first_call:.2f} s")
    ref, ref_wall = timed(fm, y0, 20 * DAY, 5e-15, 5e-15, 1)
    ref2, _ = timed(fm, y0, 20 * DAY, 1e-14, 1e-14, 1)
    print(f"reference: rtol 5e-15, {ref.steps} steps, {ref_wall:.2f} s; its own error (vs rtol 1e-14) "
          f"< {1000 * np.linalg.norm(ref.y[-1, :3] - ref2.y[-1, :3]):.4f} m")
    print(f"{'rtol':>8} {'atol km':>8} {'steps':>7} {'rhs evals':>10} {'wall s':>8} {'final pos err m':>16}")
    for rtol in (1e-10, 1e-11, 3e-12, 1e-12, 5e-13, 2e-13, 1e-13, 3e-14):
        atol = rtol * 1000.0
        traj, wall = timed(fm, y0, 20 * DAY, rtol, atol, 1 if quick else 5)
        err_m = 1000 * np.linalg.norm(traj.y[-1, :3] - ref.y[-1, :3])
        print(f"{rtol:>8.0e} {atol:>8.0e} {traj.steps:>7d} {traj.rhs_evaluations:>10d} {wall:>8.3f} {err_m:>16.4f}")
    from orbitdeck.propagation.adams import propagate_adams

    for rtol in (1e-11, 1e-12, 1e-13):
        walls = []
        for _ in range(1 if quick else 3):
            w = time.perf_counter()
            tr = propagate_adams(fm, 0.0, y0, 20 * DAY, np.array([0.0, 20 * DAY]), rtol=rtol, atol_km=rtol * 1000)
            walls.append(time.perf_counter() - w)
        err_m = 1000 * np.linalg.norm(tr.y[-1, :3] - ref.y[-1, :3])
        print(f"adams (LSODA, Python loop) rtol {rtol:.0e}: {tr.rhs_evaluations} rhs evals, "
              f"{statistics.median(walls):.2f} s, final pos err {err_m:.4f} m")
    if quick:
        return
    print(f"numba compilation from an empty cache (once per machine): {cold_compile_seconds():.1f} s")
    fm105 = build_force_model(str(model_path("LP165P")), 25, 25, jd, 105 * DAY, earth=True, sun=True,
                              ephemeris="analytic")
    traj, wall = timed(fm105, table_3_1_state(fm105), 105 * DAY, 1e-12, 1e-9, 3)
    print(f"105-day thesis run (25x25, Earth+Sun, rtol 1e-12): {traj.steps} steps, {traj.rhs_evaluations} evals, "
          f"{wall:.2f} s")


if __name__ == "__main__":
    main(quick="--quick" in sys.argv)
