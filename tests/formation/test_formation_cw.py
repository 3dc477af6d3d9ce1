"""CW dynamics (eq 1-3): the ballistic closed form against independent truths."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from formation_helpers import N, T
from orbitdeck.formation.bodies import mean_motion, target_orbit
from orbitdeck.formation.cw import (
    along_track_drift_rate, ballistic_state, cw_acceleration, no_drift_ydot, pco_initial_state,
)

RNG = np.random.default_rng(4)
STATES = [(RNG.normal(0, 200, 3), RNG.normal(0, 0.02, 3)) for _ in range(5)]


def test_geo_period_is_one_sidereal_day():
    # Kepler's third law for R = 42164 km: the period is a sidereal day (86164.09 s) to within 1 s
    assert abs(target_orbit("earth", 42164.0).period_s - 86164.0905) < 1.0
    assert mean_motion(398600.4418e9, 42164e3) == pytest.approx(7.2921e-5, rel=1e-4)


@pytest.mark.parametrize("r0,v0", STATES)
def test_eq2_satisfies_eq1_by_finite_differences(r0, v0):
    t = np.linspace(0, 3 * T, 97)
    h = 5.0
    r, v = ballistic_state(t, r0, v0, N)
    rp, _ = ballistic_state(t + h, r0, v0, N)
    rm, _ = ballistic_state(t - h, r0, v0, N)
    acc_fd = (rp - 2 * r + rm) / h**2
    rhs = np.array([cw_acceleration(N, ri, vi, np.zeros(3)) for ri, vi in zip(r, v)])
    scale = N * N * np.max(np.abs(r)) + N * np.max(np.abs(v))
    assert np.max(np.abs(acc_fd - rhs)) / scale < 1e-6
    assert np.max(np.abs((rp - rm) / (2 * h) - v)) / np.max(np.abs(v)) < 1e-6  # eq 2 velocities are d/dt eq 2
    r00, v00 = ballistic_state(0.0, r0, v0, N)
    assert np.allclose(r00[0], r0, atol=1e-9) and np.allclose(v00[0], v0, atol=1e-12)


@pytest.mark.parametrize("r0,v0", STATES[:2])
def test_zero_thrust_integration_reproduces_eq2(r0, v0):
    t = np.linspace(0, 5 * T, 51)
    sol = solve_ivp(lambda tt, s: np.r_[s[3:], cw_acceleration(N, s[:3], s[3:], np.zeros(3))], (0, t[-1]),
                    np.r_[r0, v0], method="DOP853", rtol=1e-12, atol=1e-12, t_eval=t)
    r, _ = ballistic_state(t, r0, v0, N)
    assert np.max(np.abs(sol.y[:3].T - r)) < 1e-6 * max(1.0, np.max(np.abs(r)))


def test_no_drift_condition_gives_bounded_two_to_one_ellipse():
    x0 = 100.0
    t = np.linspace(0, 10 * T, 4001)
    r, _ = ballistic_state(t, [x0, 0, 0], [0, no_drift_ydot(x0, N), 0], N)
    assert np.ptp(r[:, 1]) / np.ptp(r[:, 0]) == pytest.approx(2.0, rel=1e-6)
    assert np.ptp(r[:, 0]) == pytest.approx(2 * x0, rel=1e-6)
    assert abs(r[-1, 1] - r[0, 1]) < 1e-6  # back to the start after whole orbits: no drift
    # without it the along-track drift per orbit is -(6 n x0 + 3 ydot0) T
    r2, _ = ballistic_state([0.0, T], [x0, 0, 0], [0, 0, 0], N)
    assert r2[1, 1] - r2[0, 1] == pytest.approx(along_track_drift_rate(x0, 0.0, N) * T, rel=1e-9)
    assert along_track_drift_rate(x0, no_drift_ydot(x0, N), N) == pytest.approx(0.0, abs=1e-15)


def test_pco_is_a_circle_in_the_y_z_projection():
    rho = 100.0
    r0, v0 = pco_initial_state(rho, math.radians(40.0), N)
    r, _ = ballistic_state(np.linspace(0, 2 * T, 500), r0, v0, N)
    assert np.max(np.abs(np.hypot(r[:, 1], r[:, 2]) - rho)) < 1e-8
    assert np.max(np.abs(r[:, 0])) == pytest.approx(rho / 2, rel=1e-4)
    assert abs(v0[1] + 2 * N * r0[0]) < 1e-15  # it satisfies the no-drift condition
