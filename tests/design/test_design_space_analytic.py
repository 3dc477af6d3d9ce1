"""The analytic design space against independent truths: closed forms and quadrature for the zonal
node rate, the per-run feasibility floor, and short uncontrolled runs at the natural Sun-synchronous
inclination."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import quad
from scipy.special import eval_legendre

from orbitdeck.control import design_space as ds
from orbitdeck.execution.trades import _propagate_child, body_for, fitted_node_rate_deg_per_day
from orbitdeck.jobs.presets import load_preset
from orbitdeck.jobs.runner import run_job
from orbitdeck.physics.zonal_node_rate import zonal_node_rate

SS = math.radians(0.9856) / 86400.0
A, E = 1837.4, 0.0013


def thesis_base(**gravity) -> dict:
    base = load_preset("thruster-next")
    for k in ("title", "source", "notes"):
        base.pop(k, None)
    base["gravity"] = {"model": "LP165P", "degree": 10, "order": 10, **gravity}
    return base


def test_zonal_node_rate_matches_closed_forms_and_quadrature():
    mu, R, a = 4902.8, 1738.0, 1837.4
    n = math.sqrt(mu / a**3)
    for i_deg in (30.0, 90.0, 120.0, 145.0):
        i = math.radians(i_deg)
        j2 = zonal_node_rate(a, i, mu, R, {2: 2e-4})
        assert j2 == pytest.approx(-1.5 * n * 2e-4 * (R / a) ** 2 * math.cos(i), rel=1e-12, abs=1e-20)
        j4 = zonal_node_rate(a, i, mu, R, {4: -1e-5})
        assert j4 == pytest.approx(15 / 16 * n * -1e-5 * (R / a) ** 4 * math.cos(i) * (4 - 7 * math.sin(i) ** 2),
                                   rel=1e-12, abs=1e-20)
        for deg in (6, 8, 10):
            # Lagrange: dΩ/dt = -n J (R/a)^n / sin i · d<P_n(sin i sin u)>/di, the mean by quadrature, d/di centred
            def mean_p(ii):
                return quad(lambda u: eval_legendre(deg, math.sin(ii) * math.sin(u)), 0, 2 * math.pi)[0] / (2 * math.pi)
            h = 1e-5
            d = (mean_p(i + h) - mean_p(i - h)) / (2 * h)
            expect = -n * 1e-5 * (R / a) ** deg * d / math.sin(i)
            assert zonal_node_rate(a, i, mu, R, {deg: 1e-5}) == pytest.approx(expect, rel=1e-6, abs=1e-22)


@pytest.mark.parametrize("i_deg", [85.0, 120.0])
def test_analytic_floor_equals_the_per_run_floor(i_deg):
    spec = thesis_base(degree=4, order=4)
    spec.update(duration_days=0.05, name=None)
    spec["initial"]["elements"]["i_deg"] = i_deg
    feas = run_job(spec)["feasibility"]
    body = body_for("LP165P", 4)
    mass = spec["propulsion"]["dry_mass_kg"] + spec["propulsion"]["propellant_kg"]
    curves = ds.inclination_curves(body, A, E, [i_deg], SS, mass, models=("j2+earth+sun",))["j2+earth+sun"]
    assert curves["thrust_floor_N"][0] == pytest.approx(feas["thrust_floor_N"], rel=1e-9)
    assert curves["dv_floor_per_day_ms"][0] * 0.05 == pytest.approx(feas["dv_floor_ms"], rel=1e-9)
    assert curves["node_rate_natural_deg_per_day"][0] == pytest.approx(feas["node_rate_natural_deg_per_day"], rel=1e-9)


# stated model error of a one-day run against the averaged rate (measured: J2 1.7e-4, zonals 2.2e-5 relative)
@pytest.mark.parametrize("degree, model, tol", [(2, "j2", 1e-3), (10, "zonal", 1e-3)])
def test_natural_sun_synchronous_inclination_drifts_at_the_sun_synchronous_rate(degree, model, tol):
    body = body_for("LP165P", degree)
    i_ss = ds.natural_sun_synchronous_inclination(body, A, E, model, SS)
    assert 140.0 < i_ss < 150.0          # far from polar
    base = thesis_base(degree=degree, order=0)          # zonal field only: what the model averages
    base["perturbations"].update(earth=False, sun=False)
    r = run_job(_propagate_child(base, i_ss, 1.0))
    rate = fitted_node_rate_deg_per_day(r["t_s"], r["elements"]["raan_deg"])
    assert rate == pytest.approx(0.9856, rel=tol)
    # and 5 deg away the same run drifts visibly off the rate (the check can fail)
    r2 = run_job(_propagate_child(base, i_ss - 5.0, 1.0))
    assert abs(fitted_node_rate_deg_per_day(r2["t_s"], r2["elements"]["raan_deg"]) - 0.9856) > 20 * tol


def test_earth_tide_lowers_the_natural_sun_synchronous_inclination():
    body = body_for("LP165P", 10)
    i = {m: ds.natural_sun_synchronous_inclination(body, A, E, m, SS) for m in ds.MODELS}
    assert i["j2"] == pytest.approx(145.19, abs=0.01)
    # the Earth's tide adds to J2's retrograde node rate: less inclination is needed (about 2-3.5 deg)
    assert 1.5 < i["j2"] - i["j2+earth+sun"] < 2.5
    assert 2.5 < i["zonal"] - i["zonal+earth"] < 4.5
    assert abs(i["zonal+earth"] - i["zonal+earth+sun"]) < 0.1      # the Sun's is 180× weaker


def test_altitude_inclination_map_polar_floor_and_sun_synchronous_line():
    body = body_for("LP165P", 10)
    alts = np.linspace(50.0, 400.0, 8)
    incl = [90.0, 120.0]
    grid = ds.altitude_inclination_map(body, alts, incl, 0.0, "j2", SS, 1000.0)
    for r, h in enumerate(alts):
        a = body.radius_km + h
        v = math.sqrt(body.mu / a) * 1000.0
        assert grid["thrust_floor_N"][r][0] == pytest.approx(0.5 * math.pi * 1000.0 * v * SS, rel=1e-9)
        i_ss = grid["sun_synchronous_inclination_deg"][r]
        if 1.5 * math.sqrt(body.mu / a**3) * body.j2 * (body.radius_km / a) ** 2 < SS:
            assert i_ss is None     # too high: even a retrograde equatorial orbit turns slower than the Sun
            continue
        at = ds.floors_at(body, a, 0.0, math.radians(i_ss), "j2", SS, 1000.0)
        assert at["thrust_floor_N"] < 1e-9 * grid["thrust_floor_N"][r][0]
