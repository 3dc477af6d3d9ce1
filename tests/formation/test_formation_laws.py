"""Thrust laws (§3-§5): closed forms satisfy the forced CW equations; laws reduce to each other."""

import math

import numpy as np
import pytest

from formation_helpers import N, S, T, cw_residual, designs
from orbitdeck.formation.laws.circular import (
    circle_state, design_general_circle, design_single_axis, general_circle_thrust, single_axis_thrust,
)
from orbitdeck.formation.laws.out_of_plane import design_modified_out_of_plane, lambda_squared
from orbitdeck.formation.laws.static import design_static, reachable_ellipse, static_thrust
from orbitdeck.formation.laws.sun_tracking import (
    design_sun_tracking, sun_direction_rotating, sun_tracking_inplane_thrust, tracking_error_deg,
)
from orbitdeck.formation.laws.transfers import design_nko_transfer
from orbitdeck.formation.verify import integrate
from orbitdeck.physics.constants import OBLIQUITY_J2000_RAD

DESIGNS = designs()


@pytest.mark.parametrize("name,traj", DESIGNS, ids=[d[0] for d in DESIGNS])
def test_closed_form_satisfies_forced_cw_equations(name, traj):
    # times away from segment boundaries (the thrust may jump there)
    edges = traj.boundaries()
    t = np.concatenate([np.linspace(a + 50, b - 50, 40) for a, b in zip(edges[:-1], edges[1:])])
    assert cw_residual(traj, t) < 1e-8


@pytest.mark.parametrize("name,traj", DESIGNS, ids=[d[0] for d in DESIGNS])
def test_thrust_coefficients_match_the_law_formula(name, traj):
    t = np.linspace(0, traj.duration, 301)
    a_law, a_coef = traj.thrust(t), traj.thrust_from_coefficients(t)
    scale = max(np.max(np.abs(a_law)), 1e-20)
    assert np.max(np.abs(a_law - a_coef)) <= 1e-9 * scale


@pytest.mark.parametrize("name,traj", DESIGNS, ids=[d[0] for d in DESIGNS])
def test_state_is_continuous_across_segments(name, traj):
    for left, right in zip(traj.segments[:-1], traj.segments[1:]):
        assert np.allclose(left.position(left.t_end), right.position(right.t_start), atol=1e-9)
        assert np.allclose(left.velocity(left.t_end), right.velocity(right.t_start), atol=1e-12)


def test_static_law_holds_position_to_round_off_for_a_year():
    year = 365.25 * 86400
    traj = design_static(N, [1000.0, -250.0, 400.0], year)
    t = np.linspace(0, year, 50)
    r, v, _ = integrate(traj, t, "cw")
    assert np.max(np.abs(r - [1000.0, -250.0, 400.0])) < 1e-9
    assert np.max(np.abs(v)) < 1e-15
    assert np.allclose(static_thrust(N, [1000.0, 5.0, 1000.0]), [-3e3 * N * N, 0.0, 1e3 * N * N], rtol=1e-15)


def test_reachable_surface_has_the_fixed_thrust_magnitude():
    x, z = reachable_ellipse(N, 1e-6, np.linspace(0, 2 * math.pi, 50))
    a = static_thrust(N, [x, 0 * x, z])
    assert np.allclose(np.hypot(a[0], a[2]), 1e-6, rtol=1e-12)


def test_general_circle_with_gamma_2_reduces_to_single_axis_law():
    t = np.linspace(0, T, 200)
    r, v = circle_state(t, N, [0, 0, 0], 100.0, [1, 0, 0], [0, 1, 0], 2.0)
    for ti, ri in zip(t, r):
        assert np.allclose(general_circle_thrust(ti, N, [0, 0, 0], 100.0, [1, 0, 0], [0, 1, 0], 2.0),
                           single_axis_thrust(N, ri), rtol=0, atol=1e-12 * N * N * 100)
    single = design_single_axis(N, r[0], v[0], T)
    assert np.max(np.abs(single.position(t) - r)) < 1e-9


def test_eq13_is_eq9_with_in_plane_axes():
    for t in np.linspace(0, 2 * T, 17):
        a9 = general_circle_thrust(t, N, [0, 0, 0], 100.0, [1, 0, 0], [0, 1, 0], 0.99727)
        assert np.allclose(sun_tracking_inplane_thrust(t, N, 100.0, 0.99727), a9[:2], rtol=1e-13, atol=1e-22)
        assert a9[2] == 0.0


def test_general_circle_geometry_radius_plane_and_period():
    c, al, be, g = np.array([10.0, -40.0, 25.0]), np.array([S, 0, S]), np.array([0, 1.0, 0]), 1.7
    traj = design_general_circle(N, c, 100.0, al, be, g, 2 * T)
    t = np.linspace(0, 2 * T, 400)
    d = traj.position(t) - c
    assert np.allclose(np.linalg.norm(d, axis=1), 100.0, rtol=1e-12)
    assert np.max(np.abs(d @ np.cross(al, be))) < 1e-9
    period = 2 * math.pi / (g * N)
    assert np.allclose(traj.position(period), traj.position(0.0), atol=1e-9)
    assert np.allclose(np.linalg.norm(traj.velocity(t), axis=1), 100.0 * g * N, rtol=1e-12)


def test_modified_out_of_plane_period_is_k_orbits_and_sign_flips_below_one():
    for k in (3.0, 0.5, 1.7):
        traj = design_modified_out_of_plane(N, [0, 0, 100.0], [0, 0, 0], k, 2 * k * T)
        assert traj.position(k * T)[2] == pytest.approx(100.0, abs=1e-9)
        assert traj.position(k * T / 4)[2] == pytest.approx(0.0, abs=1e-9)
        assert traj.position(k * T / 2)[2] == pytest.approx(-100.0, abs=1e-9)
    assert lambda_squared(N, 3.0) > 0 > lambda_squared(N, 0.5)
    assert lambda_squared(N, 1.0) == 0.0
    assert lambda_squared(N, 1e6) == pytest.approx(N * N, rel=1e-11)


def test_sun_tracking_day_year_and_start():
    traj = design_sun_tracking(N, 100.0, 43.3, 0.99727, 365.25, 365.25 * 86400)
    r0, v0 = traj.initial_state()
    assert np.allclose(r0, [100.0, 0.0, -43.3]) and v0[2] == 0.0  # local noon, minimum declination
    solar_day = T / 0.99727
    assert abs(solar_day - 86400.0) < 1.0
    assert np.allclose(traj.position(solar_day)[:2], [100.0, 0.0], atol=1e-8)
    assert traj.position(365.25 * T / 2)[2] == pytest.approx(43.3, rel=1e-9)  # max after half of k orbits
    # Sun model: at t = 0 the Sun is at local noon, declination -epsilon, so the chaser is on the Sun line
    s0 = sun_direction_rotating(0.0, N)[0]
    e = OBLIQUITY_J2000_RAD
    assert np.allclose(s0, [math.cos(e), 0.0, -math.sin(e)], atol=1e-15)
    t = np.linspace(0, 365.25 * 86400, 3000)
    err = tracking_error_deg(traj.position(t), sun_direction_rotating(t, N))
    assert err[0] < 0.05
    assert err.max() < 3.0  # equation of time (obliquity term, <= 2.5 deg) which the uniform circle cannot follow


def test_transfers_reach_minus_z0_in_the_papers_times():
    low, s_low = design_nko_transfer(N, 100.0, 100.0, 0.5, 0.5 * T, 1.25 * T)
    assert s_low.duration_orbits == pytest.approx(0.25, rel=1e-12)
    assert low.position(s_low.t_end_s)[2] == pytest.approx(-100.0, abs=1e-9)
    assert abs(low.velocity(s_low.t_end_s)[2]) < 1e-15
    assert s_low.peak_accel_ms2 / s_low.maintenance_accel_ms2 == pytest.approx(3.0, rel=1e-12)
    t = np.linspace(s_low.t_start_s, s_low.t_end_s, 501)
    assert np.max(np.abs(low.thrust(t)[:, 2])) == pytest.approx(s_low.peak_accel_ms2, rel=1e-12)
    bal, s_bal = design_nko_transfer(N, 100.0, 100.0, None, 0.5 * T, 1.5 * T)
    assert s_bal.duration_orbits == pytest.approx(0.5, rel=1e-12)
    assert bal.position(s_bal.t_end_s)[2] == pytest.approx(-100.0, abs=1e-9)
    t = np.linspace(s_bal.t_start_s + 1, s_bal.t_end_s - 1, 101)
    assert np.all(bal.thrust(t) == 0.0)
