"""Shadows, eclipses and β: the geometry against closed forms, a Monte-Carlo disc overlap, and the total
lunar eclipse of 3 March 2007 seen from lunar orbit (DE421)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from orbitdeck.jobs.presets import load_preset
from orbitdeck.jobs.runner import run_job
from orbitdeck.physics.shadow import MOON_RADIUS_SHADOW_KM as RM, disc_overlap_fraction, lighting

MU = 4902.801056
AU = 149597870.7


@pytest.mark.parametrize("a,b,c", [(0.27, 0.5, 0.6), (0.27, 0.5, 0.3), (0.27, 0.1, 0.2), (0.3, 0.3, 0.1)])
def test_disc_overlap_against_monte_carlo(a, b, c):
    rng = np.random.default_rng(1)
    p = rng.uniform(-a, a, size=(400_000, 2))
    p = p[np.hypot(p[:, 0], p[:, 1]) < a]
    hidden = np.mean(np.hypot(p[:, 0] - c, p[:, 1]) < b)
    assert disc_overlap_fraction(a, b, c) == pytest.approx(hidden, abs=3e-3)


def _circular_polar(alt_km, beta_deg, step_s=600.0, orbits=3):
    """A Kepler circular orbit in the x-z plane; the Sun at 1 AU, β above that plane; the Earth far off-axis."""
    r = RM + alt_km
    n = math.sqrt(MU / r**3)
    T = 2 * math.pi / n
    t = np.arange(0.0, orbits * T, step_s)
    u = n * t
    pos = r * np.stack([np.cos(u), 0 * u, np.sin(u)], 1)
    vel = r * n * np.stack([-np.sin(u), 0 * u, np.cos(u)], 1)
    b = math.radians(beta_deg)
    sun = AU * np.array([math.cos(b), math.sin(b), 0.0])    # orbit normal is −y: β = asin(ĥ·ŝ) = −b, |β| = b
    def sun_at(tt):
        return np.tile(sun, (len(tt), 1))
    def earth_at(tt):
        return np.tile([0.0, 0.0, 4e5], (len(tt), 1))        # over the pole: never between Sun and spacecraft
    return t, pos, vel, sun_at, earth_at, r, T


@pytest.mark.parametrize("step_s,tol_s", [(600.0, 2.0), (60.0, 0.05)])
def test_cylindrical_eclipse_fraction_of_a_polar_orbit_at_beta_zero(step_s, tol_s):
    """Between samples the position is a cubic Hermite interpolant: crossing times good to a few s at a 600 s
    output step (error ∝ h⁴), to 0.05 s at 60 s."""
    t, pos, vel, sun_at, earth_at, r, T = _circular_polar(100.0, 0.0, step_s=step_s)
    light = lighting(t, pos, vel, earth_at, sun_at, conical=False)
    expected = math.asin(RM / r) / math.pi
    assert expected == pytest.approx(0.394, abs=1e-3)           # issue 16: ≈0.394 at 100 km
    full = [e for e in light["eclipses"] if e["exit_s"] is not None and e["entry_s"] > 0]
    assert full and all(e["duration_s"] == pytest.approx(expected * T, abs=tol_s) for e in full)
    assert light["shadow_time_fraction"] == pytest.approx(expected, abs=5e-3)


def test_no_eclipse_above_the_critical_beta():
    for beta, dark in ((math.degrees(math.asin(RM / (RM + 100.0))) + 1.0, False), (60.0, True)):
        t, pos, vel, sun_at, earth_at, r, T = _circular_polar(100.0, beta)
        assert bool(lighting(t, pos, vel, earth_at, sun_at, conical=False)["eclipses"]) is dark


def test_conical_umbra_is_shorter_and_the_penumbra_is_the_suns_width():
    t, pos, vel, sun_at, earth_at, r, T = _circular_polar(100.0, 0.0, step_s=20.0, orbits=1.2)
    cyl = lighting(t, pos, vel, earth_at, sun_at, conical=False)
    con = lighting(t, pos, vel, earth_at, sun_at, conical=True)
    f = con["fraction_at_samples"]
    umbra = np.mean(f >= 1.0 - 1e-12) * (t[-1] - t[0])
    shadow = np.mean(f >= 0.5) * (t[-1] - t[0])
    cyl_dark = np.mean(cyl["fraction_at_samples"] >= 0.5) * (t[-1] - t[0])
    assert umbra < cyl_dark and abs(shadow - cyl_dark) < 60.0
    # the penumbra lasts while the limb sweeps the Sun's disc: 2 a_sun over the limb's angular rate ≈ n / cos(θ_limb)
    a_sun = math.asin(695700.0 / AU)
    pen = np.mean((f > 1e-12) & (f < 1 - 1e-12)) * (t[-1] - t[0]) / 2       # two penumbrae in the one eclipse
    n = 2 * math.pi / T
    limb_rate = n * r / math.sqrt(r**2 - RM**2) * math.sqrt(1 - (RM / r) ** 2)   # d(elevation of the Sun)/dt ≈ n
    assert pen == pytest.approx(2 * a_sun / limb_rate, rel=0.5)


def test_beta_of_a_polar_run_against_the_sun_vector_and_the_orbit_normal():
    spec = load_preset("thesis-table-3.1-20d-25x25")
    spec["duration_days"] = 0.2
    res = run_job(spec)
    r = np.asarray(res["r_rotating_km"])
    v = np.asarray(res["v_rotating_kms"]) + np.cross([0.0, 0.0, 2.661699e-6], r)
    h = np.cross(r, v)
    h /= np.linalg.norm(h, axis=1, keepdims=True)
    s = np.asarray(res["sun_dir_rotating"])
    beta = np.degrees(np.arcsin(np.einsum("ij,ij->i", h, s)))
    np.testing.assert_allclose(res["lighting"]["beta_deg"], beta, atol=2e-3)   # Sun seen from the Moon vs the craft
    ecl = res["lighting"]["eclipses"]
    assert ecl and all(e["body"] == "moon" for e in ecl)


@pytest.mark.parametrize("epoch", ["2007-03-03T23:05:00Z", "2022-11-08T10:45:00Z"])
def test_total_lunar_eclipse_darkens_a_lunar_orbiter(epoch):
    """Totality 2007-03-03 22:44-23:58 UTC and 2022-11-08 10:16-11:41 UTC: the Moon and an orbiter 100 km above it
    are in the Earth's umbra for the 30 minutes from ``epoch``."""
    spec = load_preset("thesis-table-3.1-20d-25x25")
    spec.update(epoch=epoch, duration_days=30 / 1440, output_step_s=60)
    spec["perturbations"]["ephemeris"] = "de421"
    res = run_job(spec)
    f = np.asarray(res["lighting"]["shadow_fraction"])
    assert np.all(f == 1.0)
    ecl = res["lighting"]["eclipses"]
    assert ecl[0]["body"] == "earth" and ecl[0]["entry_s"] == 0.0 and ecl[0]["exit_s"] is None
