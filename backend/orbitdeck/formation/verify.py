"""Numerical checks of a designed formation, independent of the closed forms.

``cw``: integrate the forced CW equations (eq 1a-c) with the law's own thrust command (feedback on
the integrated state where the paper writes the law so) by DOP853 at rtol 1e-12 from the design's
initial state, and compare with the closed-form path: the analytic and numerical paths must agree.

``nonlinear`` (beyond the paper): the same thrust command in the exact two-body relative motion
about a point-mass central body, in the frame rotating with the circular target orbit,

    xdd = 2 n yd + n^2 (R + x) f,  ydd = -2 n xd + n^2 y f,  zdd = -n^2 z (1 - f),
    f = 1 - (R / |R + rho|)^3  (evaluated without cancellation),

whose linearisation is eq 1. The position error against the CW design after N orbits, relative
to the formation size, shows where the linear laws stop being valid.
"""

from __future__ import annotations

import math
import time
from typing import Callable

import numpy as np
from scipy.integrate import solve_ivp

from orbitdeck.formation.motion import Trajectory

RTOL = 1e-12
ATOL = 1e-12  # m and m/s

ProgressFn = Callable[[float, str], None]


def cw_rhs_factory(n: float, law):
    n2 = n * n

    def rhs(t, s):
        a = law(t, s[0:3], s[3:6])
        return [s[3], s[4], s[5],
                3.0 * n2 * s[0] + 2.0 * n * s[4] + a[0],
                -2.0 * n * s[3] + a[1],
                -n2 * s[2] + a[2]]

    return rhs


def one_minus_cube_ratio(radius_m: float, x: float, y: float, z: float) -> float:
    """f = 1 - (R/r)^3 with r = |(R + x, y, z)|, accurate for |rho| << R."""
    q = (2.0 * radius_m * x + x * x + y * y + z * z) / (radius_m * radius_m)
    return -math.expm1(-1.5 * math.log1p(q))


def nonlinear_rhs_factory(n: float, radius_m: float, law):
    n2 = n * n

    def rhs(t, s):
        x, y, z = s[0], s[1], s[2]
        f = one_minus_cube_ratio(radius_m, x, y, z)
        a = law(t, s[0:3], s[3:6])
        return [s[3], s[4], s[5],
                2.0 * n * s[4] + n2 * (radius_m + x) * f + a[0],
                -2.0 * n * s[3] + n2 * y * f + a[1],
                -n2 * z * (1.0 - f) + a[2]]

    return rhs


def integrate(traj: Trajectory, t_out: np.ndarray, dynamics: str, radius_m: float | None = None,
              progress: ProgressFn | None = None, chunks: int = 20, rtol: float = RTOL, atol: float = ATOL):
    """Integrate from the design's initial state; return (r [N,3], v [N,3], rhs evaluations).

    Each segment is integrated separately (the thrust may jump at its boundaries) and long
    segments in ``chunks`` pieces so that ``progress`` is called regularly.
    """
    t_out = np.asarray(t_out, dtype=float)
    out = np.full((len(t_out), 6), np.nan)
    r0, v0 = traj.initial_state()
    state = np.r_[r0, v0]
    nfev = 0
    total = traj.duration
    piece = total / chunks
    for k, seg in enumerate(traj.segments):
        if dynamics == "cw":
            rhs = cw_rhs_factory(traj.n, seg.law)
        else:
            rhs = nonlinear_rhs_factory(traj.n, radius_m, seg.law)
        edges = np.unique(np.r_[np.arange(seg.t_start, seg.t_end, piece), seg.t_end])
        last_seg = k == len(traj.segments) - 1
        for j, (a, b) in enumerate(zip(edges[:-1], edges[1:])):
            last = last_seg and j == len(edges) - 2
            mask = (t_out >= a) & ((t_out <= b) if last else (t_out < b))
            te = t_out[mask]
            t_eval = te if len(te) and te[-1] == b else np.r_[te, b]
            sol = solve_ivp(rhs, (a, b), state, method="DOP853", rtol=rtol, atol=atol, t_eval=t_eval)
            if not sol.success:
                raise RuntimeError(f"{dynamics} integration failed at t = {sol.t[-1]:.1f} s: {sol.message}")
            nfev += sol.nfev
            if len(te):
                out[mask] = sol.y[:, : len(te)].T
            state = sol.y[:, -1]
            if progress is not None:
                progress(b / total, f"{dynamics} integration t = {b:.0f} s")
    return out[:, :3], out[:, 3:], nfev


def orbits_until(error_m: np.ndarray, t_s: np.ndarray, threshold_m: float, n: float) -> float | None:
    """First time (in target orbits) the error exceeds ``threshold_m``, linearly interpolated; None if never."""
    above = np.nonzero(error_m > threshold_m)[0]
    if len(above) == 0:
        return None
    i = above[0]
    if i == 0:
        return 0.0
    t = t_s[i - 1] + (threshold_m - error_m[i - 1]) / (error_m[i] - error_m[i - 1]) * (t_s[i] - t_s[i - 1])
    return float(t * n / (2 * math.pi))


def compare(traj: Trajectory, t_s: np.ndarray, dynamics: str, radius_m: float | None = None,
            progress: ProgressFn | None = None) -> tuple[dict, dict]:
    """Integrate and compare with the closed form. Returns (scalar summary, per-sample series)."""
    n = traj.n
    period = 2 * math.pi / n
    orbit_times = np.arange(1, math.floor(traj.duration / period + 1e-9) + 1) * period
    t_all = np.unique(np.r_[t_s, orbit_times])
    t0 = time.perf_counter()
    r_num, v_num, nfev = integrate(traj, t_all, dynamics, radius_m, progress)
    wall = time.perf_counter() - t0
    r_cf, v_cf = traj.position(t_all), traj.velocity(t_all)
    err_r = np.linalg.norm(r_num - r_cf, axis=1)
    err_v = np.linalg.norm(v_num - v_cf, axis=1)
    size = float(max(np.max(np.linalg.norm(r_cf, axis=1)), 1e-300))
    at_orbit = np.searchsorted(t_all, orbit_times)
    at_sample = np.searchsorted(t_all, t_s)
    summary = {
        "dynamics": dynamics,
        "method": f"scipy solve_ivp DOP853, rtol {RTOL:g}, atol {ATOL:g} (m, m/s)",
        "thrust": "the law's own command (feedback on the integrated state for eq 4, 7, 10; explicit in time for eq 9, 13)",
        "formation_size_m": size,
        "max_position_error_m": float(np.max(err_r)),
        "final_position_error_m": float(err_r[-1]),
        "max_velocity_error_ms": float(np.max(err_v)),
        "max_error_over_size": float(np.max(err_r) / size),
        "error_after_orbits": {
            "orbits": [int(k) for k in range(1, len(orbit_times) + 1)],
            "position_error_m": err_r[at_orbit].tolist(),
        },
        "orbits_until_1pct_of_size": orbits_until(err_r, t_all, 0.01 * size, n),
        "orbits_until_10pct_of_size": orbits_until(err_r, t_all, 0.10 * size, n),
        "rhs_evaluations": int(nfev),
        "wall_s": wall,
    }
    if radius_m is not None:
        summary["target_radius_m"] = radius_m
    series = {"r_rel_m": r_num[at_sample], "position_error_m": err_r[at_sample]}
    return summary, series
