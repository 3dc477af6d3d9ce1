"""Compiled state + costate right-hand sides of the necessary conditions (thesis §4.4).

    ẋ = f(x, u):  ṙ = v,  v̇ = a(t, r, v) + u                                   (4.9 = 3.27-3.32)
    λ̇ = −(∂f/∂x)ᵀ λ − (∂L/∂x)ᵀ:  λ̇_r = −A_rᵀ λ_v − ∂L/∂r,  λ̇_v = −λ_r − A_vᵀ λ_v − ∂L/∂v   (4.32)
    u = −λ_v / (2 w3 s²)                                                        (4.58-4.60)

with A_r = ∂a/∂r and A_v = ∂a/∂v. ``CP_POINT_MASS`` = 0 uses the FULL gravity gradient of the
truncated field plus the centrifugal and third-body tidal terms (``acceleration_partials``);
= 1 uses the thesis' point-mass partials 4.37-4.39 (central Moon, Earth, Sun, centrifugal) while
the state still feels the full field. A_v is the Coriolis matrix (4.37e, 4.38d).

State layout: y = [r(3), v(3), λ_r(3), λ_v(3), Δv(1)] (13), Δv = ∫|u| dt in km/s (with an Isp that follows
the power, ∫|u| c_ref/c dt: the mass variable, ``control.power``).
With the variational equations (``state_costate_stm_rhs``) 12×6 more entries follow: the
columns Φ_j = ∂y[0:12]/∂λ_j(t0), stored column after column. Their equations linearize the
system above; ∂/∂x of A_rᵀλ_v (a third derivative of the potential) is taken for the central
term only, and ∂²L/∂x² is analytic (``cost_hessian``). These Φ serve as the
Newton Jacobian only: a less exact Jacobian costs iterations, never accuracy (the residual is
always that of the full nonlinear integration).
"""

from __future__ import annotations

from math import sqrt

import numba as nb
import numpy as np

from orbitdeck.control.cost import (
    CP_MU,
    CP_POINT_MASS,
    CP_WM,
    control_jacobian_capped,
    optimal_control_capped,
    state_cost_and_gradient,
)
from orbitdeck.control.cost_hessian import state_cost_hessian
from orbitdeck.control.power import cap_now, mass_rate_factor
from orbitdeck.physics.dynamics import (
    PF_MU_EARTH,
    PF_MU_SUN,
    PI_EARTH,
    PI_SUN,
    third_body_gradient,
    third_body_positions,
    acceleration_partials,
    natural_acceleration,
)
from orbitdeck.propagation.integrator import RHS_SIG

N_BASE = 13
N_UNKNOWN = 6
N_STM = N_BASE + 12 * N_UNKNOWN
IDX_DV = 12


@nb.njit(cache=True)
def point_mass_partials(t, r, m, cp, Ar):
    """∂a/∂r of thesis eqs 4.37-4.39: central Moon, Earth and Sun point masses, centrifugal ω_m²."""
    pf, pi = m[0], m[1]
    mu = cp[CP_MU]
    x, y, z = r[0], r[1], r[2]
    r2 = x * x + y * y + z * z
    rn = sqrt(r2)
    r3 = r2 * rn
    r5 = r3 * r2
    rv = (x, y, z)
    for i in range(3):
        for j in range(3):
            Ar[i, j] = 3.0 * mu * rv[i] * rv[j] / r5 - (mu / r3 if i == j else 0.0)
    wm = cp[CP_WM]
    Ar[0, 0] += wm * wm
    Ar[1, 1] += wm * wm
    if pi[PI_EARTH] != 0 or pi[PI_SUN] != 0:
        ex, ey, ez, sx, sy, sz = third_body_positions(t, m)
        if pi[PI_EARTH] != 0:
            third_body_gradient(r, ex, ey, ez, pf[PF_MU_EARTH], Ar)
        if pi[PI_SUN] != 0:
            third_body_gradient(r, sx, sy, sz, pf[PF_MU_SUN], Ar)


@nb.njit(cache=True)
def _dynamics_and_partials(t, y, m, cp, a, Ar, Av):
    r = y[0:3]
    v = y[3:6]
    if cp[CP_POINT_MASS] > 0.5:
        natural_acceleration(t, r, v, m, a)
        point_mass_partials(t, r, m, cp, Ar)
        wm = cp[CP_WM]
        for i in range(3):
            for j in range(3):
                Av[i, j] = 0.0
        Av[0, 1] = 2.0 * wm
        Av[1, 0] = -2.0 * wm
    else:
        for i in range(3):
            for j in range(3):
                Ar[i, j] = 0.0
        acceleration_partials(t, r, v, m, a, Ar, Av)


@nb.njit(cache=True)
def _base_rhs(t, y, m, out, a, Ar, Av, u, g):
    """Fills out[0:13]; leaves a, A_r, A_v, u and g = ∂L/∂x for the variational part."""
    cp = m[5]
    _dynamics_and_partials(t, y, m, cp, a, Ar, Av)
    optimal_control_capped(y[9:12], cp, cap_now(t, y[0:6], y[IDX_DV], m, cp), u)
    state_cost_and_gradient(t, y[0:6], cp, g)
    for i in range(3):
        out[i] = y[3 + i]
        out[3 + i] = a[i] + u[i]
    for i in range(3):
        out[6 + i] = -(Ar[0, i] * y[9] + Ar[1, i] * y[10] + Ar[2, i] * y[11]) - g[i]
        out[9 + i] = -y[6 + i] - (Av[0, i] * y[9] + Av[1, i] * y[10] + Av[2, i] * y[11]) - g[3 + i]
    un = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
    out[IDX_DV] = un * mass_rate_factor(un, y[IDX_DV], cp)   # |u| (c_ref/c: the Isp of the operating point)


@nb.njit(cache=True, inline="always")
def _scratch(work):
    """a (3), A_r, A_v (3×3), u (3), g (6) as views of one allocation of 30 floats."""
    return (work[0:3], work[3:12].reshape((3, 3)), work[12:21].reshape((3, 3)), work[21:24], work[24:30])


@nb.njit(RHS_SIG, cache=True)
def state_costate_rhs(t, y, m, out):
    """The 13-D system: state, costates (eq 4.32) and the Δv quadrature."""
    a, Ar, Av, u, g = _scratch(np.empty(30))
    _base_rhs(t, y, m, out, a, Ar, Av, u, g)


@nb.njit(cache=True)
def _central_third_derivative(r, lam, mu, T):
    """T = ∂(∇∇(μ/r)·λ)/∂r, the central-field part of ∂(A_rᵀλ_v)/∂r (symmetric 3×3)."""
    x2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
    rn = sqrt(x2)
    r5 = x2 * x2 * rn
    r7 = r5 * x2
    rl = r[0] * lam[0] + r[1] * lam[1] + r[2] * lam[2]
    for i in range(3):
        for j in range(3):
            T[i, j] = mu * (3.0 * (r[i] * lam[j] + lam[i] * r[j] + (rl if i == j else 0.0)) / r5
                            - 15.0 * rl * r[i] * r[j] / r7)


@nb.njit(RHS_SIG, cache=True)
def state_costate_stm_rhs(t, y, m, out):
    """The 13-D system plus the 12×6 variational columns ∂y/∂λ(t0) (Newton Jacobian)."""
    cp = m[5]
    work = np.empty(87)
    a, Ar, Av, u, g = _scratch(work)
    _base_rhs(t, y, m, out, a, Ar, Av, u, g)
    H = work[30:66].reshape((6, 6))
    state_cost_hessian(t, y[0:6], cp, H)
    T = work[66:75].reshape((3, 3))
    _central_third_derivative(y[0:3], y[9:12], cp[CP_MU], T)
    D = work[75:84].reshape((3, 3))
    control_jacobian_capped(y[9:12], cp, cap_now(t, y[0:6], y[IDX_DV], m, cp), D)
    du = work[84:87]
    for j in range(N_UNKNOWN):
        b = N_BASE + 12 * j
        for i in range(3):
            du[i] = D[i, 0] * y[b + 9] + D[i, 1] * y[b + 10] + D[i, 2] * y[b + 11]
        for i in range(3):
            out[b + i] = y[b + 3 + i]
            acc = du[i]
            for q in range(3):
                acc += Ar[i, q] * y[b + q] + Av[i, q] * y[b + 3 + q]
            out[b + 3 + i] = acc
        for i in range(3):
            acc_r = 0.0
            acc_v = -y[b + 6 + i]
            for q in range(3):
                acc_r -= (T[i, q] + H[i, q]) * y[b + q] + H[i, 3 + q] * y[b + 3 + q] + Ar[q, i] * y[b + 9 + q]
                acc_v -= H[3 + i, q] * y[b + q] + H[3 + i, 3 + q] * y[b + 3 + q] + Av[q, i] * y[b + 9 + q]
            out[b + 6 + i] = acc_r
            out[b + 9 + i] = acc_v
