"""The paper's figures 2, 3, 4, 5, 6, 9, 10 and 11 regenerated as JSON-ready data (m, s, m/s^2).

Each function returns a dict with ``figure``, ``title``, ``source`` (paper section), ``assumptions``
(what the paper does not state and we chose), the plotted arrays and the figure's key numbers.
Default target: GEO, n from 42164 km and Earth's GM (eq 3).
"""

from __future__ import annotations

import math

import numpy as np

from orbitdeck.formation.bodies import target_orbit
from orbitdeck.formation.laws.ballistic import design_ballistic
from orbitdeck.formation.laws.circular import design_single_axis, single_axis_circle_start
from orbitdeck.formation.laws.out_of_plane import design_modified_out_of_plane
from orbitdeck.formation.laws.static import reachable_ellipse, static_thrust
from orbitdeck.formation.laws.sun_tracking import (
    JULIAN_YEAR_S, PAPER_GAMMA, PAPER_K, design_sun_tracking, sun_direction_rotating, tracking_error_deg,
)
from orbitdeck.formation.laws.transfers import design_nko_transfer
from orbitdeck.formation.motion import Trajectory

GEO_N = target_orbit("earth", 42164.0).n


def _round(a, digits: int = 9):
    return np.round(np.asarray(a, dtype=float), digits).tolist()


def trajectory_arrays(traj: Trajectory, samples: int) -> dict:
    t = np.unique(np.r_[np.linspace(0.0, traj.duration, samples), traj.boundaries()])
    r = traj.position(t)
    a = traj.thrust(t)
    return {"t_s": _round(t, 3), "r_rel_m": _round(r, 6), "a_cmd_ms2": _round(a, 15),
            "a_mag_ms2": _round(np.linalg.norm(a, axis=1), 15)}


def fig2_bounded_ellipse(n: float = GEO_N, x0_m: float = 100.0, samples: int = 361) -> dict:
    period = 2 * math.pi / n
    traj = design_ballistic(n, [x0_m, 0, 0], [0, -2 * n * x0_m, 0], period)
    data = trajectory_arrays(traj, samples)
    r = np.array(data["r_rel_m"])
    ratio = float(np.ptp(r[:, 1]) / np.ptp(r[:, 0]))
    return {"figure": "2", "title": "Bounded ballistic x-y motion with ydot0 + 2 n x0 = 0", "source": "§2, eq 2",
            "assumptions": f"x0 = {x0_m:g} m, xdot0 = 0, one orbit (the paper gives no amplitude)",
            "axis_ratio_y_over_x": ratio, **data}


def fig3_reachable_surface(n: float = GEO_N, accels_ms2=(1e-6, 0.75e-6, 0.5e-6), y_range_m=(-100.0, 100.0),
                           ny: int = 21, nphi: int = 73) -> dict:
    y = np.linspace(*y_range_m, ny)
    phi = np.linspace(0.0, 2 * math.pi, nphi)
    surfaces = []
    for acc in accels_ms2:
        x, z = reachable_ellipse(n, acc, phi)
        surfaces.append({"accel_ms2": acc, "x_m": _round(np.tile(x, (ny, 1)), 6), "y_m": _round(np.repeat(y[:, None], nphi, 1), 6),
                         "z_m": _round(np.tile(z, (ny, 1)), 6), "x_semi_axis_m": acc / (3 * n * n), "z_semi_axis_m": acc / (n * n)})
    return {"figure": "3", "title": "Static positions reachable with a fixed thrust magnitude", "source": "§3, eq 4",
            "assumptions": "surface = {(3 n^2 x)^2 + (n^2 z)^2 = |a|^2} for every y (a_y = 0)", "surfaces": surfaces}


def fig4_thrust_field(n: float = GEO_N, extent_m: float = 100.0, points: int = 11) -> dict:
    g = np.linspace(-extent_m, extent_m, points)
    X, Z = np.meshgrid(g, g)
    a = static_thrust(n, [X, 0.0 * X, Z])
    return {"figure": "4", "title": "Thrust vector field for static formations in the x-z plane", "source": "§3, eq 4",
            "assumptions": f"grid +-{extent_m:g} m, {points} x {points} points", "x_m": _round(g), "z_m": _round(g),
            "a_x_ms2": _round(a[0], 15), "a_z_ms2": _round(a[2], 15)}


def fig5_single_axis_circle(n: float = GEO_N, radius_m: float = 100.0, samples: int = 361) -> dict:
    r0, v0 = single_axis_circle_start(n, [0, 0, 0], radius_m)
    traj = design_single_axis(n, r0, v0, 2 * math.pi / n)
    data = trajectory_arrays(traj, samples)
    rho = np.linalg.norm(np.array(data["r_rel_m"])[:, :2], axis=1)
    return {"figure": "5", "title": "Forced circular relative orbit with single-axis thrust a_x = -3 n^2 x",
            "source": "§4.1, eq 7",
            "assumptions": "x0 = 100 m, ydot0 = -2 n x0, others 0 (the text's y0 = 100 m with x0 = 0 gives ydot0 = 0 "
                           "and no motion; the stated ydot0 = -2 n x0 only makes sense with x0 = 100 m); one orbit = two laps",
            "radius_min_m": float(rho.min()), "radius_max_m": float(rho.max()),
            "circle_period_orbits": 0.5, **data}


def fig6_modified_out_of_plane(n: float = GEO_N, k: float = 3.0, x0_m: float = 100.0, z0_m: float = 100.0,
                               orbits: float = 3.0, samples: int = 721) -> dict:
    traj = design_modified_out_of_plane(n, [x0_m, 0, z0_m], [0, -2 * n * x0_m, 0], k, orbits * 2 * math.pi / n)
    data = trajectory_arrays(traj, samples)
    return {"figure": "6", "title": f"Thrust proportional to z displacement, k = {k:g}", "source": "§4.2, eq 10-12",
            "assumptions": "x0 = z0 = 100 m, y0 = 0, xdot0 = zdot0 = 0, ydot0 = -2 n x0, three orbits (as the paper)",
            "z_period_orbits": k, **data}


def fig9_sun_tracking(n: float = GEO_N, radius_m: float = 100.0, z_amplitude_m: float = 43.3,
                      gamma: float = PAPER_GAMMA, k: float = PAPER_K, duration_s: float = JULIAN_YEAR_S,
                      samples_per_day: int = 24) -> dict:
    traj = design_sun_tracking(n, radius_m, z_amplitude_m, gamma, k, duration_s)
    data = trajectory_arrays(traj, int(duration_s / 86400 * samples_per_day) + 1)
    r = np.array(data["r_rel_m"])
    err = tracking_error_deg(r, sun_direction_rotating(np.array(data["t_s"]), n))
    return {"figure": "9", "title": "Chaser tracking the Sun vector about a GEO target for one year",
            "source": "§4.3, eq 13 and eq 10", "assumptions": f"r = {radius_m:g} m, z between +-{z_amplitude_m:g} m, "
            f"gamma = {gamma}, k = {k}; start at local noon, minimum declination; {samples_per_day} samples/day",
            "z_min_m": float(r[:, 2].min()), "z_max_m": float(r[:, 2].max()),
            "tracking_error_deg": _round(err, 6), "tracking_error_max_deg": float(err.max()), **data}


def _transfer_fig(figure: str, n: float, z0_m: float, x0_m: float, k: float | None, hold_orbits: float,
                  samples: int) -> dict:
    period = 2 * math.pi / n
    t_transfer = (0.5 if k is None else 0.5 * k) * period
    traj, summary = design_nko_transfer(n, z0_m, x0_m, k, hold_orbits * period, (2 * hold_orbits) * period + t_transfer)
    data = trajectory_arrays(traj, samples)
    return {"figure": figure, "source": "§5", "transfer": summary.as_dict(),
            "assumptions": f"z0 = {z0_m:g} m, in-plane bounded ellipse x0 = {x0_m:g} m (the paper gives none), "
                           f"{hold_orbits:g} orbit on each NKO around the transfer", **data}


def fig10_ballistic_transfer(n: float = GEO_N, z0_m: float = 100.0, x0_m: float = 100.0, hold_orbits: float = 0.5,
                             samples: int = 721) -> dict:
    d = _transfer_fig("10", n, z0_m, x0_m, None, hold_orbits, samples)
    d["title"] = "Ballistic patching between displaced NKOs (thrust off for half an orbit)"
    return d


def fig11_low_thrust_transfer(n: float = GEO_N, z0_m: float = 100.0, x0_m: float = 100.0, k: float = 0.5,
                              hold_orbits: float = 0.5, samples: int = 721) -> dict:
    d = _transfer_fig("11", n, z0_m, x0_m, k, hold_orbits, samples)
    d["title"] = f"Forced low-thrust patching between displaced NKOs (k = {k:g})"
    return d


def all_figures(quick: bool = False) -> dict:
    return {
        "fig2": fig2_bounded_ellipse(), "fig3": fig3_reachable_surface(), "fig4": fig4_thrust_field(),
        "fig5": fig5_single_axis_circle(), "fig6": fig6_modified_out_of_plane(),
        "fig9": fig9_sun_tracking(samples_per_day=4 if quick else 24),
        "fig10": fig10_ballistic_transfer(), "fig11": fig11_low_thrust_transfer(),
    }
