"""Receding-horizon LQR about the uncontrolled orbit: a Controller-A solver that needs no costate guess.

Beyond the thesis (its §7: "a method ... not requiring accurate first guesses for the initial
costates"). Over a horizon [t_k, t_f] the problem of Controller A (cost L of eq 4.30, λ(t_f) = 0,
eq 4.54) is expanded to second order about the UNCONTROLLED trajectory x_n(t) from the current
state (the trajectory λ(t0) = 0 shooting starts from):

    δẋ = A(t) δx + B u,   A = [[0, I], [A_r, A_v]],  B = [0; I]
    L ≈ L(x_n) + gᵀδx + ½ δxᵀ Q δx + w3 s² |u|²        (g = ∂L/∂x, Q = ∂²L/∂x² along x_n)

whose exact solution is λ = P δx + ξ with the Riccati equations integrated BACKWARD from
P(t_f) = 0, ξ(t_f) = 0 (stable in that direction, so no guess and no Newton iteration):

    Ṗ = −PA − AᵀP + c P B Bᵀ P − Q,    ξ̇ = −(A − c B Bᵀ P)ᵀ ξ − g,    c = 1/(2 w3 s²)

The feedback u = −c Bᵀ(P δx + ξ) (eq 4.58-4.60 with that λ), projected onto the thrust cap
|u| ≤ F_max/m(t) when one is set (the expansion itself is the unconstrained one: near the cap the
feedback is a saturated LQR, not the constrained optimum), then drives the FULL nonlinear
dynamics for ``replan_s``; the expansion is rebuilt about the new uncontrolled orbit (receding
horizon, horizon end fixed at the arc end). It neglects λᵀ∂²f/∂x² (the gravity third derivative)
and the curvature of L beyond second order, so it is an approximation of the shooting optimum,
exact in the linear-quadratic limit; the report compares the two on thesis Table 5.1.

Integration is scipy DOP853 around the compiled force model and cost (a short-arc reference
solver, not the 50-day path).
"""

from __future__ import annotations

import time

import numpy as np
from scipy.integrate import solve_ivp

from orbitdeck.control import cost as C
from orbitdeck.control.cost_hessian import state_cost_hessian
from orbitdeck.control.costates import _dynamics_and_partials
from orbitdeck.control.power import cap_now, mass_rate_factor

_I3 = np.eye(3)


def _lin(t, x, m, cp):
    """(a, A 6×6, g 6, Q 6×6) at (t, x)."""
    a = np.empty(3)
    Ar = np.empty((3, 3))
    Av = np.empty((3, 3))
    y = np.zeros(13)
    y[:6] = x
    _dynamics_and_partials(t, y, m, cp, a, Ar, Av)
    A = np.zeros((6, 6))
    A[0:3, 3:6] = _I3
    A[3:6, 0:3] = Ar
    A[3:6, 3:6] = Av
    g = np.empty(6)
    C.state_cost_and_gradient(t, np.ascontiguousarray(x), cp, g)
    Q = np.empty((6, 6))
    state_cost_hessian(t, np.ascontiguousarray(x), cp, Q)
    return a, A, g, Q


def _natural(t, x, m, cp):
    a = np.empty(3)
    Ar = np.empty((3, 3))
    Av = np.empty((3, 3))
    y = np.zeros(13)
    y[:6] = x
    _dynamics_and_partials(t, y, m, cp, a, Ar, Av)
    return a


def backward_riccati(m, cp, t_k: float, t_f: float, x_k: np.ndarray, rtol: float = 1e-10):
    """Uncontrolled orbit from x_k and the Riccati solution (P, ξ) on [t_k, t_f]; dense callables."""
    c = 1.0 / (2.0 * cp[C.CP_W3] * cp[C.CP_USCALE] ** 2)
    fwd = solve_ivp(lambda t, x: np.concatenate([x[3:6], _natural(t, x, m, cp)]), (t_k, t_f), x_k,
                    method="DOP853", rtol=rtol, atol=1e-12, dense_output=True)
    xn = fwd.sol

    def rhs(t, z):
        P = z[:36].reshape(6, 6)
        xi = z[36:42]
        _a, A, g, Q = _lin(t, xn(t), m, cp)
        PB = P[:, 3:6]
        dP = -P @ A - A.T @ P + c * PB @ PB.T - Q
        Acl = A.copy()
        Acl[3:6, :] -= c * P[3:6, :]
        dxi = -Acl.T @ xi - g
        return np.concatenate([dP.ravel(), dxi])

    # absolute tolerances in the units of λ (cost per km, per km/s): λ_v that commands 1e-14 km/s²
    lam_unit = 1.0 / c
    atol = np.concatenate([np.full(36, lam_unit * 1e-14 / 1e-3), np.full(3, lam_unit * 1e-17), np.full(3, lam_unit * 1e-14)])
    back = solve_ivp(rhs, (t_f, t_k), np.zeros(42), method="DOP853", rtol=rtol, atol=atol, dense_output=True)
    return xn, back.sol, back.nfev + fwd.nfev


def receding_lqr_arc(m, cp, t0: float, t1: float, x0: np.ndarray, t_out: np.ndarray, replan_s: float,
                     rtol: float = 1e-10):
    """Closed-loop run on [t0, t1]: rows [x, λ, Δv] at t_out (13 columns), λ = P δx + ξ; and stats."""
    wall = time.perf_counter()
    c = 1.0 / (2.0 * cp[C.CP_W3] * cp[C.CP_USCALE] ** 2)
    t_out = np.asarray(t_out, dtype=float)
    rows = np.empty((len(t_out), 13))
    t, x, dv, nfev, replans = t0, np.asarray(x0, dtype=float).copy(), 0.0, 0, 0
    while t < t1 - 1e-9:
        t_next = min(t1, t + replan_s)
        xn, ric, nf = backward_riccati(m, cp, t, t1, x, rtol)
        nfev += nf
        replans += 1

        def lam(tt, xx):
            z = ric(tt)
            return z[:36].reshape(6, 6) @ (xx - xn(tt)) + z[36:42]

        def rhs(tt, yy):
            lv = lam(tt, yy[:6])
            u = np.empty(3)
            # −c λ_v, saturated at F_max/m(t) times the power factor of the light
            C.optimal_control_capped(np.ascontiguousarray(lv[3:6]), cp,
                                     cap_now(float(tt), np.ascontiguousarray(yy[:6]), float(yy[6]), m, cp), u)
            un = float(np.linalg.norm(u))
            return np.concatenate([yy[3:6], _natural(tt, yy[:6], m, cp) + u, [un * mass_rate_factor(un, float(yy[6]), cp)]])

        sol = solve_ivp(rhs, (t, t_next), np.concatenate([x, [dv]]), method="DOP853", rtol=rtol,
                        atol=np.concatenate([np.full(3, 1e-9), np.full(3, 1e-12), [1e-12]]), dense_output=True)
        nfev += sol.nfev
        last = t_next >= t1 - 1e-9
        sel = (t_out >= t) & ((t_out <= t_next) if last else (t_out < t_next))
        for k in np.nonzero(sel)[0]:
            yy = sol.sol(t_out[k])
            rows[k, :6] = yy[:6]
            rows[k, 6:12] = lam(t_out[k], yy[:6])
            rows[k, 12] = yy[6]
        yy = sol.y[:, -1]
        x, dv, t = yy[:6].copy(), float(yy[6]), t_next
    stats = {"replans": replans, "rhs_evaluations": int(nfev), "wall_s": time.perf_counter() - wall}
    return rows, x, dv, stats
