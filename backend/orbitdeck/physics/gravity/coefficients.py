"""Differentiation of a spherical-harmonic expansion in coefficient space.

The potential is U = (μ/R) Σ Re[K̄nm Ȳnm] with the fully normalized solid harmonics
Ȳnm = V̄nm + i W̄nm, V̄nm + i W̄nm = (R/r)^(n+1) P̄nm(sin φ) e^(imλ) (thesis eq 3.69, with
K̄nm = C̄nm − i S̄nm). Cartesian derivatives of solid harmonics are again solid harmonics
one degree up (Cunningham 1970; Montenbruck & Gill eq 3.33):

    ∂z Ynm = −(n−m+1) Yn+1,m / R
    (∂x + i∂y) Ynm = −Yn+1,m+1 / R,   (∂x − i∂y) Ynm = (n−m+2)(n−m+1) Yn+1,m−1 / R   (m ≥ 1)
    ∂x Yn0 = −Vn+1,1 / R,   ∂y Yn0 = −Wn+1,1 / R

so the acceleration (3 expansions of degree N+1) and the gravity gradient (6 expansions of
degree N+2) are fixed coefficient sets computed once per field; the kernel only evaluates
solid harmonics and dot products. Everything stays in the normalized basis (ratios of
normalization factors are O(n)), so degree 165 neither overflows nor loses precision, and the
Cartesian form has no singularity at the poles (unlike the thesis' eqs 3.71-3.77).
"""

from __future__ import annotations

from math import exp, lgamma, log

import numpy as np


def _log_norm(n: int, m: int) -> float:
    k = 1.0 if m == 0 else 2.0
    return 0.5 * (log(k * (2 * n + 1)) + lgamma(n - m + 1) - lgamma(n + m + 1))


def _ratio(n: int, m: int, n2: int, m2: int) -> float:
    """N(n,m) / N(n2,m2): converts an unnormalized derivative rule to the normalized basis."""
    return exp(_log_norm(n, m) - _log_norm(n2, m2))


def d_dz(K: np.ndarray, R: float) -> np.ndarray:
    N = K.shape[0] - 1
    out = np.zeros((N + 2, N + 2), dtype=complex)
    for n in range(N + 1):
        for m in range(n + 1):
            if K[n, m] != 0:
                out[n + 1, m] += -(n - m + 1) * _ratio(n, m, n + 1, m) * K[n, m] / R
    out[:, 0] = out[:, 0].real
    return out


def _d_dxy(K: np.ndarray, R: float, y: bool) -> np.ndarray:
    N = K.shape[0] - 1
    out = np.zeros((N + 2, N + 2), dtype=complex)
    for n in range(N + 1):
        for m in range(n + 1):
            k = K[n, m]
            if k == 0:
                continue
            if m == 0:
                c = k.real * _ratio(n, 0, n + 1, 1) / R
                out[n + 1, 1] += (1j * c) if y else -c
                continue
            up = _ratio(n, m, n + 1, m + 1) * k / R
            down = (n - m + 2) * (n - m + 1) * _ratio(n, m, n + 1, m - 1) * k / R
            if y:
                out[n + 1, m + 1] += 0.5j * up
                out[n + 1, m - 1] += 0.5j * down
            else:
                out[n + 1, m + 1] += -0.5 * up
                out[n + 1, m - 1] += 0.5 * down
    out[:, 0] = out[:, 0].real
    return out


def d_dx(K, R):
    return _d_dxy(K, R, y=False)


def d_dy(K, R):
    return _d_dxy(K, R, y=True)


def potential_coefficients(C: np.ndarray, S: np.ndarray) -> np.ndarray:
    """K̄nm = C̄nm − i S̄nm (m = 0 entries real)."""
    K = C.astype(complex) - 1j * S
    K[:, 0] = K[:, 0].real
    return K


def order_major_index(n: int, m: int, nmax: int) -> int:
    """Flat index with all degrees of order m contiguous (the kernels walk n inside m)."""
    return m * (nmax + 1) - m * (m - 1) // 2 + (n - m)


def flatten(K: np.ndarray, nmax: int) -> tuple[np.ndarray, np.ndarray]:
    """(C', S') in order-major flat order up to degree ``nmax``: Re[K Y] = C'V + S'W."""
    size = (nmax + 1) * (nmax + 2) // 2
    c = np.zeros(size)
    s = np.zeros(size)
    for n in range(min(nmax, K.shape[0] - 1) + 1):
        for m in range(n + 1):
            c[order_major_index(n, m, nmax)] = K[n, m].real
            s[order_major_index(n, m, nmax)] = -K[n, m].imag
    return c, s
