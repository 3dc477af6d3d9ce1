"""Elements ↔ Cartesian: round trips (hypothesis), edge cases, and the thesis' own formulas."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from orbitdeck.physics.elements import cartesian_to_elements, elements_to_cartesian, periapsis_altitude_km

MU = 4902.801056


def _thesis_elements(r, v, mu):
    """Thesis Appendix A, eqs A.11-A.21 with its quadrant checks (arccos based)."""
    rn, vn = np.linalg.norm(r), np.linalg.norm(v)
    a = mu * rn / (2 * mu - rn * vn**2)
    h = np.cross(r, v)
    E = vn**2 / 2 - mu / rn
    e = np.sqrt(1 + 2 * E * (h @ h) / mu**2)
    n = np.cross([0, 0, 1.0], h / np.linalg.norm(h))
    raan = np.arccos(n[0] / np.linalg.norm(n))
    if n[1] < 0:
        raan = 2 * np.pi - raan
    i = np.arccos(h[2] / np.linalg.norm(h))
    ev = ((vn**2 - mu / rn) * r - (r @ v) * v) / mu
    w = np.arccos(np.clip(n @ ev / (np.linalg.norm(n) * np.linalg.norm(ev)), -1, 1))
    if ev[2] < 0:  # the thesis writes e_y; the z-component is the correct test for ω > 180°
        w = 2 * np.pi - w
    nu = np.arccos(np.clip(ev @ r / (np.linalg.norm(ev) * rn), -1, 1))
    if r @ v < 0:
        nu = 2 * np.pi - nu
    return a, e, i, raan, w, nu


angles = st.floats(0.0, 2 * np.pi - 1e-6)


@settings(max_examples=300, deadline=None)
@given(a=st.floats(1750.0, 20000.0), e=st.floats(0.0, 0.9), i=st.floats(0.0, np.pi), raan=angles, argp=angles, nu=angles)
def test_round_trip(a, e, i, raan, argp, nu):
    if a * (1 - e) < 1738.0:
        a = 1738.0 / (1 - e) + 1.0
    r, v = elements_to_cartesian(a, e, i, raan, argp, nu, MU)
    el = cartesian_to_elements(r, v, MU)
    r2, v2 = elements_to_cartesian(*el, MU)
    assert np.all(np.isfinite(el))
    assert np.allclose(r2, r, atol=1e-8 * a)
    assert np.allclose(v2, v, atol=1e-8 * np.linalg.norm(v))
    assert el[0] == pytest.approx(a, rel=1e-9)
    assert el[1] == pytest.approx(e, abs=1e-9)
    assert el[2] == pytest.approx(i, abs=1e-8)


def test_matches_thesis_formulas_for_generic_orbits():
    rng = np.random.default_rng(7)
    for _ in range(200):
        el = (rng.uniform(1800, 5000), rng.uniform(0.01, 0.5), rng.uniform(0.1, 3.0),
              rng.uniform(0, 6.28), rng.uniform(0, 6.28), rng.uniform(0, 6.28))
        r, v = elements_to_cartesian(*el, MU)
        ours = np.array(cartesian_to_elements(r, v, MU))
        thesis = np.array(_thesis_elements(r, v, MU))
        d = np.abs(ours - thesis)
        d[3:] = np.minimum(d[3:], 2 * np.pi - d[3:])
        assert np.all(d < 1e-7)


@pytest.mark.parametrize("i", [0.0, np.pi])
@pytest.mark.parametrize("e", [0.0, 0.3])
def test_degenerate_orbits_have_no_nan(i, e):
    r, v = elements_to_cartesian(1837.4, e, i, 0.7, 1.1, 2.0, MU)
    el = cartesian_to_elements(r, v, MU)
    assert np.all(np.isfinite(el))
    assert el[3] == 0.0  # equatorial: node on the x axis by convention
    r2, v2 = elements_to_cartesian(*el, MU)
    assert np.allclose(r2, r, atol=1e-8) and np.allclose(v2, v, atol=1e-11)


def test_circular_polar_table_3_1_like():
    r, v = elements_to_cartesian(1837.4, 0.0, np.pi / 2, np.radians(45), 0.0, np.radians(30), MU)
    a, e, i, raan, argp, nu = cartesian_to_elements(r, v, MU)
    assert argp == 0.0 and nu == pytest.approx(np.radians(30))
    assert np.degrees(i) == pytest.approx(90.0) and np.degrees(raan) == pytest.approx(45.0)
    assert periapsis_altitude_km(1837.4, 0.0013, 1737.4) == pytest.approx(1837.4 * 0.9987 - 1737.4)
