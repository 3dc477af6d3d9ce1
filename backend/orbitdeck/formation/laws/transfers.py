"""Transfers between oppositely displaced non-Keplerian orbits (paper §5).

A displaced NKO holds z = z0 with a_z = n^2 z0 (eq 4c) while the in-plane motion is the bounded
ellipse (ydot0 = -2 n x0). Ballistic transfer: thrust off, eq 2c carries z0 -> -z0 in T/2 at zero
cost. Low-thrust transfer: a_z = lambda^2 z with k < 1 (eq 10-12), z0 -> -z0 in half the
modified period, k T / 2, with peak |a_z| = n^2 (1/k^2 - 1) z0 at both ends.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from orbitdeck.formation.laws.axes import Axis, assemble, ballistic_inplane, ballistic_z, held
from orbitdeck.formation.laws.out_of_plane import lambda_squared, modified_z
from orbitdeck.formation.motion import Segment, Trajectory


@dataclass(frozen=True)
class TransferSummary:
    t_start_s: float
    t_end_s: float
    duration_s: float
    duration_orbits: float
    peak_accel_ms2: float
    maintenance_accel_ms2: float

    def as_dict(self) -> dict:
        d = dict(self.__dict__)
        d["peak_to_maintenance"] = (
            self.peak_accel_ms2 / self.maintenance_accel_ms2 if self.maintenance_accel_ms2 > 0 else None
        )
        return d


def transfer_time(n: float, k: float | None) -> float:
    """Half the out-of-plane period: pi/n ballistic (k = 1), pi k / n low thrust [s]."""
    return math.pi * (1.0 if k is None else k) / n


def peak_transfer_accel(n: float, z0: float, k: float | None) -> float:
    """Peak |a_z| during the transfer: 0 ballistic, |lambda^2| z0 = n^2 (1/k^2 - 1) z0 for k < 1."""
    return 0.0 if k is None else abs(lambda_squared(n, k)) * abs(z0)


def _nko_hold(t0, t1, r_xy, v_xy, z, n) -> Segment:
    ax, ay = ballistic_inplane(np.r_[r_xy, 0.0], np.r_[v_xy, 0.0], n)
    a_z = n * n * z

    def law(t, r, v):
        return np.array([0.0, 0.0, n * n * r[2]])  # eq 4c on the held displacement

    return assemble(t0, t1, ax, ay, held(z, a_z), law, f"NKO hold z={z:g} m")


def _transfer_arc(t0, t1, r_xy, v_xy, z0, n, k) -> Segment:
    ax, ay = ballistic_inplane(np.r_[r_xy, 0.0], np.r_[v_xy, 0.0], n)
    if k is None:
        az: Axis = ballistic_z(z0, 0.0, n)

        def law(t, r, v):
            return np.zeros(3)

        label = "ballistic transfer"
    else:
        az = modified_z(z0, 0.0, n, k)
        lam2 = lambda_squared(n, k)

        def law(t, r, v):
            return np.array([0.0, 0.0, lam2 * r[2]])

        label = f"low-thrust transfer k={k:g}"
    return assemble(t0, t1, ax, ay, az, law, label)


def design_nko_transfer(n: float, z0_m: float, x0_m: float, k: float | None, hold_before_s: float,
                        duration_s: float) -> tuple[Trajectory, TransferSummary]:
    """NKO at +z0 for ``hold_before_s``, the transfer (ballistic if k is None, else low thrust,
    k < 1), then the NKO at -z0 until ``duration_s`` (arcs are cut there if it ends earlier).
    Each arc starts from the closed-form end state of the previous one."""
    r_xy = np.array([x0_m, 0.0])
    v_xy = np.array([0.0, -2.0 * n * x0_m])
    t1 = hold_before_s
    t2 = t1 + transfer_time(n, k)
    arcs: list[Segment] = []
    if t1 > 0:
        arcs.append(_nko_hold(0.0, t1, r_xy, v_xy, z0_m, n))
        r_xy, v_xy = arcs[-1].position(t1)[:2], arcs[-1].velocity(t1)[:2]
    arcs.append(_transfer_arc(t1, t2, r_xy, v_xy, z0_m, n, k))
    if duration_s > t2:
        r_xy, v_xy = arcs[-1].position(t2)[:2], arcs[-1].velocity(t2)[:2]
        arcs.append(_nko_hold(t2, duration_s, r_xy, v_xy, -z0_m, n))
    kept = [replace(s, t_end=min(s.t_end, duration_s)) for s in arcs if s.t_start < duration_s]
    summary = TransferSummary(
        t_start_s=t1, t_end_s=t2, duration_s=t2 - t1, duration_orbits=(t2 - t1) * n / (2 * math.pi),
        peak_accel_ms2=peak_transfer_accel(n, z0_m, k), maintenance_accel_ms2=n * n * abs(z0_m),
    )
    return Trajectory(kept, n), summary
