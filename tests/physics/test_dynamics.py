"""Rotating-frame equations of motion: exact partials and the Jacobi integral."""

import numpy as np
import pytest

from orbitdeck.physics.dynamics import acceleration_partials, build_force_model, jacobi_integral, natural_acceleration
from orbitdeck.physics.elements import elements_to_cartesian
from orbitdeck.physics.gravity.models import model_path
from orbitdeck.propagation.propagate import propagate

LP = str(model_path("LP165P"))
JD = 2454160.50075446


@pytest.mark.parametrize("rotation,ephemeris", [("mean", "analytic"), ("mean", "de421"), ("true", "de421")])
def test_partials_match_finite_differences(rotation, ephemeris):
    fm = build_force_model(LP, 20, 20, JD, 86400.0, True, True, ephemeris, rotation)
    r, v = np.array([1200.0, -900.0, 1100.0]), np.array([0.4, 1.1, -0.6])
    a, Ar, Av = np.empty(3), np.empty((3, 3)), np.empty((3, 3))
    acceleration_partials(3000.0, r, v, fm.model, a, Ar, Av)
    a2 = np.empty(3)
    natural_acceleration(3000.0, r, v, fm.model, a2)
    assert np.allclose(a, a2, rtol=1e-15, atol=0)
    h = 1e-3
    for j in range(3):
        e = np.zeros(3)
        e[j] = h
        ap, am = np.empty(3), np.empty(3)
        natural_acceleration(3000.0, r + e, v, fm.model, ap)
        natural_acceleration(3000.0, r - e, v, fm.model, am)
        assert np.allclose(Ar[:, j], (ap - am) / (2 * h), rtol=0, atol=1e-8 * np.abs(Ar).max())
        natural_acceleration(3000.0, r, v + e, fm.model, ap)
        natural_acceleration(3000.0, r, v - e, fm.model, am)
        assert np.allclose(Av[:, j], (ap - am) / (2 * h), rtol=0, atol=1e-14)


def test_third_body_acceleration_is_tidal_scale():
    """Earth's tidal acceleration at 100 km altitude: ~ 2 μ_E r / d³ ≈ 3e-11 km/s²·(r/1837)."""
    on = build_force_model(LP, 2, 0, JD, 86400.0, True, False, "de421", "mean")
    off = build_force_model(LP, 2, 0, JD, 86400.0, False, False, "de421", "mean")
    r, v = np.array([1837.4, 0.0, 0.0]), np.zeros(3)
    a1, a0 = np.empty(3), np.empty(3)
    natural_acceleration(0.0, r, v, on.model, a1)
    natural_acceleration(0.0, r, v, off.model, a0)
    d = np.linalg.norm(on.earth_position(0.0))
    tidal = np.linalg.norm(a1 - a0)
    assert 0.5 * 398600.4 * 1837.4 / d**3 < tidal < 2.5 * 398600.4 * 1837.4 / d**3


def test_jacobi_integral_conserved_over_20_days():
    """Uniform rotation, Moon only: C = v²/2 − ω²(x²+y²)/2 − U is constant (thesis Table 3.1 orbit)."""
    fm = build_force_model(LP, 25, 25, JD, 20 * 86400.0, False, False, "de421", "mean")
    r, v = elements_to_cartesian(1837.4, 0.0013, np.pi / 2, np.radians(45), np.radians(45), 0.0, fm.mu)
    r, v = fm.inertial_to_rotating(0.0, r, v)
    y0 = np.concatenate([r[0], v[0]])
    t_out = np.linspace(0, 20 * 86400.0, 201)
    traj = propagate(fm, 0.0, y0, t_out[-1], t_out, rtol=1e-12, atol_km=1e-10)
    C = jacobi_integral(traj.y, fm.model)
    assert traj.status == "succeeded"
    assert np.abs(C - C[0]).max() < 1e-10 * abs(C[0])
    # and it is not conserved when the Earth is switched on (the test can fail)
    fm_e = build_force_model(LP, 25, 25, JD, 2 * 86400.0, True, False, "de421", "mean")
    traj_e = propagate(fm_e, 0.0, y0, 2 * 86400.0, t_out[:11], rtol=1e-12, atol_km=1e-10)
    C_e = jacobi_integral(traj_e.y, fm_e.model)
    assert np.abs(C_e - C_e[0]).max() > 100 * np.abs(C[:11] - C[0]).max()
