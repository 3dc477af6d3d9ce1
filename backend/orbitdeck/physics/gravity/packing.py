"""The gravity field packed for the compiled kernels (``kernels.py``), with NumPy only, so that a process that
runs the kernels ahead-of-time compiled (``orbitdeck/aot.py``) never imports numba."""

from __future__ import annotations

from math import sqrt

import numpy as np

from orbitdeck.physics.gravity import coefficients as co
from orbitdeck.physics.gravity.field import GravityField

# The packed array ``grav`` has 8 columns and three blocks of ``size`` rows, one row per
# (n, m) in order-major flat order up to degree N+2, so that the acceleration (the hot path)
# reads exactly one 64-byte row per harmonic:
#   block 0: a_nm, b_nm (column recursion), C'S' of ∂x, ∂y, ∂z
#   block 1: C'S' of ∂xx, ∂xy, ∂xz, ∂yy
#   block 2: C'S' of ∂yz, ∂zz, C'S' of the potential, sectoral c_m, order offset / N+2
COL_A, COL_B, COL_ACC = 0, 1, 2
COL_U = 4          # in block 2
COL_C = 6          # in block 2, at the row of (m, m)
COL_OFFSET = 7     # in block 2: row m holds the flat index where order m starts; row size-1 holds N+2
_GRADIENT_SETS = np.array([8, 10, 12, 14, 16, 18])  # xx, xy, xz, yy (block 1), yz, zz (block 2)


def pack_field(field: GravityField) -> np.ndarray:
    """All coefficient sets of ``field`` in one C-contiguous array (layout above)."""
    N = field.max_degree
    R = field.radius_km
    ne = N + 2
    size = (ne + 1) * (ne + 2) // 2
    grav = np.zeros((3 * size, 8))
    b0, b1, b2 = grav[:size], grav[size : 2 * size], grav[2 * size :]
    for n in range(ne + 1):
        for m in range(n + 1):
            k = co.order_major_index(n, m, ne)
            if n >= m + 2:
                b0[k, COL_A] = sqrt((2 * n + 1) * (2 * n - 1) / ((n - m) * (n + m)))
                b0[k, COL_B] = sqrt((2 * n + 1) * (n + m - 1) * (n - m - 1) / ((n - m) * (n + m) * (2 * n - 3)))
            elif n == m + 1:
                b0[k, COL_A] = sqrt(2 * m + 3)
            if n == m and m >= 1:
                b2[k, COL_C] = sqrt(3.0) if m == 1 else sqrt((2 * m + 1) / (2 * m))
    for m in range(ne + 1):
        b2[m, COL_OFFSET] = co.order_major_index(m, m, ne)
    b2[size - 1, COL_OFFSET] = ne
    K = co.potential_coefficients(field.C, field.S)
    b2[:, COL_U], b2[:, COL_U + 1] = co.flatten(K, ne)
    Kx, Ky, Kz = co.d_dx(K, R), co.d_dy(K, R), co.d_dz(K, R)
    for j, Kd in enumerate((Kx, Ky, Kz)):
        b0[:, COL_ACC + 2 * j], b0[:, COL_ACC + 2 * j + 1] = co.flatten(Kd, ne)
    second = (co.d_dx(Kx, R), co.d_dy(Kx, R), co.d_dz(Kx, R), co.d_dy(Ky, R), co.d_dz(Ky, R), co.d_dz(Kz, R))
    for j, Kd in enumerate(second):
        block, col = (b1, 2 * j) if j < 4 else (b2, 2 * (j - 4))
        block[:, col], block[:, col + 1] = co.flatten(Kd, ne)
    return grav


class GravityKernel:
    """A field truncated to ``degree`` x ``order``, packed for the compiled kernels."""

    def __init__(self, field: GravityField, degree: int | None = None, order: int | None = None,
                 packed: np.ndarray | None = None):
        """``packed``: the result of ``pack_field`` for this truncation, when kept from an earlier process."""
        degree = field.max_degree if degree is None else degree
        order = degree if order is None else order
        self.field = field.truncated(degree, order)
        self.degree, self.order = degree, order
        self.mu, self.radius_km = field.mu_km3_s2, field.radius_km
        self.grav = pack_field(self.field) if packed is None else packed

    def pack(self):
        return self.grav, self.degree, self.order, self.mu, self.radius_km

    def potential(self, r) -> float:
        from orbitdeck.physics.gravity.kernels import gravity_potential

        return gravity_potential(np.ascontiguousarray(r, dtype=float), self.grav, self.degree, self.order,
                                 self.mu, self.radius_km)

    def acceleration(self, r) -> np.ndarray:
        from orbitdeck.physics.gravity.kernels import gravity_acceleration

        out = np.empty(3)
        gravity_acceleration(np.ascontiguousarray(r, dtype=float), self.grav, self.degree, self.order,
                             self.mu, self.radius_km, out)
        return out

    def gradient(self, r) -> tuple[np.ndarray, np.ndarray]:
        from orbitdeck.physics.gravity.kernels import gravity_acceleration_gradient

        a = np.empty(3)
        G = np.empty((3, 3))
        gravity_acceleration_gradient(np.ascontiguousarray(r, dtype=float), self.grav, self.degree, self.order,
                                      self.mu, self.radius_km, a, G)
        return a, G
