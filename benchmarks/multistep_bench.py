"""Gauss-Jackson against DOP853: the thesis Table 3.1 orbit, 20 days, LP165P 25x25, Moon only.

For each Gauss-Jackson corrector (PEC, PECE) and step and each DOP853 tolerance: evaluations per day, wall and CPU time (medians of
repeats), CPU cost per evaluation, and the final-position error against a DOP853 reference at rtol
5e-15 (its own error shown against rtol 1e-14). The floor line is the right-hand side alone
called in a compiled loop: the distance of each integrator to the cost of its evaluations.
Run: python benchmarks/multistep_bench.py [--repeat 5]
"""

from __future__ import annotations

import argparse
import os
import statistics
import time

import numba as nb
import numpy as np

from orbitdeck.physics.dynamics import build_force_model, state_rhs
from orbitdeck.physics.elements import elements_to_cartesian
from orbitdeck.physics.gravity.models import model_path
from orbitdeck.physics.timescales import utc_iso_to_jd_tdb
from orbitdeck.propagation.events import EventConfig
from orbitdeck.propagation.gauss_jackson import propagate_gauss_jackson
from orbitdeck.propagation.propagate import propagate

DAY = 86400.0
SPAN_DAYS = 20.0


@nb.njit(cache=True)
def _rhs_loop(m, y0, n):
    """n right-hand sides along a slowly moving state (the gravity cost without an integrator)."""
    out = np.empty(6)
    y = y0.copy()
    s = 0.0
    for k in range(n):
        y[0] = y0[0] + 1e-6 * k
        state_rhs(30.0 * k, y, m, out)
        s += out[3]
    return s


def _median_run(fn, repeats):
    """The result and the median wall and CPU (process) times: the CPU time is what the run itself spent,
    robust to the other sessions on a shared machine."""
    walls, cpus, traj = [], [], None
    for _ in range(repeats):
        w, c = time.perf_counter(), time.process_time()
        traj = fn()
        walls.append(time.perf_counter() - w)
        cpus.append(time.process_time() - c)
    return traj, statistics.median(walls), statistics.median(cpus)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args()
    jd = utc_iso_to_jd_tdb("2007-03-01T00:00:00Z")
    fm = build_force_model(str(model_path("LP165P")), 25, 25, jd, SPAN_DAYS * DAY, earth=False, sun=False)
    r, v = elements_to_cartesian(1837.4, 0.0013, np.pi / 2, np.radians(45), np.radians(45), 0.0, fm.mu)
    r, v = fm.inertial_to_rotating(0.0, r, v)
    y0 = np.concatenate([r[0], v[0]])
    T = SPAN_DAYS * DAY
    t_out = np.array([0.0, T])
    ev = EventConfig()  # the job default: equator crossings, poles, impact
    pf, pi, grav, eph, rot, _ = fm.model
    m = (pf, pi, grav, eph, rot, ev.extra())
    _rhs_loop(m, y0, 10)
    n_floor = 200_000
    _, _, floor_cpu = _median_run(lambda: _rhs_loop(m, y0, n_floor), args.repeat)
    floor_us = 1e6 * floor_cpu / n_floor
    propagate_gauss_jackson(fm, 0.0, y0, 3600.0, np.array([0.0, 3600.0]))  # load the compiled code
    ref = propagate(fm, 0.0, y0, T, t_out, rtol=5e-15, atol_km=5e-15, chunks=1)
    ref2 = propagate(fm, 0.0, y0, T, t_out, rtol=1e-14, atol_km=1e-14, chunks=1)
    print(f"20 d LP165P 25x25 Moon only; reference DOP853 rtol 5e-15 ({ref.rhs_evaluations} evaluations), its own "
          f"error vs rtol 1e-14: {1000 * np.linalg.norm(ref.y[-1, :3] - ref2.y[-1, :3]):.5f} m")
    print(f"floor: right-hand side alone {floor_us:.3f} µs (CPU) per evaluation; load average {os.getloadavg()[0]:.1f}")
    print(f"{'integrator':<33} {'evals':>8} {'evals/day':>10} {'wall s':>8} {'cpu s':>8} {'µs/eval':>8} {'× floor':>8} "
          f"{'final pos err m':>16}")
    rows = [(f"gauss_jackson {c} {h:g} s{' (default)' if c == 'pec' and h == 20 else ''}",
             lambda h=h, c=c: propagate_gauss_jackson(fm, 0.0, y0, T, t_out, step_s=h, events=ev, chunks=50, corrector=c))
            for c, steps in (("pece", (60.0, 40.0, 30.0, 20.0)), ("pec", (30.0, 25.0, 20.0, 15.0))) for h in steps]
    rows += [(f"dop853 rtol {rt:.0e}", lambda rt=rt: propagate(fm, 0.0, y0, T, t_out, rtol=rt, atol_km=rt * 1000,
                                                               events=ev, chunks=50))
             for rt in (1e-12, 2e-13, 1e-13, 3e-14)]
    for name, fn in rows:
        traj, wall, cpu = _median_run(fn, args.repeat)
        err_m = 1000 * np.linalg.norm(traj.y[-1, :3] - ref.y[-1, :3])
        us = 1e6 * cpu / traj.rhs_evaluations
        print(f"{name:<33} {traj.rhs_evaluations:>8d} {traj.rhs_evaluations / SPAN_DAYS:>10.0f} {wall:>8.3f} {cpu:>8.3f} "
              f"{us:>8.3f} {us / floor_us:>8.2f} {err_m:>16.5f}")


if __name__ == "__main__":
    main()
