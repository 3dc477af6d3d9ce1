"""Equations of motion of a lunar orbiter in the rotating selenographic frame (thesis eqs 3.25-3.32).

    r̈ = ∇U_Moon(r) − 2ω×ṙ − ω×(ω×r) − ω̇×r
         − μ_E (r − r_E)/|r − r_E|³ − μ_E r_E/|r_E|³ − μ_S (r − r_S)/|r − r_S|³ − μ_S r_S/|r_S|³ + u

with r_E, r_S the Moon→Earth and Moon→Sun vectors in the rotating frame. For the thesis'
"mean" rotation ω = ω_m ẑ (ω̇ = 0) and the rotating frame is the mean selenographic frame of
eq 3.10; for "true" rotation the frame is DE421's lunar principal-axis frame and ω(t) comes
from the physical librations. (Eq 3.32 prints "+μ_sun r_sun-sc,z"; the sign follows from 3.25.)

Earth, Sun and (true) rotation are tabulated on a uniform grid and interpolated with
8-point Lagrange polynomials inside the compiled right-hand side (interpolation error
< 1 mm for the Earth at the default 1800 s spacing).
"""

from __future__ import annotations

import numba as nb
import numpy as np
from numba import types

from orbitdeck.numba_cache import njit_deferred
from orbitdeck.physics.constants import MOON_RADIUS_KM
from orbitdeck.physics.force_model import (  # noqa: F401  (ForceModel, build_force_model: former home)
    PF_DT_TABLE,
    PF_MU,
    PF_MU_EARTH,
    PF_MU_SUN,
    PF_OMEGA,
    PF_R,
    PF_T_FIRST,
    PI_EARTH,
    PI_MMAX,
    PI_NMAX,
    PI_SUN,
    PI_TRUE_ROTATION,
    TABLE_STEP_S,
    ForceModel,
    build_force_model,
    packed_gravity_kernel,
)
from orbitdeck.physics.gravity.kernels import gravity_acceleration, gravity_acceleration_gradient

f8 = types.float64
vec = types.float64[::1]
mat = types.float64[:, ::1]
ivec = types.int64[::1]
MODEL_TYPE = types.Tuple((vec, ivec, mat, mat, mat, vec))

LAGRANGE_POINTS = 8


@nb.njit(cache=True, inline="always")
def _lagrange_weights(t, t_first, dt, n_rows):
    """First row and the 8 weights of the Lagrange polynomial through the table rows around t."""
    x = (t - t_first) / dt
    i0 = int(np.floor(x)) - 3
    if i0 < 0:
        i0 = 0
    if i0 > n_rows - LAGRANGE_POINTS:
        i0 = n_rows - LAGRANGE_POINTS
    w = np.empty(LAGRANGE_POINTS)
    for j in range(LAGRANGE_POINTS):
        wj = 1.0
        for k in range(LAGRANGE_POINTS):
            if k != j:
                wj *= (x - (i0 + k)) / (j - k)
        w[j] = wj
    return i0, w


@nb.njit(cache=True, inline="always")
def _lagrange_row(tab, t, t_first, dt, col0, ncols, out):
    """8-point Lagrange interpolation of columns col0..col0+ncols of a uniform table at time t."""
    i0, w = _lagrange_weights(t, t_first, dt, tab.shape[0])
    for c in range(ncols):
        acc = 0.0
        for j in range(LAGRANGE_POINTS):
            acc += w[j] * tab[i0 + j, col0 + c]
        out[c] = acc


@nb.njit(cache=True, inline="always")
def _third_body(r, bx, by, bz, mu, out):
    """Tidal acceleration of a body at (bx, by, bz) on a satellite at r (Moon-centred), added to out."""
    dx, dy, dz = r[0] - bx, r[1] - by, r[2] - bz
    d2 = dx * dx + dy * dy + dz * dz
    d3 = d2 * np.sqrt(d2)
    b3 = (bx * bx + by * by + bz * bz) ** 1.5
    out[0] += -mu * dx / d3 - mu * bx / b3
    out[1] += -mu * dy / d3 - mu * by / b3
    out[2] += -mu * dz / d3 - mu * bz / b3


@nb.njit(cache=True, inline="always")
def third_body_gradient(r, bx, by, bz, mu, G):
    """Adds ∂/∂r of the tidal acceleration of a body at (bx, by, bz) to G (for compiled code)."""
    dx, dy, dz = r[0] - bx, r[1] - by, r[2] - bz
    d2 = dx * dx + dy * dy + dz * dz
    d3 = d2 * np.sqrt(d2)
    d5 = d3 * d2
    dv = (dx, dy, dz)
    for i in range(3):
        for j in range(3):
            G[i, j] += -mu * ((1.0 if i == j else 0.0) / d3 - 3.0 * dv[i] * dv[j] / d5)


@nb.njit(cache=True, inline="always")
def _frame_rate(t, m):
    """(ωx, ωy, ωz, ω̇x, ω̇y, ω̇z) of the rotating frame in its own axes (rad/s, rad/s²)."""
    pf, pi, rot = m[0], m[1], m[4]
    if pi[PI_TRUE_ROTATION] != 0:
        i0, w = _lagrange_weights(t, pf[PF_T_FIRST], pf[PF_DT_TABLE], rot.shape[0])
        q = np.zeros(6)
        for j in range(LAGRANGE_POINTS):
            for c in range(6):
                q[c] += w[j] * rot[i0 + j, 9 + c]
        return q[0], q[1], q[2], q[3], q[4], q[5]
    return 0.0, 0.0, pf[PF_OMEGA], 0.0, 0.0, 0.0


@nb.njit(cache=True)
def frame_rate(t, m, w, wdot):
    """Angular velocity ω and ω̇ of the rotating frame (rad/s, rad/s², rotating axes)."""
    w[0], w[1], w[2], wdot[0], wdot[1], wdot[2] = _frame_rate(t, m)


@nb.njit(cache=True, inline="always")
def third_body_positions(t, m):
    """Moon→Earth and Moon→Sun (rotating frame, km) interpolated from the table, for compiled code:
    returns (ex, ey, ez, sx, sy, sz)."""
    pf, eph = m[0], m[3]
    i0, w = _lagrange_weights(t, pf[PF_T_FIRST], pf[PF_DT_TABLE], eph.shape[0])
    ex = ey = ez = sx = sy = sz = 0.0
    for j in range(LAGRANGE_POINTS):
        row = eph[i0 + j]
        ex += w[j] * row[0]
        ey += w[j] * row[1]
        ez += w[j] * row[2]
        sx += w[j] * row[3]
        sy += w[j] * row[4]
        sz += w[j] * row[5]
    return ex, ey, ez, sx, sy, sz


@nb.njit(cache=True, inline="always")
def _add_frame_terms(r, v, wx, wy, wz, dx, dy, dz, out):
    """−2ω×v − ω×(ω×r) − ω̇×r."""
    wr = wx * r[0] + wy * r[1] + wz * r[2]
    ww = wx * wx + wy * wy + wz * wz
    out[0] += -2.0 * (wy * v[2] - wz * v[1]) + ww * r[0] - wr * wx - (dy * r[2] - dz * r[1])
    out[1] += -2.0 * (wz * v[0] - wx * v[2]) + ww * r[1] - wr * wy - (dz * r[0] - dx * r[2])
    out[2] += -2.0 * (wx * v[1] - wy * v[0]) + ww * r[2] - wr * wz - (dx * r[1] - dy * r[0])


@nb.njit(cache=True, inline="always")
def _natural(t, r, v, m, out):
    pf, pi, grav = m[0], m[1], m[2]
    gravity_acceleration(r, grav, pi[PI_NMAX], pi[PI_MMAX], pf[PF_MU], pf[PF_R], out)
    if pi[PI_EARTH] != 0 or pi[PI_SUN] != 0:
        ex, ey, ez, sx, sy, sz = third_body_positions(t, m)
        if pi[PI_EARTH] != 0:
            _third_body(r, ex, ey, ez, pf[PF_MU_EARTH], out)
        if pi[PI_SUN] != 0:
            _third_body(r, sx, sy, sz, pf[PF_MU_SUN], out)
    wx, wy, wz, dx, dy, dz = _frame_rate(t, m)
    _add_frame_terms(r, v, wx, wy, wz, dx, dy, dz, out)


@nb.njit(cache=True)
def _with_partials(t, r, v, m, out, Ar, Av):
    pf, pi, grav = m[0], m[1], m[2]
    gravity_acceleration_gradient(r, grav, pi[PI_NMAX], pi[PI_MMAX], pf[PF_MU], pf[PF_R], out, Ar)
    if pi[PI_EARTH] != 0 or pi[PI_SUN] != 0:
        ex, ey, ez, sx, sy, sz = third_body_positions(t, m)
        if pi[PI_EARTH] != 0:
            _third_body(r, ex, ey, ez, pf[PF_MU_EARTH], out)
            third_body_gradient(r, ex, ey, ez, pf[PF_MU_EARTH], Ar)
        if pi[PI_SUN] != 0:
            _third_body(r, sx, sy, sz, pf[PF_MU_SUN], out)
            third_body_gradient(r, sx, sy, sz, pf[PF_MU_SUN], Ar)
    wx, wy, wz, dx, dy, dz = _frame_rate(t, m)
    _add_frame_terms(r, v, wx, wy, wz, dx, dy, dz, out)
    # ∂/∂r of −ω×(ω×r) − ω̇×r = |ω|² I − ω ωᵀ − [ω̇]× ; ∂/∂v of −2ω×v = −2[ω]×
    w = (wx, wy, wz)
    ww = wx * wx + wy * wy + wz * wz
    for i in range(3):
        for j in range(3):
            Ar[i, j] += (ww if i == j else 0.0) - w[i] * w[j]
    Ar[0, 1] += dz
    Ar[0, 2] += -dy
    Ar[1, 0] += -dz
    Ar[1, 2] += dx
    Ar[2, 0] += dy
    Ar[2, 1] += -dx
    Av[0, 0] = 0.0
    Av[0, 1] = 2.0 * wz
    Av[0, 2] = -2.0 * wy
    Av[1, 0] = -2.0 * wz
    Av[1, 1] = 0.0
    Av[1, 2] = 2.0 * wx
    Av[2, 0] = 2.0 * wy
    Av[2, 1] = -2.0 * wx
    Av[2, 2] = 0.0


@njit_deferred(types.void(f8, vec, vec, MODEL_TYPE, vec), cache=True)
def natural_acceleration(t, r, v, m, out3):
    """Rotating-frame acceleration without control (eqs 3.30-3.32 with u = 0), km/s²."""
    _natural(t, r, v, m, out3)


@njit_deferred(types.void(f8, vec, vec, MODEL_TYPE, vec, mat, mat), cache=True)
def acceleration_partials(t, r, v, m, a3, A_r, A_v):
    """The acceleration and its exact partials ∂a/∂r (gravity gradient, tidal, centrifugal) and ∂a/∂v (Coriolis)."""
    _with_partials(t, r, v, m, a3, A_r, A_v)


@nb.njit(types.void(f8, vec, MODEL_TYPE, vec), cache=True)
def state_rhs(t, y, m, out):
    """ẋ = f(x) for x = [r, v] in the rotating frame (eqs 3.27-3.32), u = 0."""
    out[0] = y[3]
    out[1] = y[4]
    out[2] = y[5]
    _natural(t, y[0:3], y[3:6], m, out[3:6])


_bodies = third_body_positions  # former private name, kept for existing callers


def omega_rotating(t, m):
    w, wd = np.empty(3), np.empty(3)
    frame_rate(float(t), m, w, wd)
    return w


def jacobi_integral(y, m) -> np.ndarray:
    """v²/2 − ω²(x²+y²)/2 − U (conserved for uniform rotation without third bodies)."""
    from orbitdeck.physics.gravity.kernels import gravity_potential

    pf, pi, grav = m[0], m[1], m[2]
    w = pf[PF_OMEGA]
    y = np.atleast_2d(y)
    U = np.array([gravity_potential(np.ascontiguousarray(s[:3]), grav, pi[PI_NMAX], pi[PI_MMAX], pf[PF_MU], pf[PF_R])
                  for s in y])
    return 0.5 * np.sum(y[:, 3:] ** 2, 1) - 0.5 * w * w * (y[:, 0] ** 2 + y[:, 1] ** 2) - U


__all__ = [
    "ForceModel", "build_force_model", "natural_acceleration", "acceleration_partials", "state_rhs",
    "frame_rate", "omega_rotating", "jacobi_integral", "third_body_positions", "MODEL_TYPE", "MOON_RADIUS_KM",
]
