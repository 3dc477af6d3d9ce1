"""Gravity kernels against independent truths: point mass, analytic J2/C22, finite differences."""

import math
from pathlib import Path

import numpy as np
import pytest

from orbitdeck.physics.gravity.field import GravityField
from orbitdeck.physics.gravity.kernels import GravityKernel
from orbitdeck.physics.gravity.models import model_path
from orbitdeck.physics.gravity.readers import file_max_degree, load_field, normalization_factor, read_cof, read_gfc, read_sha

LP = str(model_path("LP165P"))


@pytest.fixture(scope="module")
def field():
    return load_field(LP)


def _fd4(f, r, h):
    """4th-order central difference of a scalar or vector function of r, one column per axis."""
    cols = []
    for e in np.eye(3):
        cols.append((-f(r + 2 * h * e) + 8 * f(r + h * e) - 8 * f(r - h * e) + f(r - 2 * h * e)) / (12 * h))
    return np.array(cols).T


def _points(n=12, seed=3, radius=(1750.0, 2500.0)):
    rng = np.random.default_rng(seed)
    d = rng.normal(size=(n, 3))
    d /= np.linalg.norm(d, axis=1)[:, None]
    pts = d * rng.uniform(*radius, size=(n, 1))
    poles = np.array([[0.0, 0.0, 1837.4], [0.0, 0.0, -1837.4], [1e-9, 0.0, 1800.0]])
    return np.vstack([pts, poles])


def test_header_values(field):
    assert field.radius_km == 1738.0
    assert field.mu_km3_s2 == pytest.approx(4902.801056, abs=1e-9)
    assert field.max_degree == 165 and file_max_degree(Path(LP)) == 165
    assert field.C[2, 0] == pytest.approx(-9.0890180750599999e-05)


def test_central_term_is_point_mass(field):
    k = GravityKernel(field, 0, 0)
    for r in _points():
        assert np.allclose(k.acceleration(r), -field.mu_km3_s2 * r / np.linalg.norm(r) ** 3, rtol=1e-14, atol=0)


def test_degree_two_matches_analytic_j2_c22(field):
    """Zonal J2 and sectoral C22/S22 accelerations from their closed forms (unnormalized)."""
    k = GravityKernel(field, 2, 2)
    mu, R = field.mu_km3_s2, field.radius_km
    C20 = field.C[2, 0] * normalization_factor(2, 0)
    C22 = field.C[2, 2] * normalization_factor(2, 2)
    S22 = field.S[2, 2] * normalization_factor(2, 2)
    C21 = field.C[2, 1] * normalization_factor(2, 1)
    S21 = field.S[2, 1] * normalization_factor(2, 1)

    def U(r):
        x, y, z = r
        rn = np.linalg.norm(r)
        # (R/r)^2 P20 C20 + 3 (R/r)^2 (x²−y²)/r² C22 ... in Cartesian closed form
        u2 = C20 * 0.5 * (3 * z * z - rn * rn)
        u21 = 3 * z * (C21 * x + S21 * y)
        u22 = 3 * (C22 * (x * x - y * y) + 2 * S22 * x * y)
        return mu / rn * (1 + R * R / rn**4 * (u2 + u21 + u22))

    for r in _points():
        grad = _fd4(U, r, 0.05)
        a = k.acceleration(r)
        assert np.abs(a - grad).max() < 1e-10 * np.linalg.norm(a)
        assert k.potential(r) == pytest.approx(U(r), rel=1e-14)


@pytest.mark.parametrize("degree", [10, 25, 60])
def test_acceleration_is_gradient_of_potential(field, degree):
    k = GravityKernel(field, degree, degree)
    for r in _points():
        fd = _fd4(k.potential, r, 0.2)  # the step balances truncation against round-off of U
        a = k.acceleration(r)
        assert np.abs(a - fd).max() < 5e-10 * np.linalg.norm(a)


@pytest.mark.parametrize("degree,order", [(25, 25), (50, 10), (165, 165)])
def test_gradient_matches_finite_differences(field, degree, order):
    k = GravityKernel(field, degree, order)
    for r in _points(6):
        fd = _fd4(k.acceleration, r, 0.05)
        a, G = k.gradient(r)
        assert np.allclose(a, k.acceleration(r), rtol=1e-15, atol=0)
        assert np.allclose(G, G.T, rtol=0, atol=1e-20)
        assert np.abs(G - fd).max() < 1e-7 * np.abs(G).max()


def test_degree_165_near_surface_is_finite_and_converges(field):
    """High degree at low altitude and over the pole: no overflow; higher terms contribute less."""
    r = np.array([0.0, 1e-6, 1750.0])
    a165 = GravityKernel(field, 165, 165).acceleration(r)
    a100 = GravityKernel(field, 100, 100).acceleration(r)
    assert np.all(np.isfinite(a165))
    assert np.linalg.norm(a165 - a100) < 1e-3 * np.linalg.norm(a165)


def _write_gfc(path, f: GravityField):
    lines = ["product_type gravity_field", f"earth_gravity_constant {f.mu_km3_s2 * 1e9:.16e}",
             f"radius {f.radius_km * 1e3:.16e}", f"max_degree {f.max_degree}", "norm fully_normalized",
             "key n m C S sigma_C sigma_S", "end_of_head"]
    for n in range(f.max_degree + 1):
        for m in range(n + 1):
            lines.append(f"gfc {n} {m} {f.C[n, m]:.16e} {f.S[n, m]:.16e} 0 0")
    path.write_text("\n".join(lines) + "\n")


def _write_cof(path, f: GravityField):
    lines = ["COMMENT  test field", f"POTFIELD{f.max_degree:3d}{f.max_degree:3d}  1 {f.mu_km3_s2:.10E} {f.radius_km:.10E} 1.0"]
    for n in range(2, f.max_degree + 1):
        for m in range(n + 1):
            lines.append(f"RECOEF  {n:3d}{m:3d}{f.C[n, m]:21.14E}{f.S[n, m]:21.14E}")
    lines.append("END")
    path.write_text("\n".join(lines) + "\n")


def test_gfc_and_cof_readers_round_trip(field, tmp_path):
    small = field.truncated(12, 12)
    _write_gfc(tmp_path / "f.gfc", small)
    _write_cof(tmp_path / "f.cof", small)
    for reader, name in ((read_gfc, "f.gfc"), (read_cof, "f.cof")):
        g = reader(tmp_path / name)
        assert g.max_degree == 12
        assert g.mu_km3_s2 == pytest.approx(small.mu_km3_s2, rel=1e-12)
        assert g.radius_km == pytest.approx(small.radius_km, rel=1e-12)
        assert np.allclose(g.C, small.C, rtol=1e-12, atol=1e-25)
        assert np.allclose(g.S, small.S, rtol=1e-12, atol=1e-25)


def test_unnormalized_sha_is_normalized_on_reading(field, tmp_path):
    f = field.truncated(6, 6)
    lines = [f"{f.radius_km}, {f.mu_km3_s2}, 0.0, 6, 6, 0, 0.0, 0.0"]
    for n in range(1, 7):
        for m in range(n + 1):
            N = normalization_factor(n, m)
            lines.append(f"{n}, {m}, {f.C[n, m] * N:.17e}, {f.S[n, m] * N:.17e}, 0, 0")
    (tmp_path / "u.sha").write_text("\n".join(lines) + "\n")
    g = read_sha(tmp_path / "u.sha")
    assert np.allclose(g.C, f.C, rtol=1e-13, atol=1e-25)
    assert math.isclose(normalization_factor(2, 0), math.sqrt(5.0))


def test_potential_matches_thesis_eq_3_69_with_unnormalized_legendre_functions(field):
    """Independent path: U of thesis eq 3.69 from SciPy's associated Legendre functions (Condon-
    Shortley phase removed) and de-normalized coefficients C = C̄ Nnm, in spherical coordinates."""
    from scipy.special import lpmv

    deg = 20
    k = GravityKernel(field, deg, deg)
    mu, R = field.mu_km3_s2, field.radius_km
    for r in _points(8):
        rn = np.linalg.norm(r)
        lat = np.arcsin(r[2] / rn)
        lon = np.arctan2(r[1], r[0])
        total = 1.0
        for n in range(2, deg + 1):
            for m in range(n + 1):
                P = (-1) ** m * lpmv(m, n, np.sin(lat))
                N = normalization_factor(n, m)
                total += (R / rn) ** n * P * (field.C[n, m] * N * np.cos(m * lon) + field.S[n, m] * N * np.sin(m * lon))
        assert k.potential(r) == pytest.approx(mu / rn * total, rel=1e-13)
