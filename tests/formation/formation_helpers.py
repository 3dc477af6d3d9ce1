"""Shared fixtures for the formation tests: GEO mean motion and one design per law."""

import math

import numpy as np

from orbitdeck.formation.bodies import target_orbit
from orbitdeck.formation.laws.ballistic import design_ballistic, design_pco
from orbitdeck.formation.laws.circular import design_general_circle, design_single_axis, single_axis_circle_start
from orbitdeck.formation.laws.out_of_plane import design_modified_out_of_plane
from orbitdeck.formation.laws.static import design_static
from orbitdeck.formation.laws.sun_tracking import design_sun_tracking
from orbitdeck.formation.laws.transfers import design_nko_transfer

N = target_orbit("earth", 42164.0).n
T = 2 * math.pi / N
S = math.sqrt(0.5)


def designs():
    """(name, trajectory) for every law, a few orbits long."""
    r0, v0 = single_axis_circle_start(N, [0, 0, 0], 100.0)
    return [
        ("static-x", design_static(N, [1000.0, 20.0, -300.0], 2 * T)),
        ("bounded-ellipse", design_ballistic(N, [100.0, 30.0, 10.0], [0.01, -2 * N * 100.0, 0.002], 3 * T)),
        ("pco", design_pco(N, 100.0, 30.0, 2 * T)),
        ("single-axis", design_single_axis(N, r0, v0, 2 * T)),
        ("single-axis-offset", design_single_axis(N, [50.0, -20.0, 5.0], [0.003, 0.001, -0.0004], 2 * T)),
        ("general-circle", design_general_circle(N, [10.0, -40.0, 25.0], 100.0, [S, 0, S], [0, 1.0, 0], 1.7, 2 * T)),
        ("general-circle-neg-gamma", design_general_circle(N, [0, 0, 0], 80.0, [0, S, S], [1.0, 0, 0], -0.6, 2 * T)),
        ("modified-oop-k3", design_modified_out_of_plane(N, [100.0, 0, 100.0], [0, -2 * N * 100.0, 0], 3.0, 3 * T)),
        ("modified-oop-k0.5-circ", design_modified_out_of_plane(N, [100.0, 0, 50.0], [0, -2 * N * 100.0, 0.001], 0.5, T,
                                                                "single-axis-circular")),
        ("sun-tracking", design_sun_tracking(N, 100.0, 43.3, 0.99727, 365.25, 3 * T)),
        ("transfer-ballistic", design_nko_transfer(N, 100.0, 100.0, None, 0.5 * T, 1.5 * T)[0]),
        ("transfer-low-thrust", design_nko_transfer(N, 100.0, 100.0, 0.5, 0.5 * T, 1.25 * T)[0]),
    ]


def cw_residual(traj, t, h=20.0):
    """Residual of eq 1 with the law's own thrust, derivatives by 4th-order central finite differences
    of the closed-form position, relative to n^2 |r|max."""
    r = traj.position(t)
    rp, rm = traj.position(t + h), traj.position(t - h)
    rpp, rmm = traj.position(t + 2 * h), traj.position(t - 2 * h)
    acc_fd = (-rpp + 16 * rp - 30 * r + 16 * rm - rmm) / (12 * h * h)
    v_fd = (-rpp + 8 * rp - 8 * rm + rmm) / (12 * h)
    a = traj.thrust(t)
    x, z = r[:, 0], r[:, 2]
    rhs = np.stack([3 * N * N * x + 2 * N * v_fd[:, 1] + a[:, 0], -2 * N * v_fd[:, 0] + a[:, 1], -N * N * z + a[:, 2]], axis=1)
    scale = N * N * np.max(np.linalg.norm(r, axis=1))
    return np.max(np.abs(acc_fd - rhs)) / scale
