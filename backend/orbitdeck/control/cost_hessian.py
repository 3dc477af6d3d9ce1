"""The analytic second derivative ∂²L/∂x² (6×6) of the state part of the running cost (``cost``, eqs 4.19/4.30).

It enters the costates' variational equations (∂/∂x of λ̇ = … − ∂L/∂x, eq 4.32, in ``costates``). Derived by the
chain rule from the same building blocks as the gradient in ``cost``:

- plane terms, L(h) with h = r × w (w = v, or v + ω_m ẑ × r for the inertial h):
  ∂²L/∂(r,w)² = J_hᵀ (∂²L/∂h²) J_h + [[0, −[g_h]×], [[g_h]×, 0]],  J_h = [−[w]×, [r]×],  g_h = ∂L/∂h
  (the last block from the bilinear term dr × dw of h), with ∂²L/∂h² of
  inclination  w1 (c − c_ref)²,  c = h_z/|h|:  2 w1 (∇c ∇cᵀ + (c − c_ref) ∇²c),
               ∇²c = (3c ĥĥᵀ − c I − ẑĥᵀ − ĥẑᵀ)/|h|²;
  node (cos)   w2 (q − cos β)²,  q = −h_y/√E, E = h_x² + h_y²:  2 w2 (∇q ∇qᵀ + (q − cos β) ∇²q);
  node (unit)  w2 (2 − 2d),  d = a·h/√E, a = (sin β, −cos β, 0):  −2 w2 ∇²d,
               ∇²d = 3 d h⊥h⊥ᵀ/E² − d I⊥/E − (a h⊥ᵀ + h⊥ aᵀ)/E^1.5;
- in-plane terms of the inertial state (r, v_i):  a = 1/s, s = 2/r − v_i²/μ:  ∇²a = 2a³ ∇s∇sᵀ − a² ∇²s;
  e = ((v_i² − μ/r) r − (r·v_i) v_i)/μ:  ∇²|e − e_ref|² = 2 (J_eᵀ J_e + ∇²(δe·e)) at fixed δe = e − e_ref;
- then (r, w) → (r, v) by the linear map w = v + Ω r, Ω = ω_m [ẑ]×:  H_x = Pᵀ H P, P = [[I, 0], [Ω, I]].

Checked against central differences of ``cost.state_cost_and_gradient`` in tests/control/test_cost_hessian.py.
"""

from __future__ import annotations

from math import cos, sin, sqrt

import numba as nb
import numpy as np
from numba import types

from orbitdeck.control.cost import (
    CP_A_REF,
    CP_COSI_REF,
    CP_EX_REF,
    CP_HFRAME,
    CP_MU,
    CP_NODEFORM,
    CP_T0,
    CP_W1,
    CP_W2,
    CP_WA,
    CP_WE,
    CP_WM,
    plane_cost_and_gh,
    reference_node_rotating,
)

f8 = types.float64
v_t = types.float64[::1]
m_t = types.float64[:, ::1]


@nb.njit(cache=True, nogil=True, inline="always")
def _plane_h_hessian(t, hx, hy, hz, cp, Hh):
    """∂²L/∂h² (3×3) of the inclination and node terms (``cost.plane_cost_and_gh``)."""
    for i in range(3):
        for j in range(3):
            Hh[i, j] = 0.0
    h = (hx, hy, hz)
    w1 = cp[CP_W1]
    if w1 != 0.0:
        D = hx * hx + hy * hy + hz * hz
        n = sqrt(D)
        c = hz / n
        dc = c - cp[CP_COSI_REF]
        hh = (hx / n, hy / n, hz / n)
        gc = (-c * hh[0] / n, -c * hh[1] / n, (1.0 - c * hh[2]) / n)
        for i in range(3):
            for j in range(3):
                d2 = 3.0 * c * hh[i] * hh[j] - (c if i == j else 0.0)
                if i == 2:
                    d2 -= hh[j]
                if j == 2:
                    d2 -= hh[i]
                Hh[i, j] += 2.0 * w1 * (gc[i] * gc[j] + dc * d2 / D)
    w2 = cp[CP_W2]
    if w2 != 0.0:
        E = hx * hx + hy * hy
        sE = sqrt(E)
        E15 = E * sE
        E25 = E15 * E
        beta = reference_node_rotating(t, cp)
        if cp[CP_NODEFORM] < 0.5:
            err = -hy / sE - cos(beta)
            q0, q1 = hx * hy / E15, -hx * hx / E15
            qxx = hy * (E - 3.0 * hx * hx) / E25
            qxy = hx * (E - 3.0 * hy * hy) / E25
            qyy = 3.0 * hx * hx * hy / E25
            Hh[0, 0] += 2.0 * w2 * (q0 * q0 + err * qxx)
            Hh[0, 1] += 2.0 * w2 * (q0 * q1 + err * qxy)
            Hh[1, 0] += 2.0 * w2 * (q0 * q1 + err * qxy)
            Hh[1, 1] += 2.0 * w2 * (q1 * q1 + err * qyy)
        else:
            a = (sin(beta), -cos(beta))
            p = a[0] * hx + a[1] * hy
            for i in range(2):
                for j in range(2):
                    d2 = (-(a[i] * h[j] + a[j] * h[i]) / E15 - (p / E15 if i == j else 0.0)
                          + 3.0 * p * h[i] * h[j] / E25)
                    Hh[i, j] += -2.0 * w2 * d2


@nb.njit(cache=True, nogil=True, inline="always")
def _plane_hessian_rw(t, r, w, cp, H, work):
    """∂²L/∂(r, w)² (6×6) of the plane terms, w the velocity h is built from (``work``: 45 floats of scratch)."""
    hx = r[1] * w[2] - r[2] * w[1]
    hy = r[2] * w[0] - r[0] * w[2]
    hz = r[0] * w[1] - r[1] * w[0]
    _L, gx, gy, gz = plane_cost_and_gh(t, hx, hy, hz, cp)
    Hh = work[0:9].reshape((3, 3))
    _plane_h_hessian(t, hx, hy, hz, cp, Hh)
    # J_h = [−[w]×, [r]×]: dh = dr × w + r × dw
    J = work[9:27].reshape((3, 6))
    J[:, :] = 0.0
    J[0, 1], J[0, 2] = w[2], -w[1]
    J[1, 0], J[1, 2] = -w[2], w[0]
    J[2, 0], J[2, 1] = w[1], -w[0]
    J[0, 4], J[0, 5] = -r[2], r[1]
    J[1, 3], J[1, 5] = r[2], -r[0]
    J[2, 3], J[2, 4] = -r[1], r[0]
    HJ = work[27:45].reshape((3, 6))
    for i in range(3):
        for k in range(6):
            HJ[i, k] = Hh[i, 0] * J[0, k] + Hh[i, 1] * J[1, k] + Hh[i, 2] * J[2, k]
    for i in range(6):
        for k in range(6):
            H[i, k] = J[0, i] * HJ[0, k] + J[1, i] * HJ[1, k] + J[2, i] * HJ[2, k]
    # g_h·(dr × dw) = drᵀ (−[g_h]×) dw
    B = ((0.0, gz, -gy), (-gz, 0.0, gx), (gy, -gx, 0.0))
    for i in range(3):
        for j in range(3):
            H[i, 3 + j] += B[i][j]
            H[3 + j, i] += B[i][j]


@nb.njit(cache=True, nogil=True, inline="always")
def _inplane_hessian_rv(t, r, vi, cp, H, work):
    """∂²L/∂(r, v_i)² (6×6) of the in-plane terms (``cost._inplane_cost_and_grad``), v_i the inertial velocity
    (``work``: 27 floats of scratch)."""
    for i in range(6):
        for j in range(6):
            H[i, j] = 0.0
    wa, we = cp[CP_WA], cp[CP_WE]
    mu = cp[CP_MU]
    rn2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2]
    rn = sqrt(rn2)
    r3 = rn2 * rn
    r5 = r3 * rn2
    v2 = vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2]
    if wa != 0.0:
        ar = cp[CP_A_REF]
        s = 2.0 / rn - v2 / mu
        a = 1.0 / s
        da = (a - ar) / ar
        gs = work[0:6]
        for i in range(3):
            gs[i] = -2.0 * r[i] / r3
            gs[3 + i] = -2.0 * vi[i] / mu
        for i in range(6):
            for j in range(6):
                d2s = 0.0
                if i < 3 and j < 3:
                    d2s = -2.0 * ((1.0 if i == j else 0.0) / r3 - 3.0 * r[i] * r[j] / r5)
                elif i >= 3 and j >= 3 and i == j:
                    d2s = -2.0 / mu
                ga_i, ga_j = -a * a * gs[i], -a * a * gs[j]
                d2a = 2.0 * a * a * a * gs[i] * gs[j] - a * a * d2s
                H[i, j] += 2.0 * wa / (ar * ar) * ga_i * ga_j + 2.0 * wa * da / ar * d2a
    if we != 0.0:
        ang = -cp[CP_WM] * (t - cp[CP_T0])
        ca, sa = cos(ang), sin(ang)
        eref = (ca * cp[CP_EX_REF] - sa * cp[CP_EX_REF + 1], sa * cp[CP_EX_REF] + ca * cp[CP_EX_REF + 1],
                cp[CP_EX_REF + 2])
        rv = r[0] * vi[0] + r[1] * vi[1] + r[2] * vi[2]
        c1 = v2 - mu / rn
        de = work[6:9]
        for i in range(3):
            de[i] = (c1 * r[i] - rv * vi[i]) / mu - eref[i]
        A = de[0] * r[0] + de[1] * r[1] + de[2] * r[2]
        Bv = de[0] * vi[0] + de[1] * vi[1] + de[2] * vi[2]
        Je = work[9:27].reshape((3, 6))   # ∂e/∂(r, v_i)
        for i in range(3):
            for j in range(3):
                dij = 1.0 if i == j else 0.0
                Je[i, j] = (c1 * dij + mu * r[i] * r[j] / r3 - vi[i] * vi[j]) / mu
                Je[i, 3 + j] = (2.0 * r[i] * vi[j] - vi[i] * r[j] - rv * dij) / mu
        k = 2.0 * we
        for i in range(6):
            for j in range(6):
                H[i, j] += k * (Je[0, i] * Je[0, j] + Je[1, i] * Je[1, j] + Je[2, i] * Je[2, j])
        for i in range(3):   # ∇²(δe·e) at fixed δe, times μ
            for j in range(3):
                dij = 1.0 if i == j else 0.0
                hrr = mu / r3 * (A * (dij - 3.0 * r[i] * r[j] / rn2) + de[i] * r[j] + r[i] * de[j])
                hrv = 2.0 * de[i] * vi[j] - vi[i] * de[j] - Bv * dij
                hvv = 2.0 * A * dij - de[i] * r[j] - r[i] * de[j]
                H[i, j] += k * hrr / mu
                H[i, 3 + j] += k * hrv / mu
                H[3 + j, i] += k * hrv / mu
                H[3 + i, 3 + j] += k * hvv / mu


@nb.njit(cache=True, nogil=True, inline="always")
def _add_mapped(Hw, wm, H, Q):
    """H += Pᵀ Hw P with P = [[I, 0], [Ω, I]], Ω = ω_m [ẑ]× (w = v + Ω r); Q: 6×6 scratch."""
    # Q = Hw P: column block r gets Hw[:, w] Ω; Ω has Ω[0,1] = −ω, Ω[1,0] = ω
    for i in range(6):
        Q[i, 0] = Hw[i, 0] + wm * Hw[i, 4]
        Q[i, 1] = Hw[i, 1] - wm * Hw[i, 3]
        for j in range(2, 6):
            Q[i, j] = Hw[i, j]
    for j in range(6):
        H[0, j] += Q[0, j] + wm * Q[4, j]
        H[1, j] += Q[1, j] - wm * Q[3, j]
        for i in range(2, 6):
            H[i, j] += Q[i, j]


@nb.njit(types.void(f8, v_t, f8[::1], m_t), cache=True, nogil=True)
def state_cost_hessian(t, x, cp, H):
    """H = ∂²L/∂x² (6×6, x = [r, v] rotating) of the state part of L (``cost.state_cost_and_gradient``)."""
    for i in range(6):
        for j in range(6):
            H[i, j] = 0.0
    plane = cp[CP_W1] != 0.0 or cp[CP_W2] != 0.0
    inplane = cp[CP_WA] != 0.0 or cp[CP_WE] != 0.0
    if not (plane or inplane):
        return
    wm = cp[CP_WM]
    r = x[0:3]
    work = np.empty(120)                 # one allocation: Hw, Q, w and the terms' scratch
    Hw = work[0:36].reshape((6, 6))
    Q = work[36:72].reshape((6, 6))
    w = work[72:75]
    if plane:
        w[0], w[1], w[2] = x[3], x[4], x[5]
        inertial = cp[CP_HFRAME] > 0.5
        if inertial:
            w[0] -= wm * x[1]
            w[1] += wm * x[0]
        _plane_hessian_rw(t, r, w, cp, Hw, work[75:120])
        _add_mapped(Hw, wm if inertial else 0.0, H, Q)
    if inplane:
        w[0], w[1], w[2] = x[3] - wm * x[1], x[4] + wm * x[0], x[5]
        _inplane_hessian_rv(t, r, w, cp, Hw, work[75:102])
        _add_mapped(Hw, wm, H, Q)
