"""Numerical checks: forced-CW integration matches the closed forms; nonlinear drift behaves as theory says."""

import math

import numpy as np
import pytest

from formation_helpers import N, T, designs
from orbitdeck.formation.bodies import target_orbit
from orbitdeck.formation.laws.static import design_static
from orbitdeck.formation.verify import compare, cw_rhs_factory, nonlinear_rhs_factory

R_GEO = 42164e3


@pytest.mark.parametrize("name,traj", designs(), ids=[d[0] for d in designs()])
def test_numerical_cw_path_matches_closed_form(name, traj):
    t = np.linspace(0, traj.duration, 60)
    summary, _ = compare(traj, t, "cw")
    assert summary["max_position_error_m"] < 1e-6 * summary["formation_size_m"]
    assert summary["max_velocity_error_ms"] < 1e-6 * N * summary["formation_size_m"]


def test_nonlinear_rhs_linearises_to_cw():
    law = lambda t, r, v: np.zeros(3)
    rng = np.random.default_rng(1)
    for rho in (1.0, 10.0):
        s = np.r_[rng.normal(0, rho, 3), rng.normal(0, rho * N, 3)]
        cw = np.array(cw_rhs_factory(N, law)(0.0, s))
        nl = np.array(nonlinear_rhs_factory(N, R_GEO, law)(0.0, s))
        # the difference is second order: ~ n^2 rho^2 / R
        assert np.max(np.abs(nl - cw)[3:]) < 10 * N * N * rho**2 / R_GEO


def test_nonlinear_drift_grows_with_the_square_of_formation_size():
    errs = []
    for x in (100.0, 1000.0):
        traj = design_static(N, [x, 0, 0], 3 * T)
        summary, _ = compare(traj, np.linspace(0, 3 * T, 31), "nonlinear", radius_m=R_GEO)
        errs.append(summary["final_position_error_m"])
    assert errs[1] / errs[0] == pytest.approx(100.0, rel=0.05)


def test_nonlinear_about_the_moon_small_formation_stays_close():
    moon = target_orbit("moon", 1837.4)
    n = moon.n
    traj = design_static(n, [10.0, 0, 10.0], 2 * 2 * math.pi / n)
    summary, series = compare(traj, np.linspace(0, traj.duration, 21), "nonlinear", radius_m=moon.radius_m)
    assert 0 < summary["max_error_over_size"] < 1e-3
    assert len(series["position_error_m"]) == 21
    assert summary["error_after_orbits"]["orbits"] == [1, 2]
