"""Compiled gravity kernels: potential, acceleration and gravity gradient of a normalized field.

Validated in tests/physics/test_gravity.py against: −μr/r³ for the central term, the analytic
J2 and C22 accelerations, central finite differences of the potential (acceleration) and of
the acceleration (gradient), at random points and over the poles.
"""

from __future__ import annotations

from math import sqrt

import numba as nb
import numpy as np
from numba import types

from orbitdeck.numba_cache import njit_deferred
from orbitdeck.physics.gravity.packing import (  # noqa: F401  (GravityKernel, pack_field: former home)
    _GRADIENT_SETS,
    COL_A,
    COL_ACC,
    COL_B,
    COL_C,
    COL_OFFSET,
    COL_U,
    GravityKernel,
    pack_field,
)

f8 = types.float64
v3 = types.float64[::1]
grav_t = types.float64[:, ::1]


@nb.njit(cache=True, nogil=True, inline="always", fastmath={"contract"})
def _recursion_scales(r, R):
    """x, y, z, V̄00 = R/r, and the factors R/r², zR/r², (R/r)² of the solid-harmonic recursions."""
    x, y, z = r[0], r[1], r[2]
    r2 = x * x + y * y + z * z
    rho = R / r2
    return x, y, z, R / sqrt(r2), rho, z * rho, R * rho


@nb.njit(cache=True, nogil=True, inline="always", fastmath={"contract"})
def _sectoral_step(grav, size, m, rho, x, y, vmm, wmm):
    c = grav[2 * size + int(grav[2 * size + m, COL_OFFSET]), COL_C] * rho
    return c * (x * vmm - y * wmm), c * (x * wmm + y * vmm)


@nb.njit(cache=True, nogil=True, inline="always", fastmath={"contract"})
def _next_degree(grav, k, n, m, zr, rr, v1, w1, v2, w2):
    """Column recursion V̄nm = a_nm (zR/r²) V̄n-1,m − b_nm (R/r)² V̄n-2,m (same for W̄)."""
    a = grav[k, COL_A] * zr
    if n == m + 1:
        return a * v1, a * w1
    b = grav[k, COL_B] * rr
    return a * v1 - b * v2, a * w1 - b * w2


@njit_deferred(types.void(v3, grav_t, types.int64, types.int64, f8, f8, types.int64[::1], types.float64[::1]),
               cache=True, nogil=True, fastmath={"contract"})
def _harmonic_sums(r, grav, ne, me, mu, R, sets, out):
    """out[j] = (μ/R) Σ_{n<=ne, m<=me} (C'_j V̄nm + S'_j W̄nm); set j's C' is at global column
    sets[j] = 8·block + column (S' in the next column)."""
    size = grav.shape[0] // 3
    x, y, z, vmm, rho, zr, rr = _recursion_scales(r, R)
    wmm = 0.0
    nsets = sets.shape[0]
    for j in range(nsets):
        out[j] = 0.0
    for m in range(me + 1):
        if m > 0:
            vmm, wmm = _sectoral_step(grav, size, m, rho, x, y, vmm, wmm)
        v1, w1, v2, w2 = vmm, wmm, 0.0, 0.0
        k0 = int(grav[2 * size + m, COL_OFFSET])
        for n in range(m, ne + 1):
            k = k0 + n - m
            if n == m:
                v, w = vmm, wmm
            else:
                v, w = _next_degree(grav, k, n, m, zr, rr, v1, w1, v2, w2)
                v2, w2, v1, w1 = v1, w1, v, w
            for j in range(nsets):
                row = (sets[j] // 8) * size + k
                col = sets[j] % 8
                out[j] += grav[row, col] * v + grav[row, col + 1] * w
    s = mu / R
    for j in range(nsets):
        out[j] *= s


@nb.njit(cache=True, nogil=True, inline="always", fastmath={"contract"})
def _column_step(grav, k, n, m, zr, rr, v1, w1, v2, w2):
    if n == m:
        return v1, w1
    return _next_degree(grav, k, n, m, zr, rr, v1, w1, v2, w2)


@njit_deferred(types.void(v3, grav_t, types.int64, types.int64, f8, f8, v3), cache=True, nogil=True,
               fastmath={"contract"})
def _acceleration_sums(r, grav, ne, me, mu, R, out3):
    """The three acceleration expansions (the propagator's hot path). Two orders m, m+1 are
    walked together so that their independent degree recursions overlap in the pipeline."""
    size = grav.shape[0] // 3
    x, y, z, va_mm, rho, zr, rr = _recursion_scales(r, R)
    wa_mm = 0.0
    ax = ay = az = 0.0
    m = 0
    while m <= me:
        two = m + 1 <= me
        vb_mm, wb_mm = _sectoral_step(grav, size, m + 1, rho, x, y, va_mm, wa_mm) if two else (0.0, 0.0)
        ka0 = int(grav[2 * size + m, COL_OFFSET])
        kb0 = int(grav[2 * size + m + 1, COL_OFFSET]) if two else 0
        g = grav[ka0]
        ax += g[COL_ACC] * va_mm + g[COL_ACC + 1] * wa_mm
        ay += g[COL_ACC + 2] * va_mm + g[COL_ACC + 3] * wa_mm
        az += g[COL_ACC + 4] * va_mm + g[COL_ACC + 5] * wa_mm
        av1, aw1, av2, aw2 = va_mm, wa_mm, 0.0, 0.0
        bv1, bw1, bv2, bw2 = vb_mm, wb_mm, 0.0, 0.0
        for n in range(m + 1, ne + 1):
            ka = ka0 + n - m
            va, wa = _next_degree(grav, ka, n, m, zr, rr, av1, aw1, av2, aw2)
            av2, aw2, av1, aw1 = av1, aw1, va, wa
            g = grav[ka]
            ax += g[COL_ACC] * va + g[COL_ACC + 1] * wa
            ay += g[COL_ACC + 2] * va + g[COL_ACC + 3] * wa
            az += g[COL_ACC + 4] * va + g[COL_ACC + 5] * wa
            if two:
                kb = kb0 + n - m - 1
                if n == m + 1:
                    vb, wb = vb_mm, wb_mm
                else:
                    vb, wb = _next_degree(grav, kb, n, m + 1, zr, rr, bv1, bw1, bv2, bw2)
                    bv2, bw2, bv1, bw1 = bv1, bw1, vb, wb
                g = grav[kb]
                ax += g[COL_ACC] * vb + g[COL_ACC + 1] * wb
                ay += g[COL_ACC + 2] * vb + g[COL_ACC + 3] * wb
                az += g[COL_ACC + 4] * vb + g[COL_ACC + 5] * wb
        if m + 2 <= me:
            va_mm, wa_mm = _sectoral_step(grav, size, m + 2, rho, x, y, vb_mm, wb_mm)
        m += 2
    s = mu / R
    out3[0] = ax * s
    out3[1] = ay * s
    out3[2] = az * s


@njit_deferred(f8(v3, grav_t, types.int64, types.int64, f8, f8), cache=True, nogil=True, fastmath={"contract"})
def gravity_potential(r, grav, nmax, mmax, mu, R):
    out = np.empty(1)
    _harmonic_sums(r, grav, nmax, mmax, mu, R, np.array([16 + COL_U]), out)
    return out[0]


@njit_deferred(types.void(v3, grav_t, types.int64, types.int64, f8, f8, v3), cache=True, nogil=True,
               fastmath={"contract"})
def gravity_acceleration(r, grav, nmax, mmax, mu, R, out3):
    """∇U (thesis eq 3.70) for a field truncated to nmax x mmax, km/s²."""
    _acceleration_sums(r, grav, nmax + 1, min(mmax + 1, nmax + 1), mu, R, out3)


@njit_deferred(types.void(v3, grav_t, types.int64, types.int64, f8, f8, v3, types.float64[:, ::1]),
               cache=True, nogil=True, fastmath={"contract"})
def gravity_acceleration_gradient(r, grav, nmax, mmax, mu, R, a3, G33):
    """∇U and the gravity gradient ∂²U/∂r² (symmetric 3x3), for the controllers' costates."""
    _acceleration_sums(r, grav, nmax + 1, min(mmax + 1, nmax + 1), mu, R, a3)
    g = np.empty(6)
    _harmonic_sums(r, grav, nmax + 2, min(mmax + 2, nmax + 2), mu, R, _GRADIENT_SETS.copy(), g)
    G33[0, 0] = g[0]
    G33[0, 1] = G33[1, 0] = g[1]
    G33[0, 2] = G33[2, 0] = g[2]
    G33[1, 1] = g[3]
    G33[1, 2] = G33[2, 1] = g[4]
    G33[2, 2] = g[5]
