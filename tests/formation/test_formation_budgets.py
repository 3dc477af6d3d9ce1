"""Budgets: exact per-axis impulse vs quadrature, rocket equation, and the paper's numbers (§3, §4.3, §5)."""

import math

import pytest
from scipy.integrate import quad

from formation_helpers import N, T, designs
from orbitdeck.formation.budgets import (
    axis_impulse, dv_gimballed, dv_per_axis, propellant_mass, propellant_mass_small_dv, static_dv_x, static_dv_z,
)
from orbitdeck.formation.laws.static import design_static
from orbitdeck.formation.laws.sun_tracking import design_sun_tracking
from orbitdeck.formation.laws.transfers import design_nko_transfer

JULIAN_YEAR = 365.25 * 86400.0


@pytest.mark.parametrize("C,A,B,w,L", [
    (0.3, 1.0, -0.5, 2.0, 7.3), (2.0, 1.0, 1.0, 1.0, 10.0), (0.0, 0.0, 1.0, 3.0, 2.1),
    (-0.2, 0.4, 0.1, -1.5, 9.0), (0.5, -0.7, 0.0, 0.0, 3.0), (0.0, 1.0, 0.0, 0.01, 700.0),
])
def test_exact_piecewise_impulse_matches_quadrature(C, A, B, w, L):
    f = lambda t: abs(C + A * math.cos(w * t) + B * math.sin(w * t))
    ref, _ = quad(f, 0.0, L, limit=2000, epsabs=1e-13, epsrel=1e-13)
    assert axis_impulse(C, A, B, w, L) == pytest.approx(ref, rel=1e-9, abs=1e-12)


def test_many_periods_use_whole_period_sums_without_loss():
    L = 1000.25 * 2 * math.pi
    ref = 1000 * 4.0 + quad(lambda t: abs(math.cos(t)), 0, 0.25 * 2 * math.pi)[0]  # ∫|cos| = 4 per period
    assert axis_impulse(0.0, 1.0, 0.0, 1.0, L) == pytest.approx(ref, rel=1e-12)


def test_static_budget_is_eq5_and_eq6():
    traj = design_static(N, [1000.0, 300.0, -700.0], JULIAN_YEAR)
    dv = dv_per_axis(traj)
    assert dv[0] == pytest.approx(static_dv_x(N, 1000.0, JULIAN_YEAR), rel=1e-14)
    assert dv[1] == 0.0
    assert dv[2] == pytest.approx(static_dv_z(N, -700.0, JULIAN_YEAR), rel=1e-14)


@pytest.mark.parametrize("name,traj", designs(), ids=[d[0] for d in designs()])
def test_gimballed_dv_lies_between_largest_axis_and_axis_sum(name, traj):
    axes = dv_per_axis(traj)
    g = dv_gimballed(traj)
    assert axes.max() * (1 - 1e-5) <= g <= axes.sum() * (1 + 1e-5) + 1e-15


def test_rocket_equation_and_its_small_dv_limit():
    ve = 3000 * 9.80665
    for dv in (1e-3, 1.0, 503.4, 5000.0):
        exact, lin = propellant_mass(dv, 25.0, 3000.0), propellant_mass_small_dv(dv, 25.0, 3000.0)
        assert exact < lin
        # m0 (x - (1 - e^-x)) = m0 (x^2/2 - x^3/6 + ...)
        x = dv / ve
        assert lin - exact == pytest.approx(25.0 * (x * x / 2 - x**3 / 6), rel=1e-2)
    assert propellant_mass(ve * math.log(2), 10.0, 3000.0) == pytest.approx(5.0, rel=1e-14)  # half the mass


# The paper states its numbers to the digits below; tolerances are half a unit of the last digit,
# except where noted.

def test_paper_static_x_and_z_one_year():
    x = dv_per_axis(design_static(N, [1000.0, 0, 0], JULIAN_YEAR)).sum()
    z = dv_per_axis(design_static(N, [0, 0, 1000.0], JULIAN_YEAR)).sum()
    assert x == pytest.approx(503, abs=0.5)  # "approximately 503 m/s"
    assert propellant_mass(x, 25.0, 3000.0) == pytest.approx(0.424, abs=0.0005)
    assert z == pytest.approx(168, abs=0.5)  # "approximately 168 m/s"
    assert propellant_mass(z, 25.0, 3000.0) == pytest.approx(0.142, abs=0.0005)
    assert 3 * N * N * 1000.0 == pytest.approx(1.6e-5, abs=0.05e-5)  # "1.6 x 10^-5 m/s^2"


def test_paper_sun_tracking_one_year():
    # Paper: 36.66 m/s "for one year". With the Julian year (the k = 365.25 the paper names) we get
    # 36.68 m/s; a 365-day year gives 36.66. Tolerance 0.03 m/s = the spread of the year length.
    dv_julian = dv_per_axis(design_sun_tracking(N, 100.0, 43.3, 0.99727, 365.25, JULIAN_YEAR)).sum()
    dv_365 = dv_per_axis(design_sun_tracking(N, 100.0, 43.3, 0.99727, 365.25, 365 * 86400.0)).sum()
    assert dv_julian == pytest.approx(36.66, abs=0.03)
    assert dv_365 < 36.665 < dv_julian


def test_paper_low_thrust_transfer():
    _, s = design_nko_transfer(N, 100.0, 0.0, 0.5, 0.0, 0.25 * T)
    assert s.duration_orbits == pytest.approx(0.25, rel=1e-12)
    assert s.peak_accel_ms2 == pytest.approx(1.6e-6, abs=0.05e-6)  # "approximately 1.6 x 10^-6"
    assert s.peak_accel_ms2 == pytest.approx(3 * s.maintenance_accel_ms2, rel=1e-12)  # "three times"
    traj_b, s_b = design_nko_transfer(N, 100.0, 0.0, None, 0.0, 0.5 * T)
    assert s_b.duration_orbits == pytest.approx(0.5, rel=1e-12)
    assert dv_per_axis(traj_b).sum() == 0.0  # ballistic transfer: zero impulse
