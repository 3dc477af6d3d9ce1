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

from dataclasses import dataclass
from functools import lru_cache

import numba as nb
import numpy as np
from numba import types

from orbitdeck.numba_cache import njit_deferred
from orbitdeck.physics import frames
from orbitdeck.physics.constants import (
    MOON_RADIUS_KM,
    MOON_ROTATION_RATE_RAD_S,
    MU_EARTH_KM3_S2,
    MU_SUN_KM3_S2,
    SECONDS_PER_DAY,
)
from orbitdeck.physics.ephemeris import get_ephemeris
from orbitdeck.physics.gravity.kernels import GravityKernel, gravity_acceleration, gravity_acceleration_gradient
from orbitdeck.physics.gravity.readers import load_field

f8 = types.float64
vec = types.float64[::1]
mat = types.float64[:, ::1]
ivec = types.int64[::1]
MODEL_TYPE = types.Tuple((vec, ivec, mat, mat, mat, vec))

# pf (float parameters)
PF_MU, PF_R, PF_OMEGA, PF_MU_EARTH, PF_MU_SUN, PF_T_FIRST, PF_DT_TABLE = 0, 1, 2, 3, 4, 5, 6
# pi (integer parameters)
PI_NMAX, PI_MMAX, PI_EARTH, PI_SUN, PI_TRUE_ROTATION = 0, 1, 2, 3, 4
# eph columns: Earth xyz, Sun xyz (rotating frame, km); rot columns: C(9) inertial→rotating, ω(3), ω̇(3)
TABLE_STEP_S = 1800.0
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


@dataclass
class ForceModel:
    """The compiled model tuple plus what the Python side needs to interpret its results."""

    model: tuple
    mu: float
    radius_km: float
    kernel: GravityKernel
    epoch_jd_tdb: float
    ephemeris: str
    rotation: str
    table_t: np.ndarray  # s since epoch
    inertial_to_rot: np.ndarray | None  # (N, 3, 3) for true rotation

    @property
    def omega(self) -> float:
        return float(self.model[0][PF_OMEGA])

    def inertial_to_rotating_matrices(self, t):
        """(N, 3, 3) matrices C(t) with r_rotating = C r_inertial."""
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if self.rotation == "mean":
            return frames.uniform_rotation_matrix(self.omega, t)
        cols = np.stack([np.interp(t, self.table_t, self.model[4][:, c]) for c in range(9)], -1)
        M = cols.reshape(-1, 3, 3)
        u, _, vt = np.linalg.svd(M)  # re-orthonormalize the interpolated matrices
        return u @ vt

    def _rates(self, t):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        if self.rotation == "mean":
            return np.tile([0.0, 0.0, self.omega], (t.size, 1))
        return np.stack([np.interp(t, self.table_t, self.model[4][:, 9 + c]) for c in range(3)], -1)

    def rotating_to_inertial(self, t, r, v):
        """Thesis Appendix B (generalised): r_I = Cᵀ r_s, v_I = Cᵀ (v_s + ω × r_s)."""
        M = np.swapaxes(self.inertial_to_rotating_matrices(t), -1, -2)
        w = self._rates(t)
        r = np.atleast_2d(r)
        v = np.atleast_2d(v)
        return np.einsum("nij,nj->ni", M, r), np.einsum("nij,nj->ni", M, v + np.cross(w, r))

    def inertial_to_rotating(self, t, r, v):
        M = self.inertial_to_rotating_matrices(t)
        w = self._rates(t)
        rs = np.einsum("nij,nj->ni", M, np.atleast_2d(r))
        return rs, np.einsum("nij,nj->ni", M, np.atleast_2d(v)) - np.cross(w, rs)

    def _body(self, t, col0):
        t = np.atleast_1d(np.asarray(t, dtype=float))
        tab = self.model[3]
        x = (t - self.model[0][PF_T_FIRST]) / self.model[0][PF_DT_TABLE]
        grid = np.arange(tab.shape[0])
        return np.stack([np.interp(x, grid, tab[:, col0 + c]) for c in range(3)], -1)

    def earth_position(self, t):
        """Moon→Earth vector in the rotating frame, km (linear interpolation: for display)."""
        return self._body(t, 0)

    def sun_position(self, t):
        return self._body(t, 3)


def _body_tables(ephemeris: str, rotation: str, epoch_jd: float, t_grid: np.ndarray):
    jd = epoch_jd + t_grid / SECONDS_PER_DAY
    moon, sun = get_ephemeris(ephemeris).moon_sun_icrf_km(jd)
    earth_from_moon = -moon
    sun_from_moon = sun - moon
    if rotation == "mean":
        M = frames.icrf_to_mean_selenographic(jd)
        rot = np.zeros((1, 15))
        C_inertial_to_rot = None
    else:
        de = get_ephemeris("de421")
        phi, theta, psi, dphi, dtheta, dpsi = de.librations(jd)
        M = frames.libration_matrix(phi, theta, psi)  # ICRF → principal axes
        M0 = frames.libration_matrix(*(np.atleast_1d(a) for a in de.librations(epoch_jd)[:3]))[0]
        C_inertial_to_rot = M @ M0.T
        w = frames.libration_body_rate(phi, theta, psi, dphi, dtheta, dpsi) / SECONDS_PER_DAY
        wdot = np.gradient(w, t_grid, axis=0)
        rot = np.ascontiguousarray(np.concatenate([C_inertial_to_rot.reshape(-1, 9), w, wdot], axis=1))
    eph = np.concatenate([np.einsum("nij,nj->ni", M, earth_from_moon), np.einsum("nij,nj->ni", M, sun_from_moon)], 1)
    return np.ascontiguousarray(eph), rot, C_inertial_to_rot


@lru_cache(maxsize=8)
def packed_gravity_kernel(gravity_path: str, degree: int, order: int) -> GravityKernel:
    """The field truncated and packed for the kernels, once per process and (file, degree, order): the
    coefficient-space derivatives are Python loops (≈8 ms of a 0.1-day 25x25 job's 18 ms CPU, measured
    with cProfile); the packed arrays are only read."""
    return GravityKernel(load_field(gravity_path, degree), degree, order)


def build_force_model(
    gravity_path: str,
    degree: int,
    order: int,
    epoch_jd_tdb: float,
    duration_s: float,
    earth: bool = True,
    sun: bool = True,
    ephemeris: str = "de421",
    rotation: str = "mean",
    omega: float = MOON_ROTATION_RATE_RAD_S,
) -> ForceModel:
    """Everything the compiled right-hand side needs for one scenario."""
    kernel = packed_gravity_kernel(str(gravity_path), degree, order)
    dt = TABLE_STEP_S
    t_grid = np.arange(-5 * dt, duration_s + 6 * dt, dt)
    # Tables are built even with Earth and Sun off: their directions are part of every result.
    eph, rot, C = _body_tables(ephemeris, rotation, epoch_jd_tdb, t_grid)
    pf = np.array([kernel.mu, kernel.radius_km, omega, MU_EARTH_KM3_S2, MU_SUN_KM3_S2, t_grid[0], dt])
    pi = np.array([degree, order, int(earth), int(sun), int(rotation == "true")], dtype=np.int64)
    model = (pf, pi, kernel.grav, eph, np.ascontiguousarray(rot), np.zeros(1))
    return ForceModel(model, kernel.mu, kernel.radius_km, kernel, epoch_jd_tdb, ephemeris, rotation, t_grid, C)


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
