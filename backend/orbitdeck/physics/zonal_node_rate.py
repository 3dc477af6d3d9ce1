"""Secular node rate of the even zonal harmonics J2, J4, …, Jn (first order, near-circular orbit).

The zonal disturbing function R_n = −(μ/a) J_n (R/a)^n P_n(sin φ), sin φ = sin i sin u, averaged
over the argument of latitude u of a circular orbit (⟨sin^k u⟩ = (k−1)!!/k!! for even k, 0 for odd),
gives through Lagrange's equation dΩ/dt = (1/(n a² sin i)) ∂R̄/∂i (Vallado eq 9-13):

    Ω̇_n = −n J_n (R/a)^n cos i · Q_n(sin i),   Q_n(s) = (1/s) d⟨P_n(s sin u)⟩/ds.

For n = 2 this is −(3/2) n J2 (R/a)² cos i (Vallado eq 9-41 at e = 0); for n = 4,
(15/16) n J4 (R/a)⁴ cos i (4 − 7 sin² i). Odd zonals give no first-order secular node rate at
e = 0. Neglected: terms of order e², J2², the tesseral harmonics (the Moon turns once in 27 days,
so over a short run they act almost like fixed masses: see the design-space numerics).
"""

from __future__ import annotations

import math
from functools import lru_cache

import numpy as np
from numpy.polynomial import legendre, polynomial


def _mean_sin_power(k: int) -> float:
    """⟨sin^k u⟩ over a full turn of u."""
    if k % 2:
        return 0.0
    out = 1.0
    for j in range(1, k, 2):
        out *= j / (j + 1)
    return out


@lru_cache(maxsize=64)
def q_polynomial(n: int) -> np.ndarray:
    """Power-series coefficients (in s) of Q_n(s) = (1/s) d⟨P_n(s sin u)⟩/ds."""
    p = legendre.leg2poly([0.0] * n + [1.0])          # P_n(x) = Σ p_k x^k
    mean = np.array([p[k] * _mean_sin_power(k) for k in range(n + 1)])   # ⟨P_n(s sin u)⟩ = Σ mean_k s^k
    d = polynomial.polyder(mean)                       # even n: odd powers only
    return d[1::2].copy() if len(d) > 1 else np.zeros(1)   # d/s as a series in s² → coefficients of s^0, s^2, …


def zonal_node_rate(a_km: float, i_rad, mu: float, radius_km: float, zonals: dict[int, float]):
    """Σ over even n of Ω̇_n [rad/s]; ``zonals`` = {n: J_n} (unnormalized, J_n = −√(2n+1) C̄n0).
    ``i_rad`` may be an array."""
    n_mean = math.sqrt(mu / a_km**3)
    s2 = np.sin(i_rad) ** 2
    total = np.zeros_like(np.asarray(i_rad, dtype=float))
    for n, jn in zonals.items():
        if n < 2 or n % 2:
            continue
        q = q_polynomial(n)
        total = total - n_mean * jn * (radius_km / a_km) ** n * np.cos(i_rad) * polynomial.polyval(s2, q)
    return total


def zonals_from_field(C: np.ndarray, degree: int) -> dict[int, float]:
    """{n: J_n} for 2 ≤ n ≤ degree from a fully normalized C̄ matrix."""
    top = min(degree, C.shape[0] - 1)
    return {n: -math.sqrt(2 * n + 1) * float(C[n, 0]) for n in range(2, top + 1)}
