"""Electric thrust that follows the light: the arrays' power, the battery, and the thruster's operating point.

Arrays: P_arr(t) = P_1AU (1 AU / d_sun)² (1 − shadow fraction) cos θ, with θ = 0 for Sun-tracking arrays
(the normal kept on the Sun) and, for body-fixed arrays, the angle between the Sun and the array normal
held fixed in the orbit frame (radial, transverse, normal of the inertial orbit): cos θ = max(0, n̂·ŝ).
The bus takes its load first: the thrusters may draw P_arr − P_bus. Where that cannot run them
(below ``count`` × the lowest catalog power) and the battery may run the thrusters, the battery gives them
``battery.thruster_power_kW`` until ``PW_BAT_UNTIL_S`` (the time its state of charge reaches the reserve,
found by the simulation on the arc's dense solution: ``control.battery``). So the cap is time-varying:
zero in full shadow unless the battery may run the thruster.

Operating point of one thruster at power P: thrust and specific impulse piecewise linear on the catalog's
operating points (its two endpoints (P_min, F_min, Isp_min), (P_max, F_max, Isp_max) unless it gives a
table), off below P_min, F_max above P_max; the throttle caps it at throttle·F_max. The factor
φ = F_available / (count · throttle · F_max) ∈ [0, 1] multiplies the controllers' acceleration cap.

Mass flow: the thruster runs at the operating point of the thrust the law commands (F = m|u|; below F_min
it pulses at P_min), ṁ = −F/(g0 Isp(F)). The integrated mass variable y_Δv = ∫ |u| c_ref/c(F) dt keeps
m = m0 exp(−y_Δv/c_ref) exact (c_ref = the catalog Isp at F_max times g0); with one Isp it is the Δv.
"""

from __future__ import annotations

from math import sqrt

import numba as nb
import numpy as np

from orbitdeck.control.cost import (
    optimal_control_capped,
    CP_CONICAL,
    CP_COUNT,
    CP_F_MIN_FRAC,
    CP_P_MAX,
    CP_P_MIN,
    CP_POWER_1AU,
    CP_SIZE,
    CP_THROTTLE,
    CP_WM,
    acceleration_cap,
)
from orbitdeck.physics.constants import AU_KM
from orbitdeck.physics.dynamics import third_body_positions
from orbitdeck.physics.shadow import shadow_fraction

OFF = 1e-300        # the cap in full shadow: > 0 (0 means "no cap" to the control law), below any thrust

# the power block appended to the controller parameters (``power_params``) after cost.CP_SIZE
PW_BODY_FIXED = CP_SIZE + 0      # 0: Sun-tracking arrays, 1: body-fixed (normal fixed in the orbit frame)
PW_NORMAL = CP_SIZE + 1          # array normal in (radial, transverse, normal), rows +1..+3
PW_BUS_KW = CP_SIZE + 4          # bus load, served first [kW]
PW_BAT_THRUST_KW = CP_SIZE + 5   # power the battery may give the thrusters where the arrays cannot run them [kW]
PW_BAT_UNTIL_S = CP_SIZE + 6     # … until this time (the battery reaches its reserve) [s]
PW_NPTS = CP_SIZE + 7            # operating points of one thruster
PW_TABLE = CP_SIZE + 8           # rows (P [kW], F/F_max, Isp/Isp_ref), PW_MAXPTS of them
PW_MAXPTS = 8
PW_SIZE = 8 + 3 * PW_MAXPTS


def power_params(pw: dict | None) -> np.ndarray:
    """The power block for the resolved ``propulsion.power`` dict (zeros without one)."""
    b = np.zeros(PW_SIZE)
    if pw is None:
        return b
    b[0] = 1.0 if pw.get("pointing") == "body-fixed" else 0.0
    n = np.asarray(pw.get("normal_rtn") or (0.0, 0.0, 1.0), dtype=float)
    b[1:4] = n / np.linalg.norm(n)
    bat = pw.get("battery") or {}
    b[4] = pw.get("bus_load_kW", 0.0)
    b[5] = bat.get("thruster_power_kW", 0.0) if bat else 0.0
    b[6] = np.inf
    pts = pw["operating_points"]
    if not 2 <= len(pts) <= PW_MAXPTS:
        raise ValueError(f"{len(pts)} operating points; allowed 2..{PW_MAXPTS}")
    b[7] = len(pts)
    for k, (p_kw, f_frac, isp_frac) in enumerate(pts):
        b[8 + 3 * k:11 + 3 * k] = p_kw, f_frac, isp_frac
    return b


@nb.njit(cache=True, nogil=True)
def _npts(cp):
    return int(cp[PW_NPTS]) if cp.shape[0] > PW_NPTS else 0


@nb.njit(cache=True, nogil=True)
def thrust_fraction_at_power(p_one_kw, cp):
    """F(P)/F_max of one thruster at power P [kW] (0 below P_min): linear between its operating points."""
    n = _npts(cp)
    if n < 2:        # the catalog endpoints alone
        pmin, pmax = cp[CP_P_MIN], cp[CP_P_MAX]
        if p_one_kw < pmin:
            return 0.0
        if p_one_kw >= pmax or pmax <= pmin:
            return 1.0
        fmin = cp[CP_F_MIN_FRAC]
        return fmin + (1.0 - fmin) * (p_one_kw - pmin) / (pmax - pmin)
    if p_one_kw < cp[PW_TABLE]:
        return 0.0
    for k in range(n - 1):
        p0, p1 = cp[PW_TABLE + 3 * k], cp[PW_TABLE + 3 * k + 3]
        if p_one_kw < p1:
            f0, f1 = cp[PW_TABLE + 3 * k + 1], cp[PW_TABLE + 3 * k + 4]
            return f0 + (f1 - f0) * (p_one_kw - p0) / (p1 - p0)
    return cp[PW_TABLE + 3 * (n - 1) + 1]


@nb.njit(cache=True, nogil=True)
def operating_point_at_thrust(f_frac, cp):
    """(P [kW], Isp/Isp_ref) of one thruster giving F = f_frac F_max; below F_min it pulses at the lowest point,
    so its power is prorated and its Isp is that point's."""
    n = _npts(cp)
    if n < 2:
        return 0.0, 1.0
    f_lo = cp[PW_TABLE + 1]
    if f_frac <= f_lo:
        return cp[PW_TABLE] * f_frac / f_lo, cp[PW_TABLE + 2]
    for k in range(n - 1):
        f0, f1 = cp[PW_TABLE + 3 * k + 1], cp[PW_TABLE + 3 * k + 4]
        if f_frac <= f1 or k == n - 2:
            s = (f_frac - f0) / (f1 - f0) if f1 > f0 else 1.0
            s = 1.0 if s > 1.0 else s
            p = cp[PW_TABLE + 3 * k] + s * (cp[PW_TABLE + 3 * k + 3] - cp[PW_TABLE + 3 * k])
            i = cp[PW_TABLE + 3 * k + 2] + s * (cp[PW_TABLE + 3 * k + 5] - cp[PW_TABLE + 3 * k + 2])
            return p, i
    return cp[PW_TABLE + 3 * (n - 1)], cp[PW_TABLE + 3 * (n - 1) + 2]


@nb.njit(cache=True, nogil=True)
def array_power(t, y, m, cp):
    """(P_arr [kW], lit fraction) at t for the state y = [r, v] (rotating frame, km, km/s)."""
    ex, ey, ez, sx, sy, sz = third_body_positions(t, m)
    dx, dy, dz = sx - y[0], sy - y[1], sz - y[2]
    d2 = dx * dx + dy * dy + dz * dz
    lit = 1.0 - shadow_fraction(y[0], y[1], y[2], ex, ey, ez, sx, sy, sz, cp[CP_CONICAL] > 0.5)
    p = cp[CP_POWER_1AU] * (AU_KM * AU_KM / d2) * lit
    if cp.shape[0] > PW_BODY_FIXED and cp[PW_BODY_FIXED] > 0.5 and p > 0.0:
        wm = cp[CP_WM]
        vx, vy, vz = y[3] - wm * y[1], y[4] + wm * y[0], y[5]        # inertial velocity, rotating axes
        rn = sqrt(y[0] * y[0] + y[1] * y[1] + y[2] * y[2])
        Rx, Ry, Rz = y[0] / rn, y[1] / rn, y[2] / rn
        hx, hy, hz = y[1] * vz - y[2] * vy, y[2] * vx - y[0] * vz, y[0] * vy - y[1] * vx
        hn = sqrt(hx * hx + hy * hy + hz * hz)
        Nx, Ny, Nz = hx / hn, hy / hn, hz / hn
        Tx, Ty, Tz = Ny * Rz - Nz * Ry, Nz * Rx - Nx * Rz, Nx * Ry - Ny * Rx
        a, b, c = cp[PW_NORMAL], cp[PW_NORMAL + 1], cp[PW_NORMAL + 2]
        nx, ny, nz = a * Rx + b * Tx + c * Nx, a * Ry + b * Ty + c * Ny, a * Rz + b * Tz + c * Nz
        cos_t = (nx * dx + ny * dy + nz * dz) / sqrt(d2)
        p *= cos_t if cos_t > 0.0 else 0.0
    return p, lit


@nb.njit(cache=True, nogil=True)
def thruster_power_available(t, y, m, cp):
    """(P for the thrusters [kW], from the battery?) at t: the arrays after the bus, else the battery's allowance."""
    p_arr, _lit = array_power(t, y, m, cp)
    if cp.shape[0] <= PW_BUS_KW:
        return p_arr, False
    p = p_arr - cp[PW_BUS_KW]
    p = p if p > 0.0 else 0.0
    count = cp[CP_COUNT]
    lowest = cp[PW_TABLE] if _npts(cp) >= 2 else cp[CP_P_MIN]
    if p < count * lowest and cp[PW_BAT_THRUST_KW] > 0.0 and t < cp[PW_BAT_UNTIL_S]:
        return cp[PW_BAT_THRUST_KW], True
    return p, False


@nb.njit(cache=True, nogil=True)
def power_factor(t, y, m, cp):
    """φ(t, y) ∈ [0, 1]: available thrust over the cap without the light (1 without a power model)."""
    if cp[CP_POWER_1AU] <= 0.0:
        return 1.0
    p, _bat = thruster_power_available(t, y, m, cp)
    f = thrust_fraction_at_power(p / cp[CP_COUNT], cp)
    thr = cp[CP_THROTTLE]
    return (f if f < thr else thr) / thr


@nb.njit(cache=True, nogil=True)
def _lit_cap(base, phi, cp):
    """The mass cap ``base`` times the power factor φ (OFF, not 0, in full shadow: 0 means no cap)."""
    if base <= 0.0 or cp[CP_POWER_1AU] <= 0.0:
        return base
    return base * phi if phi > 0.0 else OFF


@nb.njit(cache=True, nogil=True)
def cap_now(t, y, dv, m, cp):
    """The acceleration cap at t for the state y = [r, v]: F_max/m(t) (``cost.acceleration_cap``) times φ [km/s²]."""
    base = acceleration_cap(cp, dv)
    if base <= 0.0 or cp[CP_POWER_1AU] <= 0.0:
        return base
    return _lit_cap(base, power_factor(t, y, m, cp), cp)


@nb.njit(cache=True, nogil=True)
def mass_rate_factor(u_norm, dv, cp):
    """c_ref / c at the operating point of the commanded |u| [km/s²]: dy_Δv/dt = |u| × this (1 with one Isp)."""
    if cp[CP_POWER_1AU] <= 0.0 or _npts(cp) < 2 or u_norm <= 0.0:
        return 1.0
    f_frac = u_norm * cp[CP_THROTTLE] / acceleration_cap(cp, dv)   # one thruster's F / F_max
    _p, isp_frac = operating_point_at_thrust(f_frac, cp)
    return 1.0 / isp_frac


@nb.njit(cache=True)
def _law_rows(lam_v, cp, dv, t, y, m, out, phi, p_arr, p_avail, p_used, isp_frac, from_battery):
    u = np.empty(3)
    for i in range(lam_v.shape[0]):
        f = power_factor(t[i], y[i], m, cp)
        base = acceleration_cap(cp, dv[i])
        optimal_control_capped(lam_v[i], cp, _lit_cap(base, f, cp), u)
        out[i, 0], out[i, 1], out[i, 2] = u[0], u[1], u[2]
        phi[i] = f
        if cp[CP_POWER_1AU] > 0.0:
            p_arr[i] = array_power(t[i], y[i], m, cp)[0]
            pa, bat = thruster_power_available(t[i], y[i], m, cp)
            p_avail[i], from_battery[i] = pa, 1.0 if bat else 0.0
            un = sqrt(u[0] * u[0] + u[1] * u[1] + u[2] * u[2])
            if _npts(cp) >= 2 and base > 0.0:
                p_one, isp_frac[i] = operating_point_at_thrust(un * cp[CP_THROTTLE] / base, cp)
                p_used[i] = cp[CP_COUNT] * p_one
            else:
                p_used[i], isp_frac[i] = 0.0, 1.0


def law_with_power(lam_v: np.ndarray, cp: np.ndarray, dv: np.ndarray, t: np.ndarray, y: np.ndarray, m):
    """Rows of u [km/s²] by the law the integration used (the cap of the mass and of the light, as ``cap_now``),
    the power factor φ, and (with a power model) the arrays' power, the thrusters' available and used power [kW],
    Isp/Isp_ref and whether the battery gives the thrusters' power, at each row of y = [r, v]."""
    lam_v = np.ascontiguousarray(np.atleast_2d(lam_v), dtype=np.float64)
    n = len(lam_v)
    out = np.empty_like(lam_v)
    phi, p_arr, p_avail, p_used = np.empty(n), np.zeros(n), np.zeros(n), np.zeros(n)
    isp_frac, bat = np.ones(n), np.zeros(n)
    _law_rows(lam_v, cp, np.ascontiguousarray(dv, dtype=float), np.ascontiguousarray(t, dtype=float),
              np.ascontiguousarray(np.atleast_2d(y)[:, :6], dtype=float), m, out, phi, p_arr, p_avail, p_used,
              isp_frac, bat)
    return out, phi, {"array_kW": p_arr, "thruster_available_kW": p_avail, "thruster_used_kW": p_used,
                      "isp_fraction": isp_frac, "from_battery": bat > 0.5}
