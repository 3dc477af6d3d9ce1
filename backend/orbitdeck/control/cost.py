"""The running cost L(x, u, t) of the lunar station-keeping problem and its state gradient ∂L/∂x.

Thesis eq 4.19 / 4.30 / 4.47:

    L = w1 cos²i + w2 [cos Ω_R − cos β(t)]² + w3 |u|²,   β = Ω_0 + Ω̇_ss (t − t0) − ω_m (t − t0)  (4.46)

with the state x = [r, v] in the rotating (mean selenographic) frame, km and km/s. The cost only
depends on the state through the angular-momentum vector h = r × w, so the gradient is taken
once with respect to h and chained (dL = g_h·dh):

    w = v (rotating h, the thesis' eqs 4.21-4.29):   ∂L/∂r = w × g_h,  ∂L/∂v = g_h × r
    w = v + ω_m ẑ × r (inertial h, same axes):         ∂L/∂r = w × g_h + (g_h × r) × ω_m ẑ

For w = v this reproduces the thesis' printed partials 4.48-4.53 term by term (checked in
tests/control/test_cost.py together with central finite differences).

Conventions (all explicit in the parameter vector ``cp``, see ``CP_*``):

- ``CP_USCALE`` s: the control term is w3 |s u|² with u in km/s² inside the code; s = 1 is the
  thesis' km/s², s = 1000 weighs u in m/s². The optimal control is u = −λ_v / (2 w3 s²)
  (4.58-4.60 written in km/s²).
- ``CP_HFRAME``: 0 builds h from the rotating-frame velocity (thesis); 1 from the inertial velocity
  (the physical orbit plane).
- ``CP_NODEFORM``: 0 is the thesis' [cos Ω − cos β]², whose derivative vanishes when β = 0°/180°
  (§5.4.1); 1 is the unit-vector error |n̂ − n̂_ref|² = 4 sin²((Ω − β)/2) ≈ (Ω − β)², regular
  everywhere except at i = 0/180° where the node is undefined.
- The inclination term is w1 (cos i − cos i_target)²; with i_target = 90° it is the thesis' w1 cos²i.
- In-plane terms (beyond the thesis, its §7): w_a ((a − a_ref)/a_ref)² + w_e |e − e_ref|², with
  a and the eccentricity vector e from the inertial state, e_ref fixed in inertial space.
"""

from __future__ import annotations

from math import cos, sin, sqrt

import numba as nb
import numpy as np
from numba import types

# Layout of the controller parameter vector (the force model's ``extra`` array)
CP_W1 = 0          # inclination weight w1
CP_W2 = 1          # node weight w2
CP_W3 = 2          # control weight w3
CP_USCALE = 3      # s: cost of control is w3 |s u|² (1: km/s², 1000: m/s²)
CP_HFRAME = 4      # 0: h from rotating velocity (thesis), 1: from inertial velocity
CP_NODEFORM = 5    # 0: thesis cos form, 1: unit-vector form
CP_OMEGA0 = 6      # Ω_0 [rad], node of the reference at t0 (rotating = inertial axes at t0)
CP_T0 = 7          # t0 [s], start of the reference
CP_SSRATE = 8      # Sun-synchronous node rate [rad/s]
CP_WM = 9          # ω_m [rad/s], rotation rate of the mean selenographic frame
CP_COSI_REF = 10   # cos(i_target)
CP_UMAX = 11       # thrust cap [km/s²]; 0 = unbounded
CP_POINT_MASS = 12  # 1: costates use the thesis' point-mass partials 4.37-4.39
CP_MU = 13         # lunar GM [km³/s²] (point-mass partials, in-plane elements)
CP_WA = 14         # in-plane: semimajor-axis weight
CP_WE = 15         # in-plane: eccentricity-vector weight
CP_A_REF = 16      # a_ref [km]
CP_EX_REF = 17     # e_ref inertial x, y, z (rows 17..19)
CP_BANG_EPS = 20   # > 0: minimum-fuel (bang-bang) control law with smoothing ε (needs CP_UMAX > 0)
CP_EXHAUST = 21    # c = Isp g0 [km/s]: the cap grows as the mass burns, u_max(Δv) = CP_UMAX exp(Δv/c); 0 = fixed cap
CP_POWER_1AU = 22  # solar array power at 1 AU [kW]; 0 = no power model (the cap is the thruster's, always)
CP_P_MIN = 23      # one thruster's operating range [kW] …
CP_P_MAX = 24
CP_F_MIN_FRAC = 25  # … and its thrust there: F(P) from F_min = CP_F_MIN_FRAC F_max (at P_min) to F_max (at P_max)
CP_COUNT = 26      # thrusters sharing the power
CP_THROTTLE = 27   # fraction of F_max made available (the cap CP_UMAX includes it)
CP_CONICAL = 28    # shadow model: 1 conical, 0 cylindrical
CP_SIZE = 29

f8 = types.float64
v_t = types.float64[::1]


def make_params(
    w1: float = 0.0,
    w2: float = 0.0,
    w3: float = 1.0,
    u_scale: float = 1.0,
    inertial_h: bool = False,
    unit_vector_node: bool = False,
    omega0_rad: float = 0.0,
    t0_s: float = 0.0,
    ss_rate_rad_s: float = 0.0,
    omega_m_rad_s: float = 0.0,
    i_target_rad: float = np.pi / 2,
    u_max_kms2: float = 0.0,
    point_mass: bool = False,
    mu: float = 4902.801056,
    w_a: float = 0.0,
    w_e: float = 0.0,
    a_ref_km: float = 1.0,
    e_ref=(0.0, 0.0, 0.0),
    bang_bang_eps: float = 0.0,
    exhaust_kms: float = 0.0,
) -> np.ndarray:
    """Pack the controller parameters into the float vector the compiled code reads."""
    cp = np.zeros(CP_SIZE)
    cp[CP_W1], cp[CP_W2], cp[CP_W3] = w1, w2, w3
    cp[CP_USCALE] = u_scale
    cp[CP_HFRAME] = 1.0 if inertial_h else 0.0
    cp[CP_NODEFORM] = 1.0 if unit_vector_node else 0.0
    cp[CP_OMEGA0], cp[CP_T0] = omega0_rad, t0_s
    cp[CP_SSRATE], cp[CP_WM] = ss_rate_rad_s, omega_m_rad_s
    cp[CP_COSI_REF] = cos(i_target_rad)
    cp[CP_UMAX] = u_max_kms2
    cp[CP_POINT_MASS] = 1.0 if point_mass else 0.0
    cp[CP_MU] = mu
    cp[CP_WA], cp[CP_WE], cp[CP_A_REF] = w_a, w_e, a_ref_km
    cp[CP_EX_REF:CP_EX_REF + 3] = e_ref
    cp[CP_BANG_EPS] = bang_bang_eps
    cp[CP_EXHAUST] = exhaust_kms
    return cp


@nb.njit(f8(f8[::1], f8), cache=True, nogil=True)
def acceleration_cap(cp, dv):
    """u_max after the arc has spent Δv [km/s]: F_max/m(t) = (F_max/m_arc) exp(Δv/c) (rocket equation) [km/s²].

    CP_UMAX holds F_max/m at the arc's start; 0 means no cap.
    """
    c = cp[CP_EXHAUST]
    if c > 0.0:
        return cp[CP_UMAX] * np.exp(dv / c)
    return cp[CP_UMAX]


@nb.njit(f8(f8, f8[::1]), cache=True, nogil=True)
def reference_node_rotating(t, cp):
    """β(t) of eq 4.46: the Sun-synchronous node seen in the rotating frame [rad]."""
    dt = t - cp[CP_T0]
    return cp[CP_OMEGA0] + (cp[CP_SSRATE] - cp[CP_WM]) * dt


@nb.njit(types.UniTuple(f8, 4)(f8, f8, f8, f8, f8[::1]), cache=True, nogil=True)
def plane_cost_and_gh(t, hx, hy, hz, cp):
    """Inclination and node terms of L and their gradient g_h = ∂L/∂h: (L, g_hx, g_hy, g_hz)."""
    E = hx * hx + hy * hy
    D = E + hz * hz
    hn = sqrt(D)
    sE = sqrt(E)
    g0 = g1 = g2 = 0.0
    L = 0.0
    w1 = cp[CP_W1]
    if w1 != 0.0:
        c = hz / hn
        dc = c - cp[CP_COSI_REF]
        L += w1 * dc * dc
        k = 2.0 * w1 * dc / hn  # ∂c/∂h = (ẑ − c ĥ)/|h|
        g0 += k * (-c * hx / hn)
        g1 += k * (-c * hy / hn)
        g2 += k * (1.0 - c * hz / hn)
    w2 = cp[CP_W2]
    if w2 != 0.0:
        beta = reference_node_rotating(t, cp)
        if cp[CP_NODEFORM] < 0.5:
            # cos Ω_R = −h_y/√E (4.28); ∂/∂hx = hx hy/E^1.5, ∂/∂hy = −hx²/E^1.5
            err = -hy / sE - cos(beta)
            L += w2 * err * err
            k = 2.0 * w2 * err / (E * sE)
            g0 += k * hx * hy
            g1 += k * (-hx * hx)
        else:
            # n̂ = (−hy, hx, 0)/√E, n̂_ref = (cos β, sin β, 0): |n̂ − n̂_ref|² = 2 − 2 d
            cb, sb = cos(beta), sin(beta)
            d = (-hy * cb + hx * sb) / sE
            L += w2 * (2.0 - 2.0 * d)
            k = -2.0 * w2
            g0 += k * (sb / sE - d * hx / E)
            g1 += k * (-cb / sE - d * hy / E)
    return L, g0, g1, g2


@nb.njit(f8(f8, v_t, f8[::1], v_t), cache=True, nogil=True)
def _inplane_cost_and_grad(t, x, cp, g):
    """w_a ((a − a_ref)/a_ref)² + w_e |e − e_ref|² from the inertial state; adds ∂/∂x to g."""
    wa, we = cp[CP_WA], cp[CP_WE]
    if wa == 0.0 and we == 0.0:
        return 0.0
    mu, wm = cp[CP_MU], cp[CP_WM]
    rx, ry, rz = x[0], x[1], x[2]
    vx, vy, vz = x[3] - wm * ry, x[4] + wm * rx, x[5]   # inertial velocity, rotating axes
    r = sqrt(rx * rx + ry * ry + rz * rz)
    v2 = vx * vx + vy * vy + vz * vz
    L = 0.0
    # gradients with respect to r and inertial velocity vi; chained to (r, v) at the end
    gr0 = gr1 = gr2 = 0.0
    gv0 = gv1 = gv2 = 0.0
    if wa != 0.0:
        ar = cp[CP_A_REF]
        inv_a = 2.0 / r - v2 / mu
        a = 1.0 / inv_a
        da = (a - ar) / ar
        L += wa * da * da
        k = 2.0 * wa * da / ar * (a * a)   # ∂a = a² ∂(2/r − v²/μ)·(−1)·(−1)
        kr = k * (2.0 / (r * r * r))       # ∂(1/a)/∂r = −2 r/r³ → ∂a/∂r = a² 2 r/r³
        gr0 += kr * rx
        gr1 += kr * ry
        gr2 += kr * rz
        kv = k * (2.0 / mu)                # ∂a/∂vi = a² 2 vi/μ
        gv0 += kv * vx
        gv1 += kv * vy
        gv2 += kv * vz
    if we != 0.0:
        # e = ((v² − μ/r) r − (r·v) v)/μ ; rotate e_ref (inertial) into the rotating axes
        ang = -wm * (t - cp[CP_T0])
        ca, sa = cos(ang), sin(ang)
        erx = ca * cp[CP_EX_REF] - sa * cp[CP_EX_REF + 1]
        ery = sa * cp[CP_EX_REF] + ca * cp[CP_EX_REF + 1]
        erz = cp[CP_EX_REF + 2]
        rv = rx * vx + ry * vy + rz * vz
        c1 = v2 - mu / r
        ex = (c1 * rx - rv * vx) / mu - erx
        ey = (c1 * ry - rv * vy) / mu - ery
        ez = (c1 * rz - rv * vz) / mu - erz
        L += we * (ex * ex + ey * ey + ez * ez)
        # ∂e/∂r = [c1 I + (μ/r³) r rᵀ − v vᵀ]/μ ; ∂e/∂v = [2 r vᵀ − (r·v) I − v rᵀ]/μ
        k = 2.0 * we / mu
        pr = ex * rx + ey * ry + ez * rz   # (δe·r)
        pv = ex * vx + ey * vy + ez * vz   # (δe·v)
        m3 = mu / (r * r * r)
        gr0 += k * (c1 * ex + m3 * pr * rx - pv * vx)
        gr1 += k * (c1 * ey + m3 * pr * ry - pv * vy)
        gr2 += k * (c1 * ez + m3 * pr * rz - pv * vz)
        gv0 += k * (2.0 * pr * vx - rv * ex - pv * rx)
        gv1 += k * (2.0 * pr * vy - rv * ey - pv * ry)
        gv2 += k * (2.0 * pr * vz - rv * ez - pv * rz)
    # vi = v + ω ẑ × r: ∂/∂r gets (gv × ... ) = ω (gv1, −gv0, 0)
    g[0] += gr0 + wm * gv1
    g[1] += gr1 - wm * gv0
    g[2] += gr2
    g[3] += gv0
    g[4] += gv1
    g[5] += gv2
    return L


@nb.njit(f8(f8, v_t, f8[::1], v_t), cache=True, nogil=True)
def state_cost_and_gradient(t, x, cp, g):
    """The state part of L (everything but w3|su|²) and g = ∂L/∂x (6), eqs 4.40-4.53."""
    rx, ry, rz = x[0], x[1], x[2]
    wx, wy, wz = x[3], x[4], x[5]
    inertial = cp[CP_HFRAME] > 0.5
    wm = cp[CP_WM]
    if inertial:  # w = v + ω_m ẑ × r
        wx -= wm * ry
        wy += wm * rx
    hx = ry * wz - rz * wy
    hy = rz * wx - rx * wz
    hz = rx * wy - ry * wx
    L, gx, gy, gz = plane_cost_and_gh(t, hx, hy, hz, cp)
    # ∂L/∂r = w × g_h ; ∂L/∂v = g_h × r
    g[0] = wy * gz - wz * gy
    g[1] = wz * gx - wx * gz
    g[2] = wx * gy - wy * gx
    g[3] = gy * rz - gz * ry
    g[4] = gz * rx - gx * rz
    g[5] = gx * ry - gy * rx
    if inertial:  # + (g_h × r) × ω ẑ = ω (q_y, −q_x, 0) with q = ∂L/∂v
        g[0] += wm * g[4]
        g[1] -= wm * g[3]
    L += _inplane_cost_and_grad(t, x, cp, g)
    return L


@nb.njit(f8(v_t, f8[::1], f8), cache=True, nogil=True)
def control_cost(u, cp, dv):
    """The control part of L: w3 |s u|² (thesis), or w3 s u_max [ρ − ε ρ(1 − ρ)], ρ = |u|/u_max (min-fuel)."""
    s = cp[CP_USCALE]
    un2 = u[0] * u[0] + u[1] * u[1] + u[2] * u[2]
    eps = cp[CP_BANG_EPS]
    if eps > 0.0:
        umax = acceleration_cap(cp, dv)
        rho = sqrt(un2) / umax
        return cp[CP_W3] * s * umax * (rho - eps * rho * (1.0 - rho))
    return cp[CP_W3] * s * s * un2


@nb.njit(f8(f8, v_t, v_t, f8[::1], f8), cache=True, nogil=True)
def running_cost(t, x, u, cp, dv):
    """L(x, u, t) of eq 4.30 (plus the optional in-plane terms), u in km/s², Δv spent on the arc [km/s]."""
    g = np.empty(6)
    return state_cost_and_gradient(t, x, cp, g) + control_cost(u, cp, dv)


@nb.njit(f8(f8, f8[::1]), cache=True, nogil=True)
def fuel_throttle(lam_norm, cp):
    """Minimum-fuel throttle ρ ∈ [0, 1] from the switching function S = |λ_v|/(w3 s) − 1.

    Minimizing w3 s u_max [ρ − ε ρ(1 − ρ)] − ρ u_max |λ_v| over ρ ∈ [0, 1] (Pontryagin, u = −ρ u_max λ̂_v)
    gives ρ = clip((S + ε)/(2ε), 0, 1): on (ρ = 1) for S > ε, off for S < −ε, a linear ramp between.
    ε → 0 is the bang-bang law of the L1 (fuel) cost w3 |s u| (Bertrand-Epenoy quadratic smoothing);
    ε = 1 is the saturated quadratic law of an equivalent w3 (homotopy start).
    """
    eps = cp[CP_BANG_EPS]
    S = lam_norm / (cp[CP_W3] * cp[CP_USCALE]) - 1.0
    rho = (S + eps) / (2.0 * eps)
    return 0.0 if rho < 0.0 else 1.0 if rho > 1.0 else rho


@nb.njit(types.void(v_t, f8[::1], f8, v_t), cache=True, nogil=True)
def optimal_control_capped(lam_v, cp, umax, u):
    """u = −λ_v/(2 w3 s²) (eqs 4.58-4.60), saturated at |u| ≤ u_max(Δv) when a thrust cap is set.

    With the cap, minimizing w3 s²|u|² + λ_vᵀu over the ball |u| ≤ u_max gives the projection
    of the unconstrained minimizer onto the ball (Pontryagin's principle). With CP_BANG_EPS > 0
    the minimum-fuel law of ``fuel_throttle`` instead. u_max = F_max/m(t) follows the mass burnt
    (``acceleration_cap``); its dependence on the state is left out of the costate equations (λ_m = 0:
    the mass changes by |Δm|/m ~ Δv/c ≈ 1e-4 over an arc), so the cap holds exactly, optimality to that order.
    With a power model the cap also follows the light (``control.power``): umax = 0 in full shadow.
    """
    if cp[CP_BANG_EPS] > 0.0:
        n = sqrt(lam_v[0] * lam_v[0] + lam_v[1] * lam_v[1] + lam_v[2] * lam_v[2])
        f = 0.0 if n == 0.0 else -fuel_throttle(n, cp) * umax / n
        u[0] = f * lam_v[0]
        u[1] = f * lam_v[1]
        u[2] = f * lam_v[2]
        return
    k = -1.0 / (2.0 * cp[CP_W3] * cp[CP_USCALE] * cp[CP_USCALE])
    u[0] = k * lam_v[0]
    u[1] = k * lam_v[1]
    u[2] = k * lam_v[2]
    if umax > 0.0:
        n = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
        if n > umax:
            f = umax / n
            u[0] *= f
            u[1] *= f
            u[2] *= f


@nb.njit(types.void(v_t, f8[::1], f8, f8[:, ::1]), cache=True, nogil=True)
def control_jacobian_capped(lam_v, cp, umax, D):
    """D = ∂u/∂λ_v (3×3) of ``optimal_control_capped`` with the cap umax."""
    n = sqrt(lam_v[0] * lam_v[0] + lam_v[1] * lam_v[1] + lam_v[2] * lam_v[2])
    k = -1.0 / (2.0 * cp[CP_W3] * cp[CP_USCALE] * cp[CP_USCALE])
    for i in range(3):
        for j in range(3):
            D[i, j] = 0.0
    if n == 0.0:
        if cp[CP_BANG_EPS] <= 0.0:
            for i in range(3):
                D[i, i] = k
        return
    lh = (lam_v[0] / n, lam_v[1] / n, lam_v[2] / n)
    if cp[CP_BANG_EPS] > 0.0:
        eps = cp[CP_BANG_EPS]
        rho = fuel_throttle(n, cp)
        drho = 0.0
        if 0.0 < rho < 1.0:
            drho = 1.0 / (2.0 * eps * cp[CP_W3] * cp[CP_USCALE])
        # u = −ρ u_max λ̂ → ∂u = −u_max [ρ' λ̂λ̂ᵀ + (ρ/n)(I − λ̂λ̂ᵀ)]
        for i in range(3):
            for j in range(3):
                P = lh[i] * lh[j]
                D[i, j] = -umax * (drho * P + rho / n * ((1.0 if i == j else 0.0) - P))
        return
    free = abs(k) * n
    if umax > 0.0 and free > umax:
        f = umax / free
        for i in range(3):
            for j in range(3):
                D[i, j] = f * k * ((1.0 if i == j else 0.0) - lh[i] * lh[j])
        return
    for i in range(3):
        D[i, i] = k


@nb.njit(types.void(v_t, f8[::1], f8, v_t), cache=True, nogil=True)
def optimal_control(lam_v, cp, dv, u):
    """``optimal_control_capped`` with the cap of the mass burnt so far (no power model)."""
    optimal_control_capped(lam_v, cp, acceleration_cap(cp, dv), u)


@nb.njit(types.void(v_t, f8[::1], f8, f8[:, ::1]), cache=True, nogil=True)
def control_jacobian(lam_v, cp, dv, D):
    """D = ∂u/∂λ_v (3×3) of ``optimal_control_capped`` at Δv (for the variational equations)."""
    control_jacobian_capped(lam_v, cp, acceleration_cap(cp, dv), D)


def control_from_costates(lam_v: np.ndarray, cp: np.ndarray, dv_kms: np.ndarray | None = None) -> np.ndarray:
    """Rows of u (km/s²) from rows of λ_v and of the arc's Δv so far, by the same law the integration used."""
    lam_v = np.ascontiguousarray(np.atleast_2d(lam_v), dtype=np.float64)
    dv = np.zeros(len(lam_v)) if dv_kms is None else np.broadcast_to(np.asarray(dv_kms, dtype=float), len(lam_v))
    out = np.empty_like(lam_v)
    u = np.empty(3)
    for i in range(len(lam_v)):
        optimal_control(lam_v[i], cp, float(dv[i]), u)
        out[i] = u
    return out


def plane_angles(x: np.ndarray, omega_m: float, inertial_h: bool) -> tuple[np.ndarray, np.ndarray]:
    """Inclination and node Ω_R [rad] of rows of x (rotating axes) for the chosen h frame."""
    x = np.atleast_2d(x)
    r, v = x[:, :3], x[:, 3:6].copy()
    if inertial_h:
        v[:, 0] -= omega_m * r[:, 1]
        v[:, 1] += omega_m * r[:, 0]
    h = np.column_stack([r[:, 1] * v[:, 2] - r[:, 2] * v[:, 1], r[:, 2] * v[:, 0] - r[:, 0] * v[:, 2],
                         r[:, 0] * v[:, 1] - r[:, 1] * v[:, 0]])
    inc = np.arccos(np.clip(h[:, 2] / np.sqrt(np.einsum("ij,ij->i", h, h)), -1.0, 1.0))
    node = np.arctan2(h[:, 0], -h[:, 1])
    return inc, node
