"""Coefficients of the 8th-order Gauss-Jackson (summed Störmer-Cowell) method and of its dense
output, derived exactly (rational arithmetic) from the 9-point Lagrange interpolant of the
acceleration, so that no table is copied by hand.

With accelerations a_k at the nodes t_k = t_0 + k h, first and second sums ¹s, ²s obeying
(Berry & Healy, J. Astronaut. Sci. 52 (2004), eqs 73-74)

    ¹s_{k+1} = ¹s_k + (a_k + a_{k+1}) / 2,      ²s_{k+1} = ²s_k + ¹s_k + a_k / 2,

the velocity and position are v_k = h (¹s_k + B_k) and r_k = h² (²s_k + A_k), where the local
corrections follow from the operator identities (D = d/dt, y = hD, E = e^y the shift):

    B = (1/y − ½ coth(y/2)) a = Σ_j −(B_2j / (2j)!) h^(2j−1) a^(2j−1)        (Euler-Maclaurin)
    A = (1/y² − 1/(4 sinh²(y/2))) a = a/12 − h² a''/240 + 31 h⁴ a⁗/60480 − …

(B_2j the Bernoulli numbers). The derivatives are those of the degree-8 interpolant through
nine nodes, so the series stop at a^(8): the method is exact for polynomial accelerations of
degree 8 (local position error O(h^10)). Each coefficient row gives A or B at one node of the
stencil as weights of the nine accelerations: node 4 (centred, for the start), node 8 (the
corrector) and node 9 (extrapolated, the predictor).
"""

from __future__ import annotations

from fractions import Fraction
from functools import lru_cache
import math
from math import factorial

import numpy as np

ORDER = 8
NODES = ORDER + 1  # stencil size


@lru_cache(maxsize=None)
def _lagrange_basis(k: int) -> tuple[tuple[int, ...], int]:
    """L_k(x) through the nodes 0..8 as integer coefficients (ascending powers of x) and a denominator."""
    poly = [1]
    denominator = 1
    for j in range(NODES):
        if j == k:
            continue
        denominator *= k - j
        nxt = [0] * (len(poly) + 1)
        for p, c in enumerate(poly):
            nxt[p + 1] += c
            nxt[p] -= c * j
        poly = nxt
    return tuple(poly), denominator


def _derivative_at(k: int, order: int, x: int) -> Fraction:
    """d^order/dx^order of L_k at the integer (node) x."""
    poly, denominator = _lagrange_basis(k)
    total = sum(poly[p] * (factorial(p) // factorial(p - order)) * x ** (p - order) for p in range(order, len(poly)))
    return Fraction(total, denominator)


def _bernoulli(n_max: int) -> list[Fraction]:
    """Bernoulli numbers B_0..B_n_max (B_1 = −1/2)."""
    b = [Fraction(0)] * (n_max + 1)
    b[0] = Fraction(1)
    for m in range(1, n_max + 1):
        b[m] = -sum(Fraction(math.comb(m + 1, k)) * b[k] for k in range(m)) / (m + 1)
    return b


def velocity_series() -> list[tuple[int, Fraction]]:
    """(derivative order, coefficient) of B = Σ c a^(d) h^d (in node units)."""
    bern = _bernoulli(ORDER)
    return [(2 * j - 1, -bern[2 * j] / factorial(2 * j)) for j in range(1, ORDER // 2 + 1)]


def position_series() -> list[tuple[int, Fraction]]:
    """(derivative order, coefficient) of A = (1/y² − 1/φ(y²)) a, φ(x) = 2 (cosh √x − 1)."""
    n_terms = ORDER // 2 + 2
    q = [Fraction(2, factorial(2 * (k + 1))) for k in range(n_terms)]  # φ(x)/x = Σ q_k x^k, q_0 = 1
    inv = [Fraction(0)] * n_terms  # 1/(φ/x) = Σ d_k x^k
    inv[0] = Fraction(1)
    for k in range(1, n_terms):
        inv[k] = -sum(q[j] * inv[k - j] for j in range(1, k + 1))
    # 1/φ = d_0/x + d_1 + d_2 x + … ; A = −(d_1 + d_2 x + …) a with x = y²
    return [(2 * j, -inv[j + 1]) for j in range(ORDER // 2 + 1)]


def _row(series, node: int, plus_half_value: bool = False) -> np.ndarray:
    out = []
    for k in range(NODES):
        c = sum(coef * _derivative_at(k, d, node) for d, coef in series)
        if plus_half_value:
            c += Fraction(1, 2) * _derivative_at(k, 0, node)
        out.append(float(c))
    return np.array(out)


def _dense_rows(origin: int) -> tuple[np.ndarray, np.ndarray]:
    """I[k, p], J[k, p]: σ^p coefficients of ∫₀^σ L_k and ∫₀^σ∫₀^τ L_k, σ measured from node ``origin``."""
    I_rows = np.zeros((NODES, NODES + 2))
    J_rows = np.zeros((NODES, NODES + 2))
    for k in range(NODES):
        for p in range(NODES):
            c = _derivative_at(k, p, origin) / factorial(p)  # Taylor coefficient about the origin
            I_rows[k, p + 1] = float(c / (p + 1))
            J_rows[k, p + 2] = float(c / ((p + 1) * (p + 2)))
    return I_rows, J_rows


@lru_cache(maxsize=1)
def gauss_jackson_tables() -> dict[str, np.ndarray]:
    """All coefficient rows the compiled stepper needs (computed once per process, ≈ms)."""
    vel, pos = velocity_series(), position_series()
    I_rows, J_rows = _dense_rows(NODES - 2)
    return {
        "alpha_start": _row(pos, 4),
        "beta_start": _row(vel, 4),
        "alpha_corrector": _row(pos, 8),
        "beta_corrector": _row(vel, 8),
        "alpha_predictor": _row(pos, 9),
        # v_{n+1} = h (¹s_n + a_n/2 + [a_{n+1}/2 + B_{n+1}]) with the bracket extrapolated
        "beta_predictor": _row(vel, 9, plus_half_value=True),
        "dense_velocity": np.ascontiguousarray(I_rows),
        "dense_position": np.ascontiguousarray(J_rows),
    }
