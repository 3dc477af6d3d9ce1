"""The force model of a lunar propagation as data: the packed gravity field, the Earth and Sun positions and
the frame rotation tabulated on a uniform grid, and the parameters, in the tuple the compiled right-hand
sides read (``dynamics.py``: thesis eqs 3.25-3.32). NumPy only: a process running the ahead-of-time
compiled kernels (``orbitdeck/aot.py``) builds its model without importing numba."""

from __future__ import annotations

import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from orbitdeck.physics import frames
from orbitdeck.physics.constants import MOON_ROTATION_RATE_RAD_S, MU_EARTH_KM3_S2, MU_SUN_KM3_S2, SECONDS_PER_DAY
from orbitdeck.physics.ephemeris import get_ephemeris
from orbitdeck.physics.gravity.packing import GravityKernel
from orbitdeck.physics.gravity.readers import load_field

# pf (float parameters)
PF_MU, PF_R, PF_OMEGA, PF_MU_EARTH, PF_MU_SUN, PF_T_FIRST, PF_DT_TABLE = 0, 1, 2, 3, 4, 5, 6
# pi (integer parameters)
PI_NMAX, PI_MMAX, PI_EARTH, PI_SUN, PI_TRUE_ROTATION = 0, 1, 2, 3, 4
# eph columns: Earth xyz, Sun xyz (rotating frame, km); rot columns: C(9) inertial→rotating, ω(3), ω̇(3)
TABLE_STEP_S = 1800.0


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
    with cProfile; 16 ms of a whole ``orbitdeck run``). The packed array is also kept on disk between
    processes (``_packed_cache_file``) and only read."""
    field = load_field(gravity_path, degree)
    cached = _packed_cache_file(gravity_path, degree, order)
    if cached is not None and cached.is_file():
        try:
            return GravityKernel(field, degree, order, packed=np.load(cached, allow_pickle=False))
        except (OSError, ValueError):
            pass
    kernel = GravityKernel(field, degree, order)
    if cached is not None:
        try:
            cached.parent.mkdir(parents=True, exist_ok=True)
            tmp = cached.with_name(f"{cached.stem}.{os.getpid()}.tmp.npy")
            np.save(tmp, kernel.grav, allow_pickle=False)
            os.replace(tmp, cached)  # atomic: a reader never sees half a file
        except OSError:
            pass
    return kernel


def _packed_cache_file(gravity_path: str, degree: int, order: int) -> Path | None:
    """Where the packed array of (file, degree, order) is kept: the compiled-code cache folder, under the
    hash of the physics sources (a change of the packing makes a new folder) and the file's size and mtime."""
    from orbitdeck.numba_cache import cache_root, compiled_sources_hash

    try:
        st = Path(gravity_path).stat()
    except OSError:
        return None
    name = f"{Path(gravity_path).stem}-{st.st_size}-{st.st_mtime_ns}-{degree}x{order}.npy"
    return cache_root() / f"packed-fields-{compiled_sources_hash()}" / name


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
